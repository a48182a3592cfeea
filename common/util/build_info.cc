#include "common/util/build_info.h"

#include "build_commit.h"  // generated into the build tree by deploy/cmake/build_commit.cmake

namespace dtd3::util {

const char* BuildCommit() { return DTD3_BUILD_COMMIT; }

}  // namespace dtd3::util
