// Which OpenBLAS kernels this process runs, for the roles' start logs and
// the benches' JSON lines. OpenBLAS picks its kernels once, when it is
// loaded, from the CPU or from OPENBLAS_CORETYPE if that is set; the choice
// moves the learner's update rate by 1.4x on the project's machine, where
// the environment pinned it to Haswell (docs/BENCHMARKS.md, "OpenBLAS
// kernels"), so a figure without it cannot be compared with another.
#ifndef DTD3_COMMON_UTIL_BLAS_CORE_H_
#define DTD3_COMMON_UTIL_BLAS_CORE_H_

#include <string>

namespace dtd3::util {

// The core OpenBLAS runs in this process ("Cooperlake", "Haswell", ...), or
// "" when no OpenBLAS is loaded.
std::string BlasCoreName();

// The core and where it came from: "Cooperlake (detected)", "Haswell
// (OPENBLAS_CORETYPE=Haswell)", or "not OpenBLAS".
std::string DescribeBlasCore();

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_BLAS_CORE_H_
