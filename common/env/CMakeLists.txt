# The adversarial 2-D UAV simulator.
dtd3_library(dtd3_env
  SOURCES
    env_bench.cc
    observation.cc
    observation_names.cc
    rng.cc
    sensor.cc
    threat_motion.cc
    types.cc
    uav_env.cc
    vec_env.cc
  DEPS dtd3_proto)

dtd3_test(env_test
  SOURCES
    no_alloc_test.cc
    observation_test.cc
    observation_names_test.cc
    rng_test.cc
    sensor_test.cc
    threat_motion_test.cc
    uav_env_test.cc
    vec_env_test.cc
  DEPS dtd3_env)
