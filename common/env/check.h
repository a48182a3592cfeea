// DTD3_ENV_CHECK: a broken internal invariant of the simulator kills the
// process with a message (CONVENTIONS.md: CHECK, never assert()). Input from
// outside is validated by common/config, not here. Named with a prefix so it
// cannot clash with the CHECK macros of LibTorch or glog.
#ifndef DTD3_COMMON_ENV_CHECK_H_
#define DTD3_COMMON_ENV_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define DTD3_ENV_CHECK(cond, msg)                                            \
  do {                                                                       \
    if (!(cond)) {                                                           \
      std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", __FILE__,        \
                   __LINE__, #cond, msg);                                    \
      std::abort();                                                          \
    }                                                                        \
  } while (0)

#endif  // DTD3_COMMON_ENV_CHECK_H_
