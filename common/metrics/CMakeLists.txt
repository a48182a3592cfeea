# Prometheus metrics: the transport-free registry and its text exposition,
# the status-JSON mapping, and the HTTP server (cpp-httplib, linked only here).
dtd3_library(dtd3_metrics SOURCES exposition.cc status_metrics.cc jsonl_file.cc DEPS dtd3_util)
dtd3_test(metrics_exposition_test SOURCES exposition_test.cc status_metrics_test.cc DEPS dtd3_metrics)
# metrics.jsonl, one whole line at a time, through a full disk (jsonl_file.h).
dtd3_test(jsonl_file_test SOURCES jsonl_file_test.cc DEPS dtd3_metrics)

dtd3_library(dtd3_metrics_server SOURCES metrics_server.cc DEPS dtd3_metrics)
target_link_libraries(dtd3_metrics_server PRIVATE PkgConfig::HTTPLIB)
dtd3_test(metrics_server_test SOURCES metrics_server_test.cc DEPS dtd3_metrics_server PkgConfig::HTTPLIB)
