#include "app/supervisor.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

namespace dtd3::app {
namespace {

// Runs `sh -c script` under a supervisor, on `cpus`, and waits (<= 10 s).
int RunToEnd(const std::string& script, const std::vector<int>& cpus) {
  Supervisor sup;
  const int i = sup.Start("sh", false, {"/bin/sh", "-c", script}, cpus);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (sup.children()[i].running && std::chrono::steady_clock::now() < deadline) {
    sup.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(sup.children()[i].running) << "the child did not end within 10 s";
  return sup.children()[i].exit_code;
}

std::string AllowedList(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Cpus_allowed_list:", 0) == 0) return line.substr(line.find_first_not_of(" \t", 18));
  }
  return "";
}

TEST(SupervisorTest, AChildRunsOnTheCpusItWasGiven) {
  const std::vector<int> mine = AllowedCpus();
  ASSERT_FALSE(mine.empty());
  const std::string out = ::testing::TempDir() + "/supervisor_cpus.txt";
  ASSERT_EQ(RunToEnd("cat /proc/self/status > " + out, {mine.back()}), 0);
  EXPECT_EQ(AllowedList(out), std::to_string(mine.back()));
}

TEST(SupervisorTest, WithoutCpusAChildKeepsTheSupervisors) {
  const std::vector<int> mine = AllowedCpus();
  const std::string out = ::testing::TempDir() + "/supervisor_cpus_all.txt";
  ASSERT_EQ(RunToEnd("cat /proc/self/status > " + out, {}), 0);
  const std::string got = AllowedList(out);
  EXPECT_FALSE(got.empty());
  if (mine.size() > 1) {
    EXPECT_NE(got, std::to_string(mine.back())) << "a child without cpus was pinned";
  }
}

}  // namespace
}  // namespace dtd3::app
