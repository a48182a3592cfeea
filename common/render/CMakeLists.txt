dtd3_library(dtd3_render SOURCES episode_renderer.cc DEPS PkgConfig::CAIRO)
