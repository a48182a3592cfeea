// NetworkPolicy: a BatchPolicy over a nn::PolicyNetwork (the learned
// actor). One Forward per Act call (deterministic for either head); a
// network with the Gaussian head samples its own exploration (one
// PolicyNetwork::Sample per Sample call). Borrowing; not thread-safe with
// LoadFlatParameters on the same network.
#ifndef DTD3_COMMON_POLICY_NETWORK_POLICY_H_
#define DTD3_COMMON_POLICY_NETWORK_POLICY_H_

#include <string>

#include "common/nn/policy.h"
#include "common/policy/batch_policy.h"

namespace dtd3::policy {

class NetworkPolicy : public BatchPolicy {
 public:
  NetworkPolicy(nn::PolicyNetwork* network, std::string name) : network_(network), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int obs_dim() const override { return network_->obs_dim(); }
  int act_dim() const override { return network_->act_dim(); }
  void Act(const float* obs, int n, float* actions) override { network_->Forward(obs, n, actions); }
  bool samples_exploration() const override { return network_->head() == nn::PolicyHead::kGaussian; }
  void Sample(const float* obs, int n, const float* standard_normals, float* actions) override {
    network_->Sample(obs, n, standard_normals, actions);
  }

 private:
  nn::PolicyNetwork* network_;
  std::string name_;
};

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_NETWORK_POLICY_H_
