#include "common/metrics/metrics_server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>

namespace dtd3::metrics {
namespace {

TEST(MetricsServerTest, ServesRenderedTextOnGetMetrics) {
  std::atomic<int> calls{0};
  auto started = MetricsServer::Start("127.0.0.1", 0, [&] { return "m " + std::to_string(++calls) + "\n"; });
  ASSERT_TRUE(started.ok()) << started.status();
  const auto& server = *started;
  ASSERT_GT(server->port(), 0);
  httplib::Client client("127.0.0.1", server->port());
  client.set_connection_timeout(2, 0);
  client.set_read_timeout(2, 0);
  auto res = client.Get("/metrics");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, "m 1\n");
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
  res = client.Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->body, "m 2\n");
  res = client.Get("/other");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
}

TEST(MetricsServerTest, TakenPortIsAClearError) {
  auto first = MetricsServer::Start("127.0.0.1", 0, [] { return std::string(); });
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = MetricsServer::Start("127.0.0.1", (*first)->port(), [] { return std::string(); });
  EXPECT_EQ(second.status().code(), util::StatusCode::kInvalidArgument);
  const std::string error = second.status().message();
  EXPECT_NE(error.find("cannot listen on 127.0.0.1:" + std::to_string((*first)->port())), std::string::npos) << error;
  EXPECT_NE(error.find("in use"), std::string::npos) << error;
}

TEST(MetricsServerTest, StopsPromptlyRightAfterStart) {
  for (int i = 0; i < 20; ++i) {
    auto server = MetricsServer::Start("127.0.0.1", 0, [] { return std::string(); });
    ASSERT_TRUE(server.ok()) << server.status();
  }  // destructors join; ctest's timeout bounds a hang
}

TEST(MetricsServerTest, BadAddressIsAClearError) {
  auto server = MetricsServer::Start("203.0.113.77", 0, [] { return std::string(); });
  EXPECT_FALSE(server.ok());
  EXPECT_NE(server.status().message().find("cannot listen on 203.0.113.77:0"), std::string::npos) << server.status();
}

}  // namespace
}  // namespace dtd3::metrics
