#include "model/adam.h"

#include <cmath>
#include <string>
#include <unordered_set>

#include "core/error.h"

namespace svr::ad {
namespace {

void check_learning_rate(float learning_rate) {
  if (!(learning_rate >= 0.0f) || !std::isfinite(learning_rate))
    throw UsageError("Adam: learning rate must be finite and >= 0, got " + std::to_string(learning_rate));
}

std::string shape_of(const Matrix& m) {
  return "[" + std::to_string(m.rows()) + " x " + std::to_string(m.cols()) + "]";
}

}  // namespace

Adam::Adam(std::vector<Var> parameters, AdamOptions options) : options_(options) {
  check_learning_rate(options.learning_rate);
  if (!(options.beta1 >= 0.0f && options.beta1 < 1.0f) || !(options.beta2 >= 0.0f && options.beta2 < 1.0f))
    throw UsageError("Adam: beta1 and beta2 must be in [0, 1), got " + std::to_string(options.beta1) + " and " +
                     std::to_string(options.beta2));
  if (!(options.epsilon > 0.0f)) throw UsageError("Adam: epsilon must be > 0, got " + std::to_string(options.epsilon));
  append(std::move(parameters), 1.0f);
}

void Adam::add_group(std::vector<Var> parameters, float learning_rate_multiplier) {
  if (!(learning_rate_multiplier > 0.0f) || !std::isfinite(learning_rate_multiplier))
    throw UsageError("Adam::add_group: learning rate multiplier must be finite and > 0, got " +
                     std::to_string(learning_rate_multiplier));
  append(std::move(parameters), learning_rate_multiplier);
}

void Adam::append(std::vector<Var> parameters, float learning_rate_multiplier) {
  std::unordered_set<const Matrix*> known;
  for (const Var& p : parameters_) known.insert(&p.value());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Var& p = parameters[i];
    if (!p.is_parameter())
      throw UsageError("Adam: parameters[" + std::to_string(i) + "] is not a parameter() Var");
    if (!known.insert(&p.value()).second)
      throw UsageError("Adam: parameters[" + std::to_string(i) + "] is already optimised");
  }
  for (Var& p : parameters) {
    state_.first_moments.push_back(Matrix::Zero(p.rows(), p.cols()));
    state_.second_moments.push_back(Matrix::Zero(p.rows(), p.cols()));
    multipliers_.push_back(learning_rate_multiplier);
    parameters_.push_back(std::move(p));
  }
}

void Adam::step() {
  ++state_.step_count;
  const double t = static_cast<double>(state_.step_count);
  const double bias_correction1 = 1.0 - std::pow(double(options_.beta1), t);
  const double bias_correction2 = 1.0 - std::pow(double(options_.beta2), t);
  const float beta1 = options_.beta1, beta2 = options_.beta2, epsilon = options_.epsilon;
  const float inverse_sqrt_bias2 = static_cast<float>(1.0 / std::sqrt(bias_correction2));
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const float step_size = static_cast<float>(double(options_.learning_rate) * multipliers_[i] / bias_correction1);
    auto m = state_.first_moments[i].array();
    auto v = state_.second_moments[i].array();
    const auto g = parameters_[i].grad().array();
    m = beta1 * m + (1.0f - beta1) * g;
    v = beta2 * v + (1.0f - beta2) * g.square();
    parameters_[i].mutable_value().array() -= step_size * m / (v.sqrt() * inverse_sqrt_bias2 + epsilon);
  }
}

void Adam::zero_grad() {
  for (const Var& p : parameters_) p.zero_grad();
}

void Adam::set_learning_rate(float learning_rate) {
  check_learning_rate(learning_rate);
  options_.learning_rate = learning_rate;
}

void Adam::load_state(AdamState state) {
  if (state.step_count < 0) throw UsageError("Adam::load_state: negative step count");
  if (state.first_moments.size() != parameters_.size() || state.second_moments.size() != parameters_.size())
    throw UsageError("Adam::load_state: moments for " + std::to_string(state.first_moments.size()) + " and " +
                     std::to_string(state.second_moments.size()) + " parameters, expected " +
                     std::to_string(parameters_.size()));
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const Matrix& value = parameters_[i].value();
    for (const Matrix* moment : {&state.first_moments[i], &state.second_moments[i]})
      if (moment->rows() != value.rows() || moment->cols() != value.cols())
        throw UsageError("Adam::load_state: moment of parameter " + std::to_string(i) + " is " +
                         shape_of(*moment) + ", expected " + shape_of(value));
  }
  state_ = std::move(state);
}

}  // namespace svr::ad
