# What a role checks in a message it takes off the network (wire_checks.h):
# pure functions over the generated types, shared by the services, their
# tests and the fuzz targets (tests/fuzz/).
dtd3_library(dtd3_wire_checks SOURCES wire_checks.cc DEPS dtd3_wire)
dtd3_test(wire_checks_test SOURCES wire_checks_test.cc DEPS dtd3_wire_checks)

dtd3_library(dtd3_dds SOURCES dds_context.cc qos.cc security.cc DEPS dtd3_wire dtd3_wire_checks dtd3_proto dtd3_util dtd3_metrics dtd3_shm_sweep fastrtps)
# The topic table (topics.h) against the grants of secure mode.
dtd3_test(topics_test SOURCES topics_test.cc DEPS dtd3_dds)
# TypedReader's writer key and reception time (endpoints.h), over real DDS.
dtd3_test(endpoints_test SOURCES endpoints_test.cc DEPS dtd3_dds)

# Signed weights in open mode (weights_signature.h): HMAC-SHA256 with OpenSSL.
find_package(OpenSSL REQUIRED)
dtd3_library(dtd3_weights_signature SOURCES weights_signature.cc DEPS dtd3_wire dtd3_config)
target_link_libraries(dtd3_weights_signature PRIVATE OpenSSL::Crypto)
dtd3_test(weights_signature_test SOURCES weights_signature_test.cc DEPS dtd3_weights_signature)

# The transition's field list and the layout generated from it
# (transition_fields.h, layout.h).
dtd3_test(layout_test SOURCES layout_test.cc DEPS dtd3_util)

# Which DDS writer a single-sender stream is taken from (source_pin.h):
# header-only, transport-free.
dtd3_test(source_pin_test SOURCES source_pin_test.cc DEPS dtd3_util)
# Per-writer sequence state of a many-sender stream (writer_sequence.h):
# header-only, transport-free.
dtd3_test(writer_sequence_test SOURCES writer_sequence_test.cc DEPS dtd3_util)
# Removes the shm segments of dead processes (shm_sweep.h; dtd3 launch),
# and tells a live lock file from a dead one (also DdsContext).
dtd3_library(dtd3_shm_sweep SOURCES shm_sweep.cc)
dtd3_test(shm_sweep_test SOURCES shm_sweep_test.cc DEPS dtd3_shm_sweep)
