# dtd3_learner: off-policy agents behind the torch-free Agent interface
# (agent.h), the Lagrange multiplier, checkpoints, and the learner
# benchmark. LibTorch is linked PRIVATE and included only by the agents'
# .cc files (td3_core.h, via common/nn/network.h and mlp.h).
dtd3_library(dtd3_learner
  SOURCES agent.cc agent_factory.cc td3_core.cc td3_agent.cc ddpg_agent.cc entropy_bonus.cc dynamic_td3_agent.cc lagrange.cc checkpoint.cc fused_adam.cc
          learner_bench.cc sac_agent.cc
  DEPS dtd3_nn dtd3_proto dtd3_config dtd3_build_info)
target_link_libraries(dtd3_learner PRIVATE ${TORCH_LIBRARIES})
# The Adam loop is the one hot loop we own: let the compiler vectorise it.
set_source_files_properties(fused_adam.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")

dtd3_test(learner_test
  SOURCES td3_agent_test.cc ddpg_agent_test.cc td3_ee_agent_test.cc dynamic_td3_agent_test.cc checkpoint_test.cc
          set_encoder_agent_test.cc
  DEPS dtd3_learner dtd3_proto)
dtd3_test(entropy_bonus_test SOURCES entropy_bonus_test.cc DEPS dtd3_learner)
dtd3_test(sac_agent_test SOURCES sac_agent_test.cc DEPS dtd3_learner dtd3_proto)
dtd3_test(lagrange_test SOURCES lagrange_test.cc DEPS dtd3_learner dtd3_proto)
# Compares FusedAdam with torch::optim::Adam, so it needs torch itself.
dtd3_test(fused_adam_test
  SOURCES fused_adam_test.cc
  DEPS dtd3_learner ${TORCH_LIBRARIES})

# Checkpoint archives written through memory (td3_core.h SaveArchiveTo):
# a failed write is an exception, not an abort.
dtd3_test(archive_write_test SOURCES archive_write_test.cc DEPS dtd3_learner ${TORCH_LIBRARIES})

# The DDS service layer (torch-free: it talks to the agent through agent.h).
# ATREM's online training (atrem_online.h) is the learner's second model.
dtd3_library(dtd3_learner_atrem SOURCES atrem_online.cc DEPS dtd3_atrem dtd3_env dtd3_proto)
dtd3_test(atrem_online_test SOURCES atrem_online_test.cc DEPS dtd3_learner_atrem dtd3_perception dtd3_config dtd3_nn TIMEOUT 180)

# A checkpoint as a policy on raw observations (dtd3 eval, the Python
# module, dtd3 export): the actor, its policy-input record, its front end.
dtd3_library(dtd3_checkpoint_policy SOURCES checkpoint_policy.cc DEPS dtd3_learner dtd3_atrem dtd3_perception dtd3_config)
# dtd3 export: the actor as TorchScript with its manifest (policy_export.h).
dtd3_library(dtd3_policy_export SOURCES policy_export.cc DEPS dtd3_checkpoint_policy dtd3_env dtd3_nn)
target_link_libraries(dtd3_policy_export PRIVATE ${TORCH_LIBRARIES})
# Tests only: a checkpoint without a cluster (test_checkpoint.h).
dtd3_library(dtd3_test_checkpoint SOURCES test_checkpoint.cc DEPS dtd3_learner dtd3_env dtd3_config)
dtd3_test(policy_export_test SOURCES policy_export_test.cc checkpoint_policy_test.cc
  DEPS dtd3_policy_export dtd3_checkpoint_policy dtd3_test_checkpoint dtd3_learner dtd3_env ${TORCH_LIBRARIES})

dtd3_library(dtd3_learner_service SOURCES learner_service.cc learner_checkpoint.cc DEPS dtd3_learner dtd3_learner_atrem dtd3_config dtd3_dds dtd3_weights_signature dtd3_util)
# The numbered checkpoint copies on disk (torch-free, header-only).
dtd3_test(checkpoint_copies_test SOURCES checkpoint_copies_test.cc DEPS dtd3_util)
# The agent's view of a sampled batch (torch-free, header-only).
dtd3_test(batch_view_test SOURCES batch_view_test.cc DEPS dtd3_util)
# The service in-process, over real DDS on a domain of its own.
dtd3_test(learner_service_test SOURCES learner_service_test.cc DEPS dtd3_learner_service dtd3_config TIMEOUT 180)
dtd3_test(learner_checkpoint_test SOURCES learner_checkpoint_test.cc DEPS dtd3_learner_service dtd3_config)
