// Adam (Kingma & Ba 2015) over autodiff parameters, with the bias correction and the
// epsilon placement of PyTorch's torch.optim.Adam (no weight decay, no amsgrad):
//   m = beta1 m + (1 - beta1) g,   v = beta2 v + (1 - beta2) g^2,
//   p -= lr * multiplier / (1 - beta1^t) * m / (sqrt(v) / sqrt(1 - beta2^t) + epsilon).
// A parameter that no backward() reached since zero_grad() has g = 0 (its moments decay).
// The state (step count and both moments) is exposed so that a run restored from it, with
// the same learning rates, continues bit for bit as if it had not been interrupted.
#pragma once

#include <cstdint>
#include <vector>

#include "model/autodiff.h"

namespace svr::ad {

struct AdamOptions {
  float learning_rate = 1e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

// Everything step() depends on besides the parameters, their gradients and the learning
// rate; moments in parameter order.
struct AdamState {
  std::int64_t step_count = 0;
  std::vector<Matrix> first_moments;
  std::vector<Matrix> second_moments;
};

class Adam {
 public:
  // Parameters must be distinct parameter() Vars; options are checked (UsageError).
  explicit Adam(std::vector<Var> parameters, AdamOptions options = {});

  // More parameters, appended in order, whose learning rate is the optimiser's times
  // `learning_rate_multiplier` (> 0), e.g. larger for log-scale parameters.
  void add_group(std::vector<Var> parameters, float learning_rate_multiplier);

  // One update of every parameter from its grad(). Do not call while a graph that uses the
  // parameters is alive.
  void step();
  void zero_grad();

  void set_learning_rate(float learning_rate);
  float learning_rate() const { return options_.learning_rate; }
  const AdamOptions& options() const { return options_; }

  const std::vector<Var>& parameters() const { return parameters_; }
  float learning_rate_multiplier(std::size_t index) const { return multipliers_.at(index); }
  std::int64_t step_count() const { return state_.step_count; }
  const Matrix& first_moment(std::size_t index) const { return state_.first_moments.at(index); }
  const Matrix& second_moment(std::size_t index) const { return state_.second_moments.at(index); }

  const AdamState& state() const { return state_; }
  // Replaces the state with a saved one: one moment pair per parameter, of its shape, and a
  // step count >= 0 (UsageError otherwise).
  void load_state(AdamState state);

 private:
  void append(std::vector<Var> parameters, float learning_rate_multiplier);

  AdamOptions options_;
  std::vector<Var> parameters_;
  std::vector<float> multipliers_;
  AdamState state_;
};

}  // namespace svr::ad
