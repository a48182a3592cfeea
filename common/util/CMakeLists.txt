dtd3_library(dtd3_util SOURCES logging.cc shutdown.cc DEPS spdlog::spdlog)
