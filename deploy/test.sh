#!/usr/bin/env bash
# One command: install dependencies, build, run the whole test suite (ctest).
#   bash deploy/test.sh            (BUILD_DIR defaults to ./build)
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
echo "test.sh: dependencies took ${SECONDS} s"
BUILD_DIR=${BUILD_DIR:-build}
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
# ccache hits whatever directory the tree was cloned into.
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true} CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
start=$SECONDS
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD_DIR" -j "$(nproc)"
echo "test.sh: build took $((SECONDS - start)) s"
start=$SECONDS
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" --timeout 600
echo "test.sh: ctest took $((SECONDS - start)) s"
