// The linear-Gaussian autoregressive step: y = (x - (c A + a)) M, with c the frame's
// context, M upper triangular with diagonal exp(log_diagonal). Fitted in closed form
// (ridge regression, then M = the inverse transposed Cholesky factor of the residual
// covariance), so the flow starts as the linear-Gaussian baseline and learns from there.
#pragma once

#include "model/parameters.h"

namespace svr {

class LinearStep {
 public:
  LinearStep(ParameterSet& parameters, const std::string& prefix, int size, int condition_size);

  ad::Var forward(const ad::Var& x, const ad::Var& condition, ad::Var& log_det) const;
  // `inverse_whitening`, when given, is M^-1 computed before (generation reuses it).
  ad::Var inverse(const ad::Var& y, const ad::Var& condition, const ad::Matrix* inverse_whitening = nullptr) const;
  ad::Matrix inverse_whitening() const;

  // Fits A, a and M to rows of x and their conditions; `ridge` regularises A.
  void initialize(const ad::Matrix& x, const ad::Matrix& condition, double ridge);

 private:
  ad::Var whitening() const;
  ad::Var weight_, bias_, upper_, log_diagonal_;
  ad::Matrix upper_mask_, identity_;
};

}  // namespace svr
