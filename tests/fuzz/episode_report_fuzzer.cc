// fuzz_episode_report: one EpisodeReport payload through the learner's
// path (learner_service.cc): CDR decode, dds::EpisodeReportOk, then the
// constrained agent's Lagrange multiplier (learner/lagrange.h, PID and
// dual ascent) learning from the accepted cost.
// Contracts: an accepted report never trips AddEpisode's check (a crash), and lambda
// stays finite in [0, lambda_max].
#include <cmath>

#include "common/dds/wire_checks.h"
#include "idl/config.pb.h"
#include "idl/dds/wirePubSubTypes.h"
#include "learner/lagrange.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::EpisodeReport e;
  if (!fuzz::DecodeCdr<wire::EpisodeReportPubSubType>(data, size, &e)) return 0;
  if (!dds::EpisodeReportOk(e)) return 0;
  for (auto mode : {config::LagrangeConfig::PID, config::LagrangeConfig::DUAL}) {
    config::LagrangeConfig c;
    c.set_mode(mode);
    learner::LagrangeMultiplier lambda(c);
    for (int i = 0; i < 3; ++i) {  // the same report again, as from three actors
      lambda.AddEpisode(e.episode_cost());
      DTD3_FUZZ_ASSERT(std::isfinite(lambda.lambda()));
      DTD3_FUZZ_ASSERT(lambda.lambda() >= 0.0 && lambda.lambda() <= lambda.lambda_max());
      DTD3_FUZZ_ASSERT(std::isfinite(lambda.windowed_cost()));
    }
  }
  return 0;
}
