# The build's git commit (build_info.h), regenerated at every build and
# rewritten only when it changes: its own target, so that only what links
# it relinks after a commit.
add_custom_target(dtd3_build_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_commit.h
          -P ${PROJECT_SOURCE_DIR}/deploy/cmake/build_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_commit.h)
dtd3_library(dtd3_build_info SOURCES build_info.cc)
target_include_directories(dtd3_build_info PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(dtd3_build_info dtd3_build_commit)

dtd3_library(dtd3_util SOURCES blas_core.cc logging.cc shutdown.cc DEPS spdlog::spdlog ${CMAKE_DL_LIBS})
dtd3_test(blas_core_test SOURCES blas_core_test.cc DEPS dtd3_util ${CMAKE_DL_LIBS})
dtd3_test(phase_clock_test SOURCES phase_clock_test.cc DEPS dtd3_util)
