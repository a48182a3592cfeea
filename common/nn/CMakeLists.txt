# dtd3_nn_core: the torch-free half of common/nn (parameter layouts, counts,
# hashes and names: policy_layout.h; the MLP forward over a flat vector:
# mlp_forward.h; the observation normaliser). Both implementations of
# policy.h link it, so they compute all of that with the same code.
dtd3_library(dtd3_nn_core SOURCES policy_layout.cc mlp_forward.cc obs_normalizer.cc)
target_link_libraries(dtd3_nn_core PRIVATE openblas ${CMAKE_DL_LIBS})
# The element-wise loops around the GEMMs vectorise only at -O3 (GCC's -O2
# cost model skips loops of unknown length).
set_source_files_properties(mlp_forward.cc PROPERTIES COMPILE_OPTIONS "-O3")

# dtd3_nn: LibTorch networks shared by actors and the learner. The public
# header (policy.h) is torch-free (mlp.h and network.h are private to
# common/nn and learner/); torch is linked PRIVATE so it does not
# leak include paths or flags into components that only run a policy.
dtd3_library(dtd3_nn SOURCES policy.cc network.cc DEPS dtd3_nn_core)
target_link_libraries(dtd3_nn PRIVATE ${TORCH_LIBRARIES})

# dtd3_nn_lean: policy.h without LibTorch (policy_lean.cc: the MLP over
# mlp_forward.h, the set encoder over set_encoder_forward.h), for a lean
# actor. Link it instead of dtd3_nn, never beside it (both define
# PolicyNetwork).
dtd3_library(dtd3_nn_lean SOURCES policy_lean.cc DEPS dtd3_nn_core dtd3_set_encoder_forward)

dtd3_test(policy_test SOURCES policy_test.cc DEPS dtd3_nn)
dtd3_test(obs_normalizer_test SOURCES obs_normalizer_test.cc DEPS dtd3_nn)
dtd3_test(set_encoder_test SOURCES set_encoder_test.cc DEPS dtd3_nn)
# network.h is private and includes torch, so its test links torch itself.
dtd3_test(network_test SOURCES network_test.cc DEPS dtd3_nn ${TORCH_LIBRARIES})
# policy_layout.h and mlp_forward.h against the LibTorch modules and PolicyNetwork.
dtd3_test(policy_layout_test SOURCES policy_layout_test.cc DEPS dtd3_nn ${TORCH_LIBRARIES})
# The torch-free PolicyNetwork, in a binary that must not load LibTorch.
dtd3_test(policy_lean_test SOURCES policy_lean_test.cc DEPS dtd3_nn_lean)

# dtd3_set_encoder_forward: the set-encoder policy's forward without LibTorch
# (set_encoder_forward.h), for actors that do not link torch. OpenBLAS
# (cblas.h from libopenblas-dev; the same OpenBLAS LibTorch runs on) does
# its GEMMs; it must never link torch.
dtd3_library(dtd3_set_encoder_forward SOURCES set_encoder_forward.cc DEPS dtd3_nn_core)
target_link_libraries(dtd3_set_encoder_forward PRIVATE openblas)

# Against the LibTorch PolicyNetwork (dtd3_nn), on simulator states; prints
# the time per Forward of both.
dtd3_test(set_encoder_forward_test SOURCES set_encoder_forward_test.cc
  DEPS dtd3_set_encoder_forward dtd3_nn dtd3_env)
# The bias, ReLU and pooling loops vectorise only with these (at -O2 the
# ReLU is a data-dependent branch per value, ~a third of a batch-64 call).
set_source_files_properties(set_encoder_forward.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
