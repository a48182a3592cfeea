# A policy from `dtd3 export` outside the project's services: LibTorch's
# torch::jit::load and the simulator's C++ API (README, "Exporting a policy").
add_executable(run_exported_policy run_exported_policy.cc)
target_compile_options(run_exported_policy PRIVATE ${DTD3_WARNINGS})
target_link_libraries(run_exported_policy PRIVATE dtd3_policy_export dtd3_env dtd3_config ${TORCH_LIBRARIES})

# A checkpoint without a cluster, exported by `dtd3 export`, driven through one
# episode; the same export refused by an environment of another layout.
add_test(NAME example_run_exported_policy
  COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf $d' EXIT
    \"$1\" $d/ckpt
    \"$2\" export --checkpoint $d/ckpt --out $d/export
    \"$3\" $d/export \"$4/deploy/configs/s1d1.textproto\" 3 | grep -E '^outcome (goal|collision|out_of_bounds|timeout) steps [0-9]+'
    if \"$3\" $d/export '' 3 env.observation=PAPER agent.network=MLP 2> $d/err; then exit 1; fi
    grep -q 'observation layout EGOCENTRIC' $d/err"
  sh $<TARGET_FILE:dtd3_make_test_checkpoint> $<TARGET_FILE:dtd3> $<TARGET_FILE:run_exported_policy> ${PROJECT_SOURCE_DIR})
set_tests_properties(example_run_exported_policy PROPERTIES TIMEOUT 120 ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# examples/python_rollout.py is run by a test of python/CMakeLists.txt (where the interpreter is found).
