#include "common/metrics/jsonl_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace dtd3::metrics {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(JsonlFileTest, AppendsWholeLinesToWhatIsThere) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("dtd3_jsonl_" + std::to_string(getpid()))).string();
  { std::ofstream(path) << "{\"a\":1}\n"; }
  {
    JsonlFile f(path);
    EXPECT_TRUE(f.Append("{\"b\":2}\n"));
    EXPECT_TRUE(f.Append("{\"c\":3}\n"));
    EXPECT_EQ(f.written(), 2u);
    EXPECT_EQ(f.dropped(), 0u);
  }
  EXPECT_EQ(Slurp(path), "{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n");
  std::filesystem::remove(path);
}

// /dev/full answers every write with ENOSPC, as a full disk does: each line
// is counted as dropped, and the writer keeps trying (an std::ofstream
// would stop at the first failure for good).
TEST(JsonlFileTest, AFullDiskDropsThoseLinesOnlyAndCountsThem) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  JsonlFile f("/dev/full");
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(f.Append("{\"x\":1}\n"));
  EXPECT_EQ(f.dropped(), 3u);
  EXPECT_EQ(f.written(), 0u);
  EXPECT_NE(f.last_error().find("No space"), std::string::npos) << f.last_error();
}

TEST(JsonlFileTest, AnUnopenableFileIsAClearError) {
  try {
    JsonlFile f("/nonexistent_dir_dtd3/metrics.jsonl");
    FAIL() << "opened a file in a missing directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_dtd3/metrics.jsonl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dtd3::metrics
