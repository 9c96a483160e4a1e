#include "model/coupling.h"

namespace svr {

Coupling::Coupling(ParameterSet& p, const std::string& prefix, const FlowConfig& config)
    : transformer_(p, prefix + ".transformer", config),
      lower_size_(config.lower_size()),
      upper_size_(config.upper_size()),
      bound_(config.scale_bound) {
  const int d = config.model_width;
  input_weight_ = p.add(prefix + ".input.weight",
                        xavier_uniform(lower_size_ + config.context_width, d, prefix + ".input", config.seed));
  input_bias_ = p.add(prefix + ".input.bias", ad::Matrix::Zero(1, d));
  norm_gain_ = p.add(prefix + ".norm.gain", ad::Matrix::Ones(1, d));
  norm_bias_ = p.add(prefix + ".norm.bias", ad::Matrix::Zero(1, d));
  output_weight_ = p.add(prefix + ".output.weight", ad::Matrix::Zero(d, 2 * upper_size_));
  output_bias_ = p.add(prefix + ".output.bias", ad::Matrix::Zero(1, 2 * upper_size_));
}

void Coupling::shift_and_log_scale(const ad::Var& lower, const ad::Var& code, const SequenceLayout& layout,
                                   ad::Var& shift, ad::Var& log_scale) const {
  const ad::Var tokens = ad::add_row(ad::matmul(ad::concat_cols({lower, code}), input_weight_), input_bias_);
  output(transformer_.forward(tokens, layout), shift, log_scale);
}

void Coupling::output(const ad::Var& transformed, ad::Var& shift, ad::Var& log_scale) const {
  const ad::Var hidden = ad::layer_norm_rows(transformed, norm_gain_, norm_bias_);
  const ad::Var out = ad::add_row(ad::matmul(hidden, output_weight_), output_bias_);
  shift = ad::slice_cols(out, 0, upper_size_);
  log_scale = ad::scale(ad::tanh(ad::scale(ad::slice_cols(out, upper_size_, upper_size_), 1.0f / bound_)), bound_);
}

ad::Matrix Coupling::inverse_next(const ad::Matrix& y, const ad::Matrix& code, AttentionCache& cache) const {
  ad::NoGradGuard no_grad;
  const ad::Var lower = ad::constant(y.leftCols(lower_size_));
  const ad::Var tokens = ad::add_row(ad::matmul(ad::concat_cols({lower, ad::constant(code)}), input_weight_), input_bias_);
  ad::Var shift, log_scale;
  output(ad::constant(transformer_.next(tokens.value(), cache)), shift, log_scale);
  const ad::Var upper = ad::sub(
      ad::mul(ad::constant(y.rightCols(upper_size_)), ad::exp(ad::scale(log_scale, -1.0f))), shift);
  return ad::concat_cols({lower, upper}).value();
}

ad::Var Coupling::forward(const ad::Var& x, const ad::Var& code, const SequenceLayout& layout,
                          ad::Var& log_det) const {
  const ad::Var lower = ad::slice_cols(x, 0, lower_size_);
  ad::Var shift, log_scale;
  shift_and_log_scale(lower, code, layout, shift, log_scale);
  log_det = ad::sum_cols(log_scale);
  const ad::Var upper = ad::mul(ad::add(ad::slice_cols(x, lower_size_, upper_size_), shift), ad::exp(log_scale));
  return ad::concat_cols({lower, upper});
}

ad::Var Coupling::inverse(const ad::Var& y, const ad::Var& code, const SequenceLayout& layout) const {
  const ad::Var lower = ad::slice_cols(y, 0, lower_size_);
  ad::Var shift, log_scale;
  shift_and_log_scale(lower, code, layout, shift, log_scale);
  const ad::Var upper =
      ad::sub(ad::mul(ad::slice_cols(y, lower_size_, upper_size_), ad::exp(ad::scale(log_scale, -1.0f))), shift);
  return ad::concat_cols({lower, upper});
}

}  // namespace svr
