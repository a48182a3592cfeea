dtd3_library(dtd3_dds SOURCES dds_context.cc qos.cc security.cc DEPS dtd3_wire dtd3_proto dtd3_util dtd3_metrics fastrtps)
