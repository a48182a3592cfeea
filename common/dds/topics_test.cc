#include "common/dds/topics.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace dtd3::dds {
namespace {

TEST(TopicsTest, NamesAreUniqueAndEveryTopicHasAWriterAndAReader) {
  std::set<std::string_view> names;
  for (const TopicInfo& t : topics::kAll) {
    EXPECT_TRUE(names.insert(t.name).second) << "topic " << t.name << " declared twice";
    EXPECT_NE(t.writers, 0) << t.name;
    EXPECT_NE(t.readers, 0) << t.name;
    EXPECT_GT(t.writer_depth, 0) << t.name;
    EXPECT_GT(t.reader_depth, 0) << t.name;
  }
}

// What secure mode grants (deploy/security/make_pki.sh, lines
// `grant ROLE "published" "subscribed"`) is exactly what the table says each
// role writes and reads: a topic added to the table without a grant would
// fail in secure mode only, and a grant without a topic is a hole.
TEST(TopicsTest, SecureModeGrantsAreExactlyTheTablesWritersAndReaders) {
  std::ifstream in(std::string(DTD3_SOURCE_DIR) + "/deploy/security/make_pki.sh");
  ASSERT_TRUE(in) << "cannot read deploy/security/make_pki.sh";
  const std::regex grant_line(R"re(^grant (\w+) "([^"]*)" "([^"]*)"\s*$)re");
  std::map<std::string, std::set<std::string>> granted_pub, granted_sub;
  std::string line;
  int grants = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, grant_line)) continue;
    ++grants;
    std::istringstream pub(m[2].str()), sub(m[3].str());
    for (std::string t; pub >> t;) granted_pub[m[1]].insert(t);
    for (std::string t; sub >> t;) granted_sub[m[1]].insert(t);
  }
  ASSERT_EQ(grants, 4) << "expected one grant line per role";
  for (SecurityRole role : {SecurityRole::kLearner, SecurityRole::kReplay, SecurityRole::kActor,
                            SecurityRole::kObserver}) {
    std::set<std::string> pub, sub;
    for (const TopicInfo& t : topics::kAll) {
      if (t.writers & RoleBit(role)) pub.insert(std::string(t.name));
      if (t.readers & RoleBit(role)) sub.insert(std::string(t.name));
    }
    const std::string name = SecurityRoleName(role);
    EXPECT_EQ(granted_pub[name], pub) << "published topics of " << name;
    EXPECT_EQ(granted_sub[name], sub) << "subscribed topics of " << name;
  }
}

}  // namespace
}  // namespace dtd3::dds
