# Included from common/nn/CMakeLists.txt.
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
