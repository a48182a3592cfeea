dtd3_library(dtd3_render SOURCES episode_renderer.cc montage.cc DEPS PkgConfig::CAIRO)
dtd3_test(episode_renderer_test SOURCES episode_renderer_test.cc montage_test.cc DEPS dtd3_render)
