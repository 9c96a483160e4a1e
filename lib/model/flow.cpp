#include "model/flow.h"

#include <Eigen/LU>

namespace svr {

Flow::Flow(const FlowConfig& config) : config_(config) {
  config_.validate();
  // The linear step's tensors come first: the trainer's optimiser groups rely on it.
  if (config.linear_step)
    linear_step_ = std::make_unique<LinearStep>(parameters_, "linear_step", config.pose_size, config.condition_size());
  code_weight_ = parameters_.add("context.weight", xavier_uniform(config.condition_size(), config.context_width,
                                                                  "context", config.seed));
  code_bias_ = parameters_.add("context.bias", ad::Matrix::Zero(1, config.context_width));
  for (int k = 0; k < config.num_steps; ++k) {
    const std::string at = "steps." + std::to_string(k);
    Step step;
    step.actnorm = std::make_unique<ActNorm>(parameters_, at + ".actnorm", config.pose_size,
                                             config.actnorm_classes());
    step.linear = std::make_unique<InvertibleLinear>(parameters_, at + ".linear", config.pose_size,
                                                     config.seed * 1000003ULL + static_cast<std::uint64_t>(k));
    step.coupling = std::make_unique<Coupling>(parameters_, at + ".coupling", config);
    steps_.push_back(std::move(step));
  }
  latent_ = std::make_unique<Latent>(config);
}

void Flow::set_latent_means(ad::Matrix means) { latent_ = std::make_unique<Latent>(config_, std::move(means)); }

Eigen::Index condition_content(const FlowConfig& config, const ad::Matrix& condition, Eigen::Index row) {
  Eigen::Index content = 0;
  condition.row(row).segment(config.content_column(0), config.num_contents).maxCoeff(&content);
  return content;
}

std::vector<Eigen::Index> Flow::actnorm_classes(const FlowInput& input) const {
  if (!config_.multi_actnorm) return std::vector<Eigen::Index>(input.styles.size(), 0);
  if (!config_.content_actnorm) return input.styles;
  std::vector<Eigen::Index> classes(input.styles.size());
  const ad::Matrix& condition = input.condition.value();
  for (size_t i = 0; i < classes.size(); ++i)
    classes[i] = input.styles[i] * config_.num_contents + condition_content(config_, condition, Eigen::Index(i));
  return classes;
}

ad::Var Flow::context_code(const FlowInput& input) const {
  return ad::gelu(ad::add_row(ad::matmul(input.condition, code_weight_), code_bias_));
}

Flow::Encoded Flow::forward(const ad::Var& x, const FlowInput& input) const {
  const ad::Var code = context_code(input);
  const std::vector<Eigen::Index> classes = actnorm_classes(input);
  std::vector<ad::Var> log_dets;
  ad::Var h = x, log_det;
  if (linear_step_) {
    h = linear_step_->forward(h, input.condition, log_det);
    log_dets.push_back(log_det);
  }
  for (const Step& step : steps_) {
    h = step.actnorm->forward(h, classes, log_det);
    log_dets.push_back(log_det);
    h = step.linear->forward(h, log_det);
    log_dets.push_back(log_det);
    h = step.coupling->forward(h, code, input.layout, log_det);
    log_dets.push_back(log_det);
  }
  ad::Var total = log_dets.front();
  for (size_t i = 1; i < log_dets.size(); ++i) total = ad::add(total, log_dets[i]);
  return {h, total};
}

ad::Var Flow::inverse(const ad::Var& z, const FlowInput& input) const {
  const ad::Var code = context_code(input);
  const std::vector<Eigen::Index> classes = actnorm_classes(input);
  ad::Var h = z;
  for (auto step = steps_.rbegin(); step != steps_.rend(); ++step) {
    h = step->coupling->inverse(h, code, input.layout);
    h = step->linear->inverse(h);
    h = step->actnorm->inverse(h, classes);
  }
  if (linear_step_) h = linear_step_->inverse(h, input.condition);
  return h;
}

ad::Matrix Flow::inverse_next(const ad::Matrix& z, const ad::Matrix& condition,
                              const std::vector<Eigen::Index>& styles, GenerationState& state) const {
  ad::NoGradGuard no_grad;
  FlowInput input{{static_cast<int>(z.rows()), 1}, ad::constant(condition), styles};
  const ad::Matrix code = context_code(input).value();
  const std::vector<Eigen::Index> classes = actnorm_classes(input);
  state.steps.resize(steps_.size());
  if (state.inverses.empty()) {  // the parameters are fixed during generation
    for (const Step& step : steps_) state.inverses.push_back(step.linear->inverse_matrix());
    if (linear_step_) state.inverses.push_back(linear_step_->inverse_whitening());
  }
  ad::Var h = ad::constant(z);
  for (size_t k = steps_.size(); k-- > 0;) {
    h = ad::constant(steps_[k].coupling->inverse_next(h.value(), code, state.steps[k]));
    h = steps_[k].linear->inverse(h, &state.inverses[k]);
    h = steps_[k].actnorm->inverse(h, classes);
  }
  if (linear_step_) h = linear_step_->inverse(h, input.condition, &state.inverses.back());
  return h.value();
}

ad::Var Flow::negative_log_likelihood(const ad::Var& x, const FlowInput& input) const {
  const Encoded encoded = forward(x, input);
  return ad::scale(ad::add(latent_->log_density(encoded.z, input.styles), encoded.log_det), -1.0f);
}

void Flow::initialize(const ad::Matrix& x, const FlowInput& input) {
  ad::NoGradGuard no_grad;
  const ad::Var code = context_code(input);
  const std::vector<Eigen::Index> classes = actnorm_classes(input);
  ad::Var h = ad::constant(x), log_det;
  if (linear_step_) {
    linear_step_->initialize(x, input.condition.value(), 1e-3);
    h = linear_step_->forward(h, input.condition, log_det);
  }
  for (size_t k = 0; k < steps_.size(); ++k) {
    const Step& step = steps_[k];
    ad::Matrix target;
    // The couplings start as the identity, so z = actnorm_K(h) W_K: aim each style's mean
    // at mu_s W_K^-1.
    if (k + 1 == steps_.size() && config_.multi_actnorm) {
      target = latent_->means() * step.linear->matrix().cast<double>().inverse().cast<float>();
      if (config_.content_actnorm) {  // class s * num_contents + c aims at style s's mean
        ad::Matrix per_pair(config_.actnorm_classes(), target.cols());
        for (int i = 0; i < per_pair.rows(); ++i) per_pair.row(i) = target.row(i / config_.num_contents);
        target = per_pair;
      }
    }
    step.actnorm->initialize(h.value(), classes, target);
    h = step.actnorm->forward(h, classes, log_det);
    h = step.linear->forward(h, log_det);
    h = step.coupling->forward(h, code, input.layout, log_det);
  }
}

}  // namespace svr
