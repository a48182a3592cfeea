#include "learner/checkpoint_copies.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

class CheckpointCopiesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("ckpt_copies_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    dir_ = (root_ / "checkpoint").string();
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(root_); }
  // A copy <dir>-<updates>, written `age_s` seconds ago.
  void Copy(int updates, int age_s) {
    const fs::path p = dir_ + "-" + std::to_string(updates);
    fs::create_directories(p);
    std::ofstream(p / "agent.pt") << "x";
    fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::seconds(age_s));
  }
  fs::path root_;
  std::string dir_;
};

// A restarted learner's first checkpoint finds the copies its predecessors
// left and keeps only the newest ones.
TEST_F(CheckpointCopiesTest, CopiesOfEarlierProcessesArePrunedToTheNewest) {
  Copy(100, 50);
  Copy(200, 40);
  Copy(300, 30);  // the killed learner's
  Copy(400, 20);  // the restarted one's
  Copy(500, 10);
  EXPECT_EQ(PruneCheckpointCopies(dir_, 3), 2);
  const auto left = CheckpointCopies(dir_);
  ASSERT_EQ(left.size(), 3u);
  EXPECT_EQ(left[0].filename(), "checkpoint-300");
  EXPECT_EQ(left[2].filename(), "checkpoint-500");
  EXPECT_TRUE(fs::exists(dir_)) << "the checkpoint itself is not a copy";
}

// A learner that started afresh counts from 0 again: its copies are the
// newest even though their numbers are the smallest.
TEST_F(CheckpointCopiesTest, NewestIsByTimeNotByNumber) {
  Copy(9000, 30);
  Copy(9500, 20);
  Copy(50, 10);
  EXPECT_EQ(PruneCheckpointCopies(dir_, 1), 2);
  const auto left = CheckpointCopies(dir_);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].filename(), "checkpoint-50");
}

TEST_F(CheckpointCopiesTest, OnlyNumberedDirectoriesCount) {
  Copy(10, 5);
  fs::create_directories(dir_ + "-old");
  std::ofstream(dir_ + "-20") << "a file, not a copy";
  fs::create_directories(root_ / "checkpointx-30");
  EXPECT_EQ(CheckpointCopies(dir_).size(), 1u);
  EXPECT_EQ(PruneCheckpointCopies(dir_, 0), 1);
  EXPECT_TRUE(fs::exists(dir_ + "-old"));
  EXPECT_TRUE(fs::exists(dir_ + "-20"));
}

}  // namespace
}  // namespace dtd3::learner
