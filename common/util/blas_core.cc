#include "common/util/blas_core.h"

#include <dlfcn.h>

#include <cstdlib>

namespace dtd3::util {

std::string BlasCoreName() {
  using CoreName = char* (*)();
  auto* name = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (name == nullptr) return "";
  const char* n = name();
  return n == nullptr ? "" : n;
}

std::string DescribeBlasCore() {
  const std::string core = BlasCoreName();
  if (core.empty()) return "not OpenBLAS";
  const char* env = std::getenv("OPENBLAS_CORETYPE");
  return core + (env != nullptr ? " (OPENBLAS_CORETYPE=" + std::string(env) + ")" : " (detected)");
}

}  // namespace dtd3::util
