# The `dtd3` Python module (pybind11 from Debian's pybind11-dev), built into
# ${CMAKE_BINARY_DIR}/python: `PYTHONPATH=build/python python3 -c "import dtd3"`
# (docs/PYTHON.md). Not in the sanitizer builds (an instrumented module
# cannot load into an uninstrumented interpreter).
set(PYBIND11_FINDPYTHON ON)
# Debian's interpreter, the one python3-numpy and python3-pytest install
# into (a pyenv or venv python3 earlier on PATH has neither).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG REQUIRED)

# The module's C++ (transport-free: no DDS).
pybind11_add_module(dtd3_python MODULE module.cc py_vector_env.cc py_policy.cc scenario_config.cc)
set_target_properties(dtd3_python PROPERTIES OUTPUT_NAME dtd3 LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_compile_options(dtd3_python PRIVATE ${DTD3_WARNINGS})
target_include_directories(dtd3_python PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(dtd3_python PRIVATE DTD3_DEFAULT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/deploy/configs")
target_link_libraries(dtd3_python PRIVATE dtd3_checkpoint_policy dtd3_eval dtd3_planners dtd3_env dtd3_config
  dtd3_experiment dtd3_plot dtd3_util)

# A checkpoint without a cluster, for the tests.
add_executable(dtd3_make_test_checkpoint tests/make_checkpoint.cc)
target_compile_options(dtd3_make_test_checkpoint PRIVATE ${DTD3_WARNINGS})
target_link_libraries(dtd3_make_test_checkpoint PRIVATE dtd3_test_checkpoint dtd3_learner dtd3_env dtd3_config)

# The Python tests (pytest), one ctest entry each file.
foreach(test_file test_env test_policy test_evaluate test_export)
  add_test(NAME python_${test_file}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/${test_file}.py)
  set_tests_properties(python_${test_file} PROPERTIES TIMEOUT 240 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OPENBLAS_NUM_THREADS=1;DTD3_BIN=${CMAKE_BINARY_DIR}/app/dtd3;DTD3_MAKE_CHECKPOINT=$<TARGET_FILE:dtd3_make_test_checkpoint>")
endforeach()

# Where Debian's python3 looks under the prefix (/usr/local/lib/python3.11/dist-packages).
# The Python loop example runs (the MPC drives copies to the goal).
add_test(NAME example_python_rollout
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python_rollout.py --scenario s1d1 --steps 150 --episodes 4)
set_tests_properties(example_python_rollout PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "'goal': [1-9].*evaluation .4 episodes" FAIL_REGULAR_EXPRESSION "Traceback"
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OPENBLAS_NUM_THREADS=1")

install(TARGETS dtd3_python LIBRARY DESTINATION lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
