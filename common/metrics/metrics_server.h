// MetricsServer: serves GET /metrics (the Prometheus text exposition
// format, exposition.h) over HTTP with cpp-httplib, for `--metrics-port`.
//
// Owns one listening thread (and a pool of two connection threads inside
// httplib), started by Start and stopped and joined by the destructor.
// `render` is called from those threads, once per request; it must be
// thread-safe (Registry::Render is). Other paths answer 404.
// The port is bound exclusively (no SO_REUSEPORT, which httplib sets by
// default and which would let two processes share a port silently).
// httplib stays in metrics_server.cc.
#ifndef DTD3_COMMON_METRICS_METRICS_SERVER_H_
#define DTD3_COMMON_METRICS_METRICS_SERVER_H_

#include <functional>
#include <memory>
#include <string>

#include "common/util/status_or.h"

namespace dtd3::metrics {

class MetricsServer {
 public:
  using Render = std::function<std::string()>;

  // Binds `address`:`port` (port 0: any free port, see port()) and starts
  // serving. INVALID_ARGUMENT ("cannot listen on 127.0.0.1:9100: Address
  // already in use") if the port cannot be bound.
  [[nodiscard]] static util::StatusOr<std::unique_ptr<MetricsServer>> Start(const std::string& address, int port,
                                                                            Render render);
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  int port() const { return port_; }

 private:
  struct Impl;
  explicit MetricsServer(std::unique_ptr<Impl> impl, int port);
  std::unique_ptr<Impl> impl_;
  const int port_;
};

}  // namespace dtd3::metrics

#endif  // DTD3_COMMON_METRICS_METRICS_SERVER_H_
