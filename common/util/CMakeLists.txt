dtd3_library(dtd3_util SOURCES blas_core.cc logging.cc shutdown.cc DEPS spdlog::spdlog ${CMAKE_DL_LIBS})
dtd3_test(blas_core_test SOURCES blas_core_test.cc DEPS dtd3_util ${CMAKE_DL_LIBS})
dtd3_test(phase_clock_test SOURCES phase_clock_test.cc DEPS dtd3_util)
