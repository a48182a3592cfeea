// The git commit this build was made from ("1a2b3c4d5e6f", with "-dirty"
// when tracked files differed from it; "unknown" outside a git tree). The
// learner writes it into every checkpoint's manifest (learner/checkpoint.h),
// and `dtd3 export` into its manifest.
#ifndef DTD3_COMMON_UTIL_BUILD_INFO_H_
#define DTD3_COMMON_UTIL_BUILD_INFO_H_

namespace dtd3::util {

const char* BuildCommit();

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_BUILD_INFO_H_
