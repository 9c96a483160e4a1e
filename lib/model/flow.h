// FlowSMM (model/config.h describes it): the whole flow, data <-> latent, over a batch of
// sequences. Rows are modelled frames, sequence by sequence (SequenceLayout); the
// caller builds each row's condition (see model/batch.h).
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "model/actnorm.h"
#include "model/coupling.h"
#include "model/invertible_linear.h"
#include "model/latent.h"
#include "model/linear_step.h"

namespace svr {

struct FlowInput {
  SequenceLayout layout;
  ad::Var condition;                  // rows x condition_size (a constant)
  std::vector<Eigen::Index> styles;   // per row, for multi-actnorm and the latent
};

// The content whose one-hot row `row` of a condition holds (model/config.h, content_column).
Eigen::Index condition_content(const FlowConfig& config, const ad::Matrix& condition, Eigen::Index row);

class Flow {
 public:
  explicit Flow(const FlowConfig& config);
  Flow(const Flow&) = delete;
  Flow& operator=(const Flow&) = delete;

  const FlowConfig& config() const { return config_; }
  ParameterSet& parameters() { return parameters_; }
  const ParameterSet& parameters() const { return parameters_; }
  const Latent& latent() const { return *latent_; }
  void set_latent_means(ad::Matrix means);

  struct Encoded {
    ad::Var z;        // rows x pose_size
    ad::Var log_det;  // rows x 1: log |det dz/dx|
  };
  Encoded forward(const ad::Var& x, const FlowInput& input) const;  // data -> latent
  ad::Var inverse(const ad::Var& z, const FlowInput& input) const;  // latent -> data
  // -log p(x | context) per row: -(log p(z) + log_det).
  ad::Var negative_log_likelihood(const ad::Var& x, const FlowInput& input) const;

  // Generation frame by frame: the inverse for one new frame of each of a batch of
  // sequences (rows: z, their conditions, styles), equal to inverse() of the whole
  // sequences at their last frame; the state holds the attention caches.
  struct GenerationState {
    std::vector<AttentionCache> steps;
    std::vector<ad::Matrix> inverses;  // of each step's 1x1 map, then of the linear step's M
  };
  ad::Matrix inverse_next(const ad::Matrix& z, const ad::Matrix& condition, const std::vector<Eigen::Index>& styles,
                          GenerationState& state) const;

  // Data-dependent initialisation on one batch that holds every style: the linear step's
  // closed-form fit, then each actnorm in turn on its own input (the last one aiming each
  // style at its latent mean).
  void initialize(const ad::Matrix& x, const FlowInput& input);

 private:
  std::vector<Eigen::Index> actnorm_classes(const FlowInput& input) const;
  ad::Var context_code(const FlowInput& input) const;

  FlowConfig config_;
  ParameterSet parameters_;
  ad::Var code_weight_, code_bias_;
  std::unique_ptr<LinearStep> linear_step_;
  struct Step {
    std::unique_ptr<ActNorm> actnorm;
    std::unique_ptr<InvertibleLinear> linear;
    std::unique_ptr<Coupling> coupling;
  };
  std::vector<Step> steps_;
  std::unique_ptr<Latent> latent_;
};

}  // namespace svr
