dtd3_library(dtd3_util SOURCES logging.cc shutdown.cc DEPS spdlog::spdlog)
dtd3_test(phase_clock_test SOURCES phase_clock_test.cc DEPS dtd3_util)
