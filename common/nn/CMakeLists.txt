# dtd3_nn: LibTorch networks shared by actors and the learner. The public
# header (policy.h) is torch-free (mlp.h and network.h are private to
# common/nn and learner/); torch is linked PRIVATE so it does not
# leak include paths or flags into components that only run a policy.
dtd3_library(dtd3_nn SOURCES policy.cc network.cc obs_normalizer.cc)
target_link_libraries(dtd3_nn PRIVATE ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})

dtd3_test(policy_test SOURCES policy_test.cc DEPS dtd3_nn)
dtd3_test(obs_normalizer_test SOURCES obs_normalizer_test.cc DEPS dtd3_nn)
dtd3_test(set_encoder_test SOURCES set_encoder_test.cc DEPS dtd3_nn)
# network.h is private and includes torch, so its test links torch itself.
dtd3_test(network_test SOURCES network_test.cc DEPS dtd3_nn ${TORCH_LIBRARIES})
