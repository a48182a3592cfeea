dtd3_library(dtd3_config
  SOURCES config.cc validate.cc
  DEPS dtd3_proto)
dtd3_test(config_test SOURCES config_test.cc DEPS dtd3_config)
