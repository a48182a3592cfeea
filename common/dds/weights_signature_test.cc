#include "common/dds/weights_signature.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "common/config/config.h"

namespace dtd3::dds {
namespace {

wire::Weights Bundle() {
  wire::Weights w;
  w.learner_id(0);
  w.incarnation(1797886936155131);
  w.version(12);
  w.learner_step(240);
  w.atrem_step(3);
  w.publish_time_ns(123456789);
  w.parts().resize(2);
  w.parts()[0].name("policy");
  w.parts()[0].layout_hash(42);
  w.parts()[0].params(std::vector<float>(1000, 0.25f));
  w.parts()[1].name("atrem");
  w.parts()[1].layout_hash(43);
  w.parts()[1].params(std::vector<float>(10, -1.0f));
  return w;
}

WeightsKey Key(uint8_t fill) { return WeightsKey(std::vector<uint8_t>(32, fill)); }

TEST(WeightsSignatureTest, ASignedBundleVerifiesAndAnyChangeToItDoesNot) {
  const WeightsKey key = Key(7);
  wire::Weights w = Bundle();
  EXPECT_FALSE(key.Verifies(w)) << "an unsigned bundle";
  key.Sign(&w);
  ASSERT_EQ(w.signature().size(), WeightsKey::kSignatureBytes);
  EXPECT_TRUE(key.Verifies(w));
  EXPECT_FALSE(Key(8).Verifies(w)) << "another run's key";
  const std::vector<std::function<void(wire::Weights*)>> changes = {
      [](wire::Weights* x) { x->learner_id(1); },
      [](wire::Weights* x) { x->incarnation(x->incarnation() + 1); },
      [](wire::Weights* x) { x->version(1000000); },
      [](wire::Weights* x) { x->learner_step(0); },
      [](wire::Weights* x) { x->atrem_step(4); },
      [](wire::Weights* x) { x->publish_time_ns(1); },
      [](wire::Weights* x) { x->parts()[0].params()[999] = 0.5f; },
      [](wire::Weights* x) { x->parts()[0].params().pop_back(); },
      [](wire::Weights* x) { x->parts()[1].name("atreM"); },
      [](wire::Weights* x) { x->parts()[1].layout_hash(44); },
      [](wire::Weights* x) { x->parts().pop_back(); },
      [](wire::Weights* x) { x->signature()[0] ^= 1; },
      [](wire::Weights* x) { x->signature().pop_back(); },
  };
  for (size_t i = 0; i < changes.size(); ++i) {
    wire::Weights changed = w;
    changes[i](&changed);
    EXPECT_FALSE(key.Verifies(changed)) << "change " << i;
  }
}

class WeightsKeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("dtd3_key_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // The ConfigError's message for loading `path`, or "" if it loaded.
  static std::string LoadError(const std::string& path) {
    try {
      WeightsKey::FromFile(path);
      return "";
    } catch (const config::ConfigError& e) {
      return e.what();
    }
  }
  std::filesystem::path dir_;
};

TEST_F(WeightsKeyFileTest, ACreatedKeyIsPrivateLoadsAndSignsLikeItself) {
  const std::string path = Path("weights.key");
  WeightsKey::Create(path);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(LoadError(path), "");
  wire::Weights w = Bundle();
  WeightsKey::FromFile(path).Sign(&w);
  EXPECT_TRUE(WeightsKey::FromFile(path).Verifies(w));
  EXPECT_THROW(WeightsKey::Create(path), std::runtime_error) << "an existing key is never overwritten";
  WeightsKey::Create(Path("other.key"));
  EXPECT_FALSE(WeightsKey::FromFile(Path("other.key")).Verifies(w)) << "two created keys differ";
}

TEST_F(WeightsKeyFileTest, AMissingShortOrReadableByOthersKeyIsAClearError) {
  EXPECT_NE(LoadError(Path("missing.key")).find("transport.weights_key_file"), std::string::npos);
  { std::ofstream(Path("short.key")) << "too short"; }
  chmod(Path("short.key").c_str(), 0600);
  EXPECT_NE(LoadError(Path("short.key")).find("at least 32"), std::string::npos) << LoadError(Path("short.key"));
  WeightsKey::Create(Path("open.key"));
  chmod(Path("open.key").c_str(), 0644);
  EXPECT_NE(LoadError(Path("open.key")).find("chmod 600"), std::string::npos) << LoadError(Path("open.key"));
}

}  // namespace
}  // namespace dtd3::dds
