#!/usr/bin/env bash
# Installs every Debian 12 package dtd3 needs to build, test and run.
# Idempotent; run as root (or with sudo). Nothing is downloaded from
# anywhere but Debian's archive.
#
#   deploy/install_deps.sh          build, test and run (what CI installs)
#   deploy/install_deps.sh --bench  also python3-torch, for the eager-PyTorch
#                                   reference that `dtd3 bench learner` runs
#                                   (DTD3_INSTALL_BENCH=1 does the same).
#                                   Without it the bench says the reference
#                                   was not run and prints no ratio.
set -euo pipefail

BENCH=${DTD3_INSTALL_BENCH:-0}
for arg in "$@"; do
  case "$arg" in
    --bench) BENCH=1 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "install_deps: unknown argument '$arg' (see --help)" >&2; exit 2 ;;
  esac
done

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  python3                               # deploy/check_docs.py, the run scripts' CSV rows, the bench's reference
  python3-dev pybind11-dev python3-numpy  # the `dtd3` Python module (python/, docs/PYTHON.md)
  python3-pytest                        # its tests
  libfastrtps-dev fastddsgen            # Fast DDS 2.9 + IDL compiler
  libtorch-dev libopenblas0-pthread     # LibTorch 1.13 CPU on a threaded OpenBLAS (18x faster than reference BLAS)
  libopenblas-dev                       # cblas.h + libopenblas.so: ATREM's torch-free forward calls sgemm directly
  libeigen3-dev                         # PAG-KF
  libprotobuf-dev protobuf-compiler     # configuration and reports
  libspdlog-dev                         # logging
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev                          # argument parsing for the dtd3 subcommands
  libcpp-httplib-dev                    # --metrics-port: Prometheus /metrics over HTTP
  prometheus                            # tests only: a real Prometheus scraping a cluster (its service is not used)
  libcairo2-dev                         # episode pictures (PNG)
  openssl                               # DDS Security certificates
  libssl-dev                            # signed weights: HMAC-SHA256 (common/dds/weights_signature.h)
  fastdds-tools                         # `fastdds discovery`: the discovery server for hosts without multicast
  iproute2                              # tests only: network namespaces as hosts (multihost_test)
  clang libclang-rt-14-dev llvm         # fuzzing and sanitizers: clang++, libFuzzer/ASan/UBSan runtimes, llvm-symbolizer
)
if [ "$BENCH" = 1 ]; then
  PACKAGES+=(python3-torch)             # optional: PyTorch reference of `dtd3 bench learner`
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install_deps: done"
