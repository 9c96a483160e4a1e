// Multi-actnorm: y = (x + bias[c]) * exp(log_scale[c]) with one (bias, log_scale) row per
// class c (the style of the frame); a single class is the plain actnorm of Glow.
#pragma once

#include <vector>

#include "model/parameters.h"

namespace svr {

class ActNorm {
 public:
  ActNorm(ParameterSet& parameters, const std::string& prefix, int size, int num_classes);

  // Rows are frames; classes[i] is row i's class. log_det: rows x 1.
  ad::Var forward(const ad::Var& x, const std::vector<Eigen::Index>& classes, ad::Var& log_det) const;
  ad::Var inverse(const ad::Var& y, const std::vector<Eigen::Index>& classes) const;

  // Data-dependent initialisation: each class's output gets mean `target_mean.row(c)` (or
  // 0 when target_mean is empty) and unit standard deviation per channel. A class with no
  // rows keeps bias 0 and log_scale 0.
  void initialize(const ad::Matrix& x, const std::vector<Eigen::Index>& classes,
                  const ad::Matrix& target_mean);

 private:
  ad::Var bias_;       // classes x size
  ad::Var log_scale_;  // classes x size
};

}  // namespace svr
