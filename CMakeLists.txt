cmake_minimum_required(VERSION 3.22)
project(dtd3 LANGUAGES CXX VERSION 0.1.0)

# Dynamic-TD3 over DDS. One library target per component (see
# docs/ARCHITECTURE.md) and one `dtd3` executable with subcommands.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into the Python module (python/), a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1")

# Sanitizer builds (docs/FUZZING.md), each in its own build directory:
#   DTD3_FUZZ=ON      clang only: every source with
#                     -fsanitize=fuzzer-no-link,address,undefined and the
#                     libFuzzer targets of tests/fuzz (deploy/fuzz.sh).
#   DTD3_SANITIZE=ON  gcc or clang: everything with ASan + UBSan, for the
#                     unit tests (deploy/sanitize.sh).
#   DTD3_TSAN=ON      gcc or clang: everything with ThreadSanitizer, for
#                     the in-process service and core tests (deploy/tsan.sh).
# UBSan findings abort (-fno-sanitize-recover), so a test or fuzz run fails.
option(DTD3_FUZZ "Build the libFuzzer targets (clang; ASan + UBSan everywhere)" OFF)
option(DTD3_SANITIZE "Build everything with ASan + UBSan" OFF)
option(DTD3_TSAN "Build everything with ThreadSanitizer" OFF)
set(DTD3_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
if(DTD3_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DTD3_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION: the libFuzzer convention for
  # "checksums are not checked" (replay_server/snapshot.cc).
  add_compile_options(-fsanitize=fuzzer-no-link ${DTD3_SANITIZER_FLAGS})
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  add_link_options(-fsanitize=address,undefined)
elseif(DTD3_SANITIZE)
  add_compile_options(${DTD3_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
elseif(DTD3_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Protobuf REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(Torch REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Debian's cpp-httplib is split: httplib.h plus libcpp-httplib.so, whose
# build flags (OpenSSL, zlib, brotli) the header must see: use its .pc.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Warnings for our own code only (generated and third-party headers are
# included as SYSTEM).
set(DTD3_WARNINGS -Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Locking checked by the compiler: a GUARDED_BY member touched without its
  # mutex fails the build (common/util/thread_annotations.h). The fuzz build
  # (deploy/fuzz.sh, in .ci/run) is the clang build.
  list(APPEND DTD3_WARNINGS -Wthread-safety -Werror=thread-safety)
endif()

# Every target sees includes relative to the repository root
# ("common/env/uav_env.h") and to the build tree ("idl/config.pb.h").
function(dtd3_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${DTD3_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

enable_testing()
include(GoogleTest)
# dtd3_test(name SOURCES ... DEPS ... [TIMEOUT s] [SERIAL] [COST c]
# [LABELS ...]): one GoogleTest binary, registered with ctest test by test.
# COST orders a first run (no CTestCostData.txt yet, as in CI): the
# highest starts first.
function(dtd3_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT;COST" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${DTD3_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(DTD3_SANITIZE)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 3")  # sanitized code runs 2-5x slower
  elseif(DTD3_TSAN)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 5")  # ThreadSanitizer: 5-15x slower
  endif()
  # Paths tests need are compiled in (robust against ctest's list quoting).
  target_compile_definitions(${name} PRIVATE DTD3_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DTD3_BIN="${PROJECT_BINARY_DIR}/app/dtd3")
  set(props TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  if(ARG_COST)
    list(APPEND props COST ${ARG_COST})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(replay_server)
add_subdirectory(learner)
add_subdirectory(actor)
add_subdirectory(app)
add_subdirectory(tests)
if(NOT DTD3_FUZZ AND NOT DTD3_SANITIZE AND NOT DTD3_TSAN)
  add_subdirectory(python)    # needs dtd3_make_test_checkpoint for its tests
  add_subdirectory(examples)  # its test uses python/'s checkpoint maker
endif()
if(DTD3_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
