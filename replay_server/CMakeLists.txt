# Replay server: transport-free core (table, selectors, rate limiter, sequence
# tracker, snapshots). The DDS service layer comes on top of dtd3_replay_core.
dtd3_library(dtd3_replay_core
  SOURCES
    transition.cc
    sum_tree.cc
    selectors/slot_set.cc
    selectors/uniform_selector.cc
    selectors/prioritized_selector.cc
    rate_limiter.cc
    replay_config.cc
    table.cc
    sequence_tracker.cc
    snapshot.cc
    replay_bench.cc
  DEPS dtd3_proto dtd3_config)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of snapshot blocks
target_link_libraries(dtd3_replay_core PUBLIC Threads::Threads PRIVATE ZLIB::ZLIB)

dtd3_test(replay_sum_tree_test SOURCES sum_tree_test.cc DEPS dtd3_replay_core)
dtd3_test(replay_selectors_test
  SOURCES selectors/uniform_selector_test.cc selectors/prioritized_selector_test.cc
  DEPS dtd3_replay_core)
dtd3_test(replay_rate_limiter_test SOURCES rate_limiter_test.cc DEPS dtd3_replay_core)
dtd3_test(replay_table_test SOURCES table_test.cc replay_config_test.cc zeroed_allocator_test.cc DEPS dtd3_replay_core)


dtd3_test(replay_sequence_tracker_test SOURCES sequence_tracker_test.cc DEPS dtd3_replay_core)
dtd3_test(replay_snapshot_test SOURCES snapshot_test.cc DEPS dtd3_replay_core)
dtd3_test(replay_sender_registry_test SOURCES sender_registry_test.cc DEPS dtd3_replay_service)

# The DDS service layer.
dtd3_library(dtd3_replay_service
  SOURCES replay_service.cc replay_snapshots.cc sender_registry.cc
  DEPS dtd3_replay_core dtd3_dds dtd3_util)
# The service in-process, over real DDS on a domain of its own.
dtd3_test(replay_service_test SOURCES replay_service_test.cc DEPS dtd3_replay_service TIMEOUT 120)
