// A checkpoint archive whose write fails (a full disk; /dev/full answers
// every write with ENOSPC) is a Status the learner's checkpoint loop
// reports and survives, not the end of the process: LibTorch's own file
// writer terminates it (found by deploy/soak.sh filling the run's
// filesystem; docs/SOAK.md).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include <unistd.h>

#include "learner/td3_core.h"

namespace dtd3::learner {
namespace {

TEST(ArchiveWriteTest, AFailedWriteIsAStatusNotAnAbort) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  torch::serialize::OutputArchive archive;
  archive.write("x", torch::ones({100000}));
  const util::Status st = internal::SaveArchiveTo(archive, "/dev/full");
  EXPECT_EQ(st.code(), util::StatusCode::kInternal) << st;
  EXPECT_NE(st.message().find("/dev/full"), std::string::npos) << st;
}

TEST(ArchiveWriteTest, AWrittenArchiveLoadsBack) {
  const std::string path = std::filesystem::temp_directory_path() / ("dtd3_archive_" + std::to_string(getpid()));
  torch::serialize::OutputArchive archive;
  archive.write("x", torch::arange(10, torch::kFloat32));
  ASSERT_TRUE(internal::SaveArchiveTo(archive, path).ok());
  torch::serialize::InputArchive in;
  in.load_from(path);
  torch::Tensor x;
  in.read("x", x);
  std::filesystem::remove(path);
  EXPECT_TRUE(torch::equal(x, torch::arange(10, torch::kFloat32)));
}

}  // namespace
}  // namespace dtd3::learner
