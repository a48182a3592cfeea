# Multi-process tests: real dtd3 processes on per-test DDS domains and
# namespaces. Those that start a cluster run one at a time (SERIAL:
# RUN_SERIAL) so their timing does not depend on what else ctest runs on
# the two cores; those that start a cluster or train carry the label
# `multiprocess`: the sanitizer build (deploy/sanitize.sh) leaves them out.
# docs/TESTING.md says which test needs processes and why.
dtd3_library(dtd3_test_harness SOURCES cluster_harness.cc DEPS dtd3_config dtd3_dds GTest::gtest)
target_compile_definitions(dtd3_test_harness PRIVATE DTD3_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DTD3_BIN="${PROJECT_BINARY_DIR}/app/dtd3")

dtd3_test(cluster_test SOURCES cluster_test.cc DEPS dtd3_test_harness dtd3_supervisor dtd3_env dtd3_nn dtd3_weights_signature TIMEOUT 180 SERIAL LABELS multiprocess)
# The one training run: not RUN_SERIAL (tests/learning_test.cc says why),
# and started first, so the parallel tests run beside it (a serial test
# waits until nothing else runs).
dtd3_test(learning_test SOURCES learning_test.cc DEPS dtd3_test_harness TIMEOUT 1200 COST 10000 LABELS multiprocess)
add_dependencies(cluster_test dtd3)
# The three services in one process (no dtd3 processes): every agent kind
# trains by configuration alone. Not RUN_SERIAL: its waits are for counts,
# not for times.
dtd3_test(service_cluster_test SOURCES service_cluster_test.cc
  DEPS dtd3_test_harness dtd3_replay_service dtd3_learner_service dtd3_actor_service dtd3_config TIMEOUT 300)
dtd3_test(restart_test SOURCES restart_test.cc DEPS dtd3_test_harness dtd3_supervisor TIMEOUT 300 SERIAL LABELS multiprocess)
add_dependencies(restart_test dtd3)
dtd3_test(replay_restart_test SOURCES replay_restart_test.cc DEPS dtd3_test_harness dtd3_supervisor TIMEOUT 180 SERIAL LABELS multiprocess)
add_dependencies(replay_restart_test dtd3)
add_dependencies(learning_test dtd3)
dtd3_test(cli_test SOURCES cli_test.cc DEPS dtd3_test_harness)
add_dependencies(cli_test dtd3)
dtd3_test(plot_cli_test SOURCES plot_cli_test.cc DEPS dtd3_plot dtd3_test_harness)
add_dependencies(plot_cli_test dtd3)
# `dtd3 bench learner` on tiny sizes (runs the PyTorch reference when python3 has torch).
dtd3_test(learner_bench_cli_test SOURCES learner_bench_cli_test.cc DEPS dtd3_test_harness TIMEOUT 120 LABELS multiprocess)
add_dependencies(learner_bench_cli_test dtd3)
# --metrics-port, a real Prometheus scraping a cluster, dtd3 monitor --once --json.
dtd3_test(metrics_cluster_test SOURCES metrics_cluster_test.cc
  DEPS dtd3_test_harness dtd3_supervisor dtd3_metrics_server PkgConfig::HTTPLIB TIMEOUT 240 SERIAL LABELS multiprocess)
add_dependencies(metrics_cluster_test dtd3)
# ATREM trained online through `dtd3 launch`, the bundle, eval of its checkpoint.
dtd3_test(perception_cluster_test SOURCES perception_cluster_test.cc DEPS dtd3_test_harness dtd3_supervisor TIMEOUT 240 SERIAL LABELS multiprocess)
add_dependencies(perception_cluster_test dtd3)
# Secure mode: a secure cluster trains; outsiders get nothing in or out; permissions bind.
dtd3_test(security_cluster_test SOURCES security_cluster_test.cc DEPS dtd3_test_harness dtd3_supervisor dtd3_env TIMEOUT 300 SERIAL LABELS multiprocess)
add_dependencies(security_cluster_test dtd3)
# Three network namespaces as hosts, a Fast DDS discovery server, one actor's
# link down and up (root only; skips otherwise).
dtd3_test(multihost_test SOURCES multihost_test.cc DEPS dtd3_test_harness dtd3_supervisor TIMEOUT 240 SERIAL LABELS multiprocess)
add_dependencies(multihost_test dtd3)
# The teacher's action from the rollout worker through a replay table to the learner's batch.
dtd3_test(teacher_block_test SOURCES teacher_block_test.cc DEPS dtd3_actor_core dtd3_perception dtd3_replay_core)
# `dtd3 experiment` on tiny tables: made, rerun skipped, interrupted and resumed.
dtd3_test(experiment_cli_test SOURCES experiment_cli_test.cc DEPS dtd3_test_harness dtd3_supervisor dtd3_experiment
  TIMEOUT 600 LABELS multiprocess)
