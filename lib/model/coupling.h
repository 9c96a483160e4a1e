// The affine coupling: the first lower_size() channels pass unchanged and, with the frame's
// context code, drive a transformer whose last layer (zero at initialisation, so the step
// starts as the identity) gives a shift and a bounded log scale for the other channels:
//   hi' = (hi + shift) * exp(log_scale),  log_scale = bound * tanh(raw / bound).
#pragma once

#include "model/transformer.h"

namespace svr {

class Coupling {
 public:
  Coupling(ParameterSet& parameters, const std::string& prefix, const FlowConfig& config);

  ad::Var forward(const ad::Var& x, const ad::Var& code, const SequenceLayout& layout, ad::Var& log_det) const;
  ad::Var inverse(const ad::Var& y, const ad::Var& code, const SequenceLayout& layout) const;
  // The inverse for one new frame of each sequence (rows), with the attention cache.
  ad::Matrix inverse_next(const ad::Matrix& y, const ad::Matrix& code, AttentionCache& cache) const;

 private:
  void shift_and_log_scale(const ad::Var& lower, const ad::Var& code, const SequenceLayout& layout,
                           ad::Var& shift, ad::Var& log_scale) const;
  // From the transformer's output rows to the shift and the bounded log scale.
  void output(const ad::Var& hidden, ad::Var& shift, ad::Var& log_scale) const;
  Transformer transformer_;
  ad::Var input_weight_, input_bias_, norm_gain_, norm_bias_, output_weight_, output_bias_;
  int lower_size_, upper_size_;
  float bound_;
};

}  // namespace svr
