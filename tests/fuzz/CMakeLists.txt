# libFuzzer targets (docs/FUZZING.md). Included from the top level only with
# -DDTD3_FUZZ=ON (clang), which compiles every source with
# -fsanitize=fuzzer-no-link,address,undefined; each target here links
# -fsanitize=fuzzer. `cmake --build build-fuzz --target fuzz` builds them
# all and only the libraries they need (deploy/fuzz.sh does that).
add_custom_target(fuzz)

# dtd3_fuzzer(name SOURCES ... DEPS ...): one libFuzzer executable.
function(dtd3_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${DTD3_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz ${name})
endfunction()

dtd3_fuzzer(fuzz_config SOURCES config_fuzzer.cc DEPS dtd3_config dtd3_replay_core)
dtd3_fuzzer(fuzz_transition_batch SOURCES transition_batch_fuzzer.cc DEPS dtd3_wire_checks dtd3_replay_core)
dtd3_fuzzer(fuzz_sample_request SOURCES sample_request_fuzzer.cc DEPS dtd3_wire_checks dtd3_replay_core)
dtd3_fuzzer(fuzz_priority_update SOURCES priority_update_fuzzer.cc DEPS dtd3_wire_checks dtd3_replay_core)
dtd3_fuzzer(fuzz_weights SOURCES weights_fuzzer.cc ${PROJECT_SOURCE_DIR}/actor/weights_bundle.cc
  ${PROJECT_SOURCE_DIR}/actor/weights_version_gate.cc DEPS dtd3_wire)
# lagrange.cc alone: dtd3_learner would bring every agent (LibTorch).
dtd3_fuzzer(fuzz_episode_report SOURCES episode_report_fuzzer.cc ${PROJECT_SOURCE_DIR}/learner/lagrange.cc
  DEPS dtd3_wire_checks dtd3_config)
dtd3_fuzzer(fuzz_insert_credit SOURCES insert_credit_fuzzer.cc ${PROJECT_SOURCE_DIR}/actor/insert_credit_gate.cc
  DEPS dtd3_wire_checks)
dtd3_fuzzer(fuzz_status SOURCES status_fuzzer.cc DEPS dtd3_wire_checks dtd3_monitor_table)
dtd3_fuzzer(fuzz_snapshot SOURCES snapshot_fuzzer.cc DEPS dtd3_replay_core)
# The evaluation loader: checkpoint.cc and the PolicyNetwork (LibTorch).
dtd3_fuzzer(fuzz_checkpoint SOURCES checkpoint_fuzzer.cc ${PROJECT_SOURCE_DIR}/learner/checkpoint.cc
  DEPS dtd3_nn dtd3_proto dtd3_build_info)

# Writes the generated seeds (tests/fuzz/corpus/*; see make_seeds.cc).
add_executable(fuzz_make_seeds make_seeds.cc ${PROJECT_SOURCE_DIR}/learner/checkpoint.cc)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fuzz_make_seeds PRIVATE ${DTD3_WARNINGS})
target_link_libraries(fuzz_make_seeds PRIVATE dtd3_wire dtd3_replay_core dtd3_nn dtd3_proto dtd3_build_info)

# Every library with annotated locking (util::Mutex, GUARDED_BY), compiled by
# clang with -Werror=thread-safety: deploy/fuzz.sh builds it beside the
# targets. The replay core is already in the fuzz targets above.
add_custom_target(thread_safety)
add_dependencies(thread_safety dtd3_replay_core dtd3_replay_service dtd3_dds dtd3_metrics dtd3_test_harness
  thread_safety_services)
# The learner's and the actor's services (each has an annotated mutex):
# their objects only. The analysis is done by the compiler, and linking them
# would build every agent, LibTorch included, with clang.
add_library(thread_safety_services OBJECT ${PROJECT_SOURCE_DIR}/learner/learner_service.cc
  ${PROJECT_SOURCE_DIR}/actor/actor_service.cc ${PROJECT_SOURCE_DIR}/actor/actor_core.cc)
target_include_directories(thread_safety_services PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(thread_safety_services PRIVATE ${DTD3_WARNINGS})
target_link_libraries(thread_safety_services PRIVATE dtd3_proto dtd3_wire dtd3_dds dtd3_util dtd3_config Eigen3::Eigen spdlog::spdlog)
