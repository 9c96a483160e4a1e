#include "model/linear_step.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "core/error.h"

namespace svr {

LinearStep::LinearStep(ParameterSet& parameters, const std::string& prefix, int size, int condition_size)
    : weight_(parameters.add(prefix + ".weight", ad::Matrix::Zero(condition_size, size))),
      bias_(parameters.add(prefix + ".bias", ad::Matrix::Zero(1, size))),
      upper_(parameters.add(prefix + ".upper", ad::Matrix::Zero(size, size))),
      log_diagonal_(parameters.add(prefix + ".log_diagonal", ad::Matrix::Zero(1, size))),
      upper_mask_(ad::Matrix::Ones(size, size).triangularView<Eigen::StrictlyUpper>()),
      identity_(ad::Matrix::Identity(size, size)) {}

ad::Var LinearStep::whitening() const {
  return ad::add(ad::mul(upper_, ad::constant(upper_mask_)),
                 ad::mul_row(ad::constant(identity_), ad::exp(log_diagonal_)));
}

ad::Var LinearStep::forward(const ad::Var& x, const ad::Var& condition, ad::Var& log_det) const {
  log_det = ad::matmul(ad::constant(ad::Matrix::Ones(x.rows(), 1)), ad::sum(log_diagonal_));
  const ad::Var prediction = ad::add_row(ad::matmul(condition, weight_), bias_);
  return ad::matmul(ad::sub(x, prediction), whitening());
}

ad::Var LinearStep::inverse(const ad::Var& y, const ad::Var& condition, const ad::Matrix* inverse_whitening) const {
  const ad::Var prediction = ad::add_row(ad::matmul(condition, weight_), bias_);
  return ad::add(ad::matmul(y, inverse_whitening ? ad::constant(*inverse_whitening) : ad::inverse(whitening())),
                 prediction);
}

ad::Matrix LinearStep::inverse_whitening() const {
  ad::NoGradGuard no_grad;
  return ad::inverse(whitening()).value();
}

void LinearStep::initialize(const ad::Matrix& x, const ad::Matrix& condition, double ridge) {
  const Eigen::Index n = x.rows(), k = condition.cols();
  if (n < 2) throw InputError("the linear step needs at least two frames to fit");
  Eigen::MatrixXd design(n, k + 1);
  design << condition.cast<double>(), Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd gram = design.transpose() * design;
  gram.diagonal().head(k).array() += ridge * static_cast<double>(n);
  const Eigen::MatrixXd solution = gram.ldlt().solve(design.transpose() * x.cast<double>());
  const Eigen::MatrixXd residual = x.cast<double>() - design * solution;
  Eigen::MatrixXd covariance = residual.transpose() * residual / static_cast<double>(n);
  covariance.diagonal().array() += 1e-6;
  const Eigen::MatrixXd lower = covariance.llt().matrixL();
  // y = r M with cov(y) = M^T S M = I for M = L^{-T}.
  const Eigen::MatrixXd whitening = lower.inverse().transpose();
  weight_.mutable_value() = solution.topRows(k).cast<float>();
  bias_.mutable_value() = solution.bottomRows(1).cast<float>();
  upper_.mutable_value() = whitening.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cast<float>();
  log_diagonal_.mutable_value() = whitening.diagonal().array().log().transpose().cast<float>();
}

}  // namespace svr
