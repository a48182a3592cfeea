# Actor: transport-free rollout worker + the DDS actor service.
dtd3_library(dtd3_actor_core SOURCES rollout_worker.cc scenario_sampler.cc insert_credit_gate.cc atrem_sample_collector.cc weights_bundle.cc
  weights_version_gate.cc DEPS dtd3_env dtd3_proto dtd3_perception dtd3_wire)
# The perception front end is linked by whoever builds the pipeline (service, tests).
dtd3_test(rollout_worker_test SOURCES rollout_worker_test.cc DEPS dtd3_actor_core dtd3_perception dtd3_planners dtd3_nn)
dtd3_test(insert_credit_gate_test SOURCES insert_credit_gate_test.cc DEPS dtd3_actor_core)

# The service without a policy-network or ATREM build: dtd3_actor_service
# adds the LibTorch ones (dtd3 and the tests), dtd3_actor_service_lean the
# torch-free ones (the lean dtd3-actor executable, app/actor_main.cc).
dtd3_library(dtd3_actor_service_base SOURCES actor_core.cc actor_service.cc DEPS dtd3_actor_core dtd3_weights_signature dtd3_perception dtd3_dds dtd3_util dtd3_planners)
add_library(dtd3_actor_service INTERFACE)
target_link_libraries(dtd3_actor_service INTERFACE dtd3_actor_service_base dtd3_atrem dtd3_nn)
add_library(dtd3_actor_service_lean INTERFACE)
target_link_libraries(dtd3_actor_service_lean INTERFACE dtd3_actor_service_base dtd3_atrem_lean dtd3_nn_lean)
# The service in-process, over real DDS on a domain of its own.
dtd3_test(actor_service_test SOURCES actor_service_test.cc DEPS dtd3_actor_service dtd3_config TIMEOUT 180)
dtd3_test(weights_bundle_test SOURCES weights_bundle_test.cc DEPS dtd3_actor_core dtd3_nn)
dtd3_test(atrem_sample_collector_test SOURCES atrem_sample_collector_test.cc DEPS dtd3_actor_core dtd3_config)
dtd3_test(weights_version_gate_test SOURCES weights_version_gate_test.cc DEPS dtd3_actor_core)
dtd3_test(scenario_sampler_test SOURCES scenario_sampler_test.cc DEPS dtd3_actor_core dtd3_perception)
