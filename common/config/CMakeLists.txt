dtd3_library(dtd3_config
  SOURCES config.cc validate.cc policy_input.cc
  DEPS dtd3_proto)
dtd3_test(config_test SOURCES config_test.cc DEPS dtd3_config)
dtd3_test(policy_input_test SOURCES policy_input_test.cc DEPS dtd3_config)
