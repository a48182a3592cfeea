dtd3_library(dtd3_render SOURCES episode_renderer.cc DEPS PkgConfig::CAIRO)
dtd3_test(episode_renderer_test SOURCES episode_renderer_test.cc DEPS dtd3_render)
