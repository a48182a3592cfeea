dtd3_library(dtd3_eval SOURCES evaluator.cc DEPS dtd3_env dtd3_proto)
dtd3_test(evaluator_test SOURCES evaluator_test.cc DEPS dtd3_eval dtd3_perception dtd3_config)
