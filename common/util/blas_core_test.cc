#include "common/util/blas_core.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>

namespace dtd3::util {
namespace {

TEST(BlasCoreTest, WithoutOpenBlasItSaysSo) {
  if (dlsym(RTLD_DEFAULT, "openblas_get_corename") != nullptr) GTEST_SKIP() << "OpenBLAS is loaded already";
  EXPECT_EQ(BlasCoreName(), "");
  EXPECT_EQ(DescribeBlasCore(), "not OpenBLAS");
}

TEST(BlasCoreTest, OpenBlassCoreAndItsOriginAreNamed) {
  void* blas = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_GLOBAL);
  ASSERT_NE(blas, nullptr) << "OpenBLAS (libopenblas0) is one of the project's dependencies: " << dlerror();
  const std::string core = BlasCoreName();
  ASSERT_FALSE(core.empty());
  const std::string d = DescribeBlasCore();
  EXPECT_EQ(d.rfind(core, 0), 0u) << d;
  const char* env = std::getenv("OPENBLAS_CORETYPE");
  EXPECT_NE(d.find(env != nullptr ? "OPENBLAS_CORETYPE=" : "(detected)"), std::string::npos) << d;
}

}  // namespace
}  // namespace dtd3::util
