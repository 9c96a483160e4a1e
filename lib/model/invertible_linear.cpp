#include "model/invertible_linear.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <random>

namespace svr {

namespace {

ad::Matrix random_rotation(int size, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd gaussian(size, size);
  for (Eigen::Index i = 0; i < gaussian.size(); ++i) gaussian.data()[i] = normal(generator);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(gaussian).householderQ();
  return q.cast<float>();
}

}  // namespace

InvertibleLinear::InvertibleLinear(ParameterSet& parameters, const std::string& prefix, int size,
                                   std::uint64_t seed) {
  const ad::Matrix rotation = random_rotation(size, seed);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(rotation.cast<double>());
  // Eigen: P_lu * W = L * U, so W = P_lu^T * L * U.
  permutation_ = lu.permutationP().transpose().toDenseMatrix().cast<float>();
  const Eigen::MatrixXd packed = lu.matrixLU();
  ad::Matrix lower = packed.triangularView<Eigen::StrictlyLower>().toDenseMatrix().cast<float>();
  ad::Matrix upper = packed.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cast<float>();
  sign_.resize(1, size);
  ad::Matrix log_diagonal(1, size);
  for (int k = 0; k < size; ++k) {
    sign_(0, k) = packed(k, k) < 0 ? -1.0f : 1.0f;
    log_diagonal(0, k) = static_cast<float>(std::log(std::abs(packed(k, k))));
  }
  lower_mask_ = ad::Matrix::Ones(size, size).triangularView<Eigen::StrictlyLower>();
  upper_mask_ = ad::Matrix::Ones(size, size).triangularView<Eigen::StrictlyUpper>();
  identity_ = ad::Matrix::Identity(size, size);
  lower_ = parameters.add(prefix + ".lower", std::move(lower));
  upper_ = parameters.add(prefix + ".upper", std::move(upper));
  log_diagonal_ = parameters.add(prefix + ".log_diagonal", std::move(log_diagonal));
}

ad::Var InvertibleLinear::weight() const {
  const ad::Var l = ad::add(ad::mul(lower_, ad::constant(lower_mask_)), ad::constant(identity_));
  const ad::Var diagonal = ad::mul_row(ad::constant(identity_), ad::mul(ad::exp(log_diagonal_), ad::constant(sign_)));
  const ad::Var u = ad::add(ad::mul(upper_, ad::constant(upper_mask_)), diagonal);
  return ad::matmul(ad::constant(permutation_), ad::matmul(l, u));
}

ad::Var InvertibleLinear::forward(const ad::Var& x, ad::Var& log_det) const {
  log_det = ad::matmul(ad::constant(ad::Matrix::Ones(x.rows(), 1)), ad::sum(log_diagonal_));
  return ad::matmul(x, weight());
}

ad::Var InvertibleLinear::inverse(const ad::Var& y, const ad::Matrix* inverse_matrix) const {
  return ad::matmul(y, inverse_matrix ? ad::constant(*inverse_matrix) : ad::inverse(weight()));
}

ad::Matrix InvertibleLinear::inverse_matrix() const {
  ad::NoGradGuard no_grad;
  return ad::inverse(weight()).value();
}

ad::Matrix InvertibleLinear::matrix() const {
  ad::NoGradGuard no_grad;
  return weight().value();
}

}  // namespace svr
