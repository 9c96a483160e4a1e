#include "model/actnorm.h"

#include <cmath>

namespace svr {

ActNorm::ActNorm(ParameterSet& parameters, const std::string& prefix, int size, int num_classes)
    : bias_(parameters.add(prefix + ".bias", ad::Matrix::Zero(num_classes, size))),
      log_scale_(parameters.add(prefix + ".log_scale", ad::Matrix::Zero(num_classes, size))) {}

ad::Var ActNorm::forward(const ad::Var& x, const std::vector<Eigen::Index>& classes, ad::Var& log_det) const {
  const ad::Var log_scale = ad::gather_rows(log_scale_, classes);
  log_det = ad::sum_cols(log_scale);
  return ad::mul(ad::add(x, ad::gather_rows(bias_, classes)), ad::exp(log_scale));
}

ad::Var ActNorm::inverse(const ad::Var& y, const std::vector<Eigen::Index>& classes) const {
  return ad::sub(ad::mul(y, ad::exp(ad::scale(ad::gather_rows(log_scale_, classes), -1.0f))),
                 ad::gather_rows(bias_, classes));
}

void ActNorm::initialize(const ad::Matrix& x, const std::vector<Eigen::Index>& classes,
                         const ad::Matrix& target_mean) {
  ad::Matrix& bias = bias_.mutable_value();
  ad::Matrix& log_scale = log_scale_.mutable_value();
  for (Eigen::Index c = 0; c < bias.rows(); ++c) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(x.cols()), sum_squares = Eigen::VectorXd::Zero(x.cols());
    double count = 0;
    for (size_t i = 0; i < classes.size(); ++i) {
      if (classes[i] != c) continue;
      const Eigen::VectorXd row = x.row(static_cast<Eigen::Index>(i)).transpose().cast<double>();
      sum += row;
      sum_squares += row.cwiseAbs2();
      ++count;
    }
    if (count < 2) continue;
    const Eigen::VectorXd mean = sum / count;
    const Eigen::VectorXd std = (sum_squares / count - mean.cwiseAbs2()).cwiseMax(1e-12).cwiseSqrt();
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
      // y = (x + b) / std with y's mean = target: b = target * std - mean.
      const double target = target_mean.size() ? target_mean(c, k) : 0.0;
      bias(c, k) = static_cast<float>(target * std(k) - mean(k));
      log_scale(c, k) = static_cast<float>(-std::log(std(k)));
    }
  }
}

}  // namespace svr
