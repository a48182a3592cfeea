// fuzz_config: a configuration file and its --set overrides through what
// every subcommand does at start (common/config/config.h LoadConfig):
// text-format parsing, each override, Validate, and the replay section's
// own rules (replay_server/replay_config.h). The input is the file's text;
// each line "#set path=value" (a comment to the parser) is one override,
// applied in order.
// Contracts: bad input fails with ConfigError only (no other exception, no
// crash); an accepted configuration prints (ToText) to a text that parses
// back to an equal, still valid configuration (what `dtd3 launch` writes
// into the run directory and every role then loads).
#include <google/protobuf/util/message_differencer.h>

#include <sstream>
#include <string>

#include "common/config/config.h"
#include "replay_server/replay_config.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  config::Config c;
  try {
    c = config::ParseConfigText(text, "fuzz");
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.rfind("#set ", 0) == 0) config::ApplyOverride(line.substr(5), &c);
    }
    config::ResolveDefaults(&c);  // as LoadConfig does
    config::Validate(c);
  } catch (const config::ConfigError& e) {
    DTD3_FUZZ_ASSERT(e.what()[0] != '\0');
    return 0;
  }
  (void)replay::ValidateReplayConfig(c.replay());
  const std::string printed = config::ToText(c);
  config::Config back;
  try {
    back = config::ParseConfigText(printed, "round trip");
    config::Validate(back);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "accepted configuration does not load back: %s\n%s\n", e.what(), printed.c_str());
    std::abort();
  }
  DTD3_FUZZ_ASSERT(google::protobuf::util::MessageDifferencer::Equals(c, back));
  return 0;
}
