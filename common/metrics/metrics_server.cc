#include "common/metrics/metrics_server.h"

#include <sys/socket.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <httplib.h>
#include <thread>

#include "common/metrics/exposition.h"

namespace dtd3::metrics {

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
};

util::StatusOr<std::unique_ptr<MetricsServer>> MetricsServer::Start(const std::string& address, int port,
                                                                    Render render) {
  auto impl = std::make_unique<Impl>();
  httplib::Server& s = impl->server;
  // A scrape is one small GET: two connection threads, no keep-alive (a
  // Prometheus holding a connection must not starve another client).
  s.new_task_queue = [] { return new httplib::ThreadPool(2); };
  s.set_keep_alive_max_count(1);
  s.set_read_timeout(5, 0);
  s.set_write_timeout(5, 0);
  s.set_socket_options([](socket_t sock) {
    int yes = 1;  // restartable right away (TIME_WAIT), but never shared
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  s.Get("/metrics", [render = std::move(render)](const httplib::Request&, httplib::Response& res) {
    res.set_content(render(), kExpositionContentType);
  });
  errno = 0;
  int bound = port;
  bool ok = false;
  if (port == 0) {
    bound = s.bind_to_any_port(address);
    ok = bound > 0;
  } else {
    ok = s.bind_to_port(address, port);
  }
  if (!ok) {
    const int e = errno;
    return util::Status::InvalidArgument("cannot listen on " + address + ":" + std::to_string(port) + ": " +
                                         (e != 0 ? std::strerror(e) : "not an address of this host"));
  }
  impl->thread = std::thread([srv = &impl->server] { srv->listen_after_bind(); });
  return std::unique_ptr<MetricsServer>(new MetricsServer(std::move(impl), bound));
}

MetricsServer::MetricsServer(std::unique_ptr<Impl> impl, int port) : impl_(std::move(impl)), port_(port) {}

MetricsServer::~MetricsServer() {
  // httplib's stop() is a no-op until the listening loop runs: wait for it
  // (it starts at once; the bound covers a loop that already ended).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!impl_->server.is_running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->server.stop();
  impl_->thread.join();
}

}  // namespace dtd3::metrics
