#include "common/dds/shm_sweep.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dtd3::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class ShmSweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dtd3_shm_sweep_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A segment and its lock file, `age` old.
  void Segment(const std::string& name, std::chrono::seconds age) {
    for (const std::string& f : {name, name + "_el"}) {
      std::ofstream(dir_ / f) << "x";
      fs::last_write_time(dir_ / f, fs::file_time_type::clock::now() - age);
    }
  }
  bool Exists(const std::string& name) const { return fs::exists(dir_ / name) && fs::exists(dir_ / (name + "_el")); }

  fs::path dir_;
};

TEST_F(ShmSweepTest, RemovesOnlyOldSegmentsWhoseLockNobodyHolds) {
  Segment("fastrtps_0123456789abcdef", 60s);  // dead: removed
  Segment("fastrtps_00000000000000aa", 60s);  // alive: its owner holds the lock
  Segment("fastrtps_00000000000000bb", 0s);   // being created just now: left alone
  Segment("fastrtps_port7400", 60s);          // a domain's shared port: never touched
  const int held = ::open((dir_ / "fastrtps_00000000000000aa_el").c_str(), O_RDWR);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  // flock locks belong to the open file description: a second open in this
  // process cannot take it either, as another process could not.
  EXPECT_EQ(RemoveDeadShmSegments(dir_.string(), 10s), 1);
  ::close(held);
  EXPECT_FALSE(Exists("fastrtps_0123456789abcdef"));
  EXPECT_TRUE(Exists("fastrtps_00000000000000aa"));
  EXPECT_TRUE(Exists("fastrtps_00000000000000bb"));
  EXPECT_TRUE(Exists("fastrtps_port7400"));
}

TEST_F(ShmSweepTest, SegmentsFromBeforeSinceAreAnotherRunsAndStay) {
  Segment("fastrtps_0123456789abcdef", 600s);
  EXPECT_EQ(RemoveDeadShmSegments(dir_.string(), 10s, std::chrono::system_clock::now() - 60s), 0);
  EXPECT_TRUE(Exists("fastrtps_0123456789abcdef"));
  EXPECT_EQ(RemoveDeadShmSegments(dir_.string(), 10s, std::chrono::system_clock::now() - 900s), 1);
}

// A killed participant's own ports go; a live listener's and a domain's
// shared ports stay.
TEST_F(ShmSweepTest, RemovesDeadParticipantsPortsButNotLiveOnesOrTheSharedPorts) {
  Segment("fastrtps_port57660", 60s);  // dead listener: lock file left, unlocked
  std::ofstream(dir_ / "sem.fastrtps_port57660_mutex") << "x";
  std::ofstream(dir_ / "fastrtps_port57661") << "x";  // lock file already removed by a peer
  fs::last_write_time(dir_ / "fastrtps_port57661", fs::file_time_type::clock::now() - 60s);
  Segment("fastrtps_port57662", 60s);  // live listener
  Segment("fastrtps_port57650", 60s);  // domain 201's shared port
  Segment("fastrtps_port57651", 60s);
  const int held = ::open((dir_ / "fastrtps_port57662_el").c_str(), O_RDWR);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(RemoveDeadShmSegments(dir_.string(), 10s), 2);
  ::close(held);
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port57660"));
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port57660_el"));
  EXPECT_FALSE(fs::exists(dir_ / "sem.fastrtps_port57660_mutex"));
  EXPECT_FALSE(fs::exists(dir_ / "fastrtps_port57661"));
  EXPECT_TRUE(Exists("fastrtps_port57662"));
  EXPECT_TRUE(Exists("fastrtps_port57650"));
  EXPECT_TRUE(Exists("fastrtps_port57651"));
}

// A mapping of a port segment that was removed from /dev/shm is marked
// " (deleted)" by the kernel; only those count, each port once.
TEST(DeletedShmPortsTest, FindsThePortSegmentsRemovedUnderTheProcess) {
  const std::string maps =
      "7f00-7f10 rw-s 00000000 00:1a 11 /dev/shm/fastrtps_port7412 (deleted)\n"
      "7f10-7f20 rw-s 00000000 00:1a 12 /dev/shm/fastrtps_port7413\n"
      "7f20-7f30 rw-s 00000000 00:1a 13 /dev/shm/fastrtps_3f2a9c11d0e4b5a6 (deleted)\n"
      "7f30-7f40 rw-s 00001000 00:1a 11 /dev/shm/fastrtps_port7412 (deleted)\n"
      "7f40-7f50 r-xp 00000000 08:01 99 /usr/lib/libfastrtps.so.2.9 (deleted)\n"
      "7f50-7f60 rw-s 00000000 00:1a 14 /dev/shm/fastrtps_port7400 (deleted)";
  EXPECT_EQ(DeletedShmPorts(maps), (std::vector<int>{7412, 7400}));
  EXPECT_TRUE(DeletedShmPorts("").empty());
  EXPECT_TRUE(DeletedShmPorts("7f00-7f10 rw-s 0 00:1a 11 /dev/shm/fastrtps_port7412\n").empty());
}

TEST_F(ShmSweepTest, AMissingDirectoryRemovesNothing) {
  EXPECT_EQ(RemoveDeadShmSegments((dir_ / "none").string(), 10s), 0);
}

}  // namespace
}  // namespace dtd3::dds
