# Process supervision, shared by `dtd3 launch`, benchmarks and the
# multi-process tests.
dtd3_library(dtd3_supervisor SOURCES supervisor.cc restart_policy.cc)
dtd3_test(restart_policy_test SOURCES restart_policy_test.cc DEPS dtd3_supervisor)
dtd3_test(supervisor_test SOURCES supervisor_test.cc DEPS dtd3_supervisor)
# What `dtd3 monitor` knows of a run (transport-free).
dtd3_library(dtd3_monitor_table SOURCES monitor_table.cc DEPS dtd3_util)
dtd3_test(monitor_table_test SOURCES monitor_table_test.cc DEPS dtd3_monitor_table)

# `dtd3 experiment`'s core (process-free but for ProcessExecutor): the
# cells of Tables I and II, the resumable runner, the statistics and tables.
dtd3_library(dtd3_experiment SOURCES experiment/plan.cc experiment/runner.cc experiment/stats.cc experiment/tables.cc
  experiment/curves.cc experiment/pictures.cc DEPS dtd3_util dtd3_plot dtd3_render)
dtd3_test(experiment_test SOURCES experiment/plan_test.cc experiment/runner_test.cc experiment/stats_test.cc
  experiment/tables_test.cc experiment/curves_test.cc DEPS dtd3_experiment)

# What the role commands and both executables share (torch-free).
dtd3_library(dtd3_role_common SOURCES role_common.cc cli_main.cc DEPS dtd3_config dtd3_util dtd3_metrics dtd3_metrics_server)

# The `dtd3` executable: subcommands over the component libraries.
add_executable(dtd3 main.cc eval_command.cc bench_command.cc role_commands.cc actor_command.cc launch_command.cc monitor_command.cc
  plot_command.cc pretrain_atrem_command.cc experiment_command.cc export_command.cc bench/bench_util.cc bench/transport_bench.cc bench/weights_bench.cc bench/e2e_bench.cc bench/perception_bench.cc
  bench/learner_bench.cc)
target_compile_options(dtd3 PRIVATE ${DTD3_WARNINGS})
target_include_directories(dtd3 PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dtd3 PRIVATE dtd3_role_common dtd3_config dtd3_env dtd3_eval dtd3_perception dtd3_atrem dtd3_planners dtd3_render dtd3_util
  dtd3_checkpoint_policy dtd3_policy_export dtd3_replay_service dtd3_learner_service dtd3_actor_service dtd3_learner dtd3_dds dtd3_weights_signature dtd3_supervisor dtd3_nn dtd3_plot dtd3_metrics dtd3_metrics_server dtd3_monitor_table dtd3_experiment dtd3_shm_sweep)

# `dtd3 bench learner` runs the eager-PyTorch reference of the TD3 update
# with /usr/bin/python3; it looks for the script next to the executable
# (build tree) or in <prefix>/share/dtd3 (installed tree).
configure_file(${PROJECT_SOURCE_DIR}/learner/bench/td3_update_reference.py
  ${CMAKE_CURRENT_BINARY_DIR}/td3_update_reference.py COPYONLY)
# The lean actor: `dtd3 actor` without LibTorch (app/actor_main.cc); dtd3
# launch starts it when it sits next to dtd3. Links no torch library (the
# lean_actor_links_no_torch test checks the binary).
add_executable(dtd3-actor actor_main.cc actor_command.cc)
target_compile_options(dtd3-actor PRIVATE ${DTD3_WARNINGS})
target_include_directories(dtd3-actor PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dtd3-actor PRIVATE dtd3_role_common dtd3_actor_service_lean dtd3_config dtd3_util)
add_test(NAME lean_actor_links_no_torch
  COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -E 'libtorch|libc10|libgomp'" sh $<TARGET_FILE:dtd3-actor>)

install(TARGETS dtd3 dtd3-actor RUNTIME DESTINATION bin)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/learner/bench/td3_update_reference.py DESTINATION share/dtd3)
