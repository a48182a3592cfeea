# The perception front end's transport-free core (docs/PERCEPTION.md).
dtd3_library(dtd3_perception
  SOURCES
    atrem_data.cc
    atrem_inference.cc
    atrem_kernels.cc
    atrem_input.cc
    atrem_layout.cc
    fusion.cc
    pag_kf.cc
    perception_pipeline.cc
    track_bank.cc
  DEPS dtd3_env dtd3_proto Eigen3::Eigen)
# AtremInference's GEMMs (cblas.h from libopenblas-dev; the same OpenBLAS
# LibTorch runs on).
target_link_libraries(dtd3_perception PRIVATE openblas)
# The kernels vectorise only with these (atrem_kernels.h).
set_source_files_properties(atrem_kernels.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
if(DTD3_TSAN)
  # GCC instruments the ifunc resolvers of target_clones, which run while the
  # program is relocated, before TSan's runtime exists (a crash at start).
  # The kernels share no state between threads.
  set_source_files_properties(atrem_kernels.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math;-fno-sanitize=thread")
endif()

# The ATREM model directory, track predictor and front end: torch-free, they
# use only AtremPredictor's interface, so both builds of it compile them.
set(DTD3_ATREM_USER_SOURCES atrem_model.cc atrem_track_predictor.cc front_end.cc)
# ATREM, the LibTorch trajectory predictor and its trainer. A separate
# target so that code that only filters does not link LibTorch; torch is
# PRIVATE (atrem.h and atrem_trainer.h are torch-free).
dtd3_library(dtd3_atrem SOURCES atrem.cc ${DTD3_ATREM_USER_SOURCES} DEPS dtd3_perception)
target_link_libraries(dtd3_atrem PRIVATE ${TORCH_LIBRARIES})
# The same without LibTorch (atrem_lean.cc: Forward only, no TorchForward and
# no AtremTrainer), for a lean actor. Link it instead of dtd3_atrem, never
# beside it (both define AtremPredictor and the front end).
dtd3_library(dtd3_atrem_lean SOURCES atrem_lean.cc ${DTD3_ATREM_USER_SOURCES} DEPS dtd3_perception)

dtd3_test(perception_test
  SOURCES
    fusion_test.cc
    pag_kf_test.cc
    perception_pipeline_test.cc
    track_bank_test.cc
  DEPS dtd3_perception dtd3_config)
# Counts every operator new of its binary, so it has one of its own.
dtd3_test(perception_no_alloc_test SOURCES perception_no_alloc_test.cc DEPS dtd3_perception dtd3_config)

# Trains ATREM in-process for a bounded number of steps (~20 s on one core).
dtd3_test(atrem_test SOURCES atrem_test.cc DEPS dtd3_atrem dtd3_nn dtd3_config TIMEOUT 300)
# The torch-free fast path against the LibTorch forward.
dtd3_test(atrem_inference_test SOURCES atrem_inference_test.cc DEPS dtd3_atrem dtd3_nn dtd3_config)
# Counts every operator new of its binary, so it has one of its own.
dtd3_test(atrem_no_alloc_test SOURCES atrem_no_alloc_test.cc DEPS dtd3_atrem dtd3_nn dtd3_config)
dtd3_test(atrem_track_predictor_test SOURCES atrem_track_predictor_test.cc DEPS dtd3_atrem dtd3_nn dtd3_config)
# atrem_layout.h against the LibTorch AtremPredictor.
dtd3_test(atrem_layout_test SOURCES atrem_layout_test.cc DEPS dtd3_atrem dtd3_nn dtd3_config)
# The torch-free AtremPredictor and front end, in a binary that must not load LibTorch.
dtd3_test(atrem_lean_test SOURCES atrem_lean_test.cc DEPS dtd3_atrem_lean dtd3_nn_lean dtd3_config)
# Forward time per call for N = 5, 80, 320 tracks (JSON lines).
add_executable(atrem_bench atrem_bench.cc)
target_compile_options(atrem_bench PRIVATE ${DTD3_WARNINGS})
target_link_libraries(atrem_bench PRIVATE dtd3_atrem dtd3_nn)
