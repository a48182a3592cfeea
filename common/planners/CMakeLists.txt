dtd3_library(dtd3_planners SOURCES apf_planner.cc mpc_planner.cc track_filter.cc DEPS dtd3_env dtd3_proto)
dtd3_test(planners_test SOURCES apf_planner_test.cc mpc_planner_test.cc track_filter_test.cc DEPS dtd3_planners dtd3_eval dtd3_config)
# Counts every operator new of its binary, so it has one of its own.
dtd3_test(mpc_no_alloc_test SOURCES mpc_no_alloc_test.cc DEPS dtd3_planners dtd3_env dtd3_config)
