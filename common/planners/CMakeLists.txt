dtd3_library(dtd3_planners SOURCES apf_planner.cc DEPS dtd3_proto)
