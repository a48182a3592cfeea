# The perception front end's transport-free core (docs/PERCEPTION.md).
dtd3_library(dtd3_perception
  SOURCES
    fusion.cc
    pag_kf.cc
    track_bank.cc
  DEPS dtd3_env dtd3_proto Eigen3::Eigen)

dtd3_test(perception_test
  SOURCES
    fusion_test.cc
    pag_kf_test.cc
    track_bank_test.cc
  DEPS dtd3_perception dtd3_config)
# Counts every operator new of its binary, so it has one of its own.
dtd3_test(perception_no_alloc_test SOURCES perception_no_alloc_test.cc DEPS dtd3_perception dtd3_config)
