#include "model/latent.h"

#include <cmath>

#include "core/conventions.h"

namespace svr {

Latent::Latent(const FlowConfig& config) : kind_(config.latent), nu_(config.degrees_of_freedom) {
  means_ = ad::Matrix::Zero(config.num_styles, config.pose_size);
  if (kind_ == LatentKind::gaussian) return;
  std::mt19937_64 generator(config.seed * 0x9e3779b97f4a7c15ULL + 17);
  std::normal_distribution<float> normal;
  for (Eigen::Index i = 0; i < means_.size(); ++i) means_.data()[i] = normal(generator);
}

Latent::Latent(const FlowConfig& config, ad::Matrix means)
    : kind_(config.latent), nu_(config.degrees_of_freedom), means_(std::move(means)) {}

ad::Var Latent::log_density(const ad::Var& z, const std::vector<Eigen::Index>& styles) const {
  const double d = static_cast<double>(z.cols());
  const ad::Var centred = ad::sub(z, ad::constant(means_(styles, Eigen::all)));
  const ad::Var squared = ad::sum_cols(ad::square(centred));
  if (kind_ == LatentKind::student_t_mixture) {
    const double nu = nu_;
    const double normaliser = std::lgamma((nu + d) / 2) - std::lgamma(nu / 2) - d / 2 * std::log(nu * kPi);
    const ad::Var log_term = ad::log(ad::add_scalar(ad::scale(squared, static_cast<float>(1.0 / nu)), 1.0f));
    return ad::add_scalar(ad::scale(log_term, static_cast<float>(-(nu + d) / 2)), static_cast<float>(normaliser));
  }
  return ad::add_scalar(ad::scale(squared, -0.5f), static_cast<float>(-d / 2 * std::log(2 * kPi)));
}

ad::Matrix Latent::sample(const std::vector<Eigen::Index>& styles, float temperature,
                          std::mt19937_64& generator) const {
  std::normal_distribution<float> normal;
  ad::Matrix z(static_cast<Eigen::Index>(styles.size()), means_.cols());
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    const ad::Matrix e = ad::Matrix::NullaryExpr(1, means_.cols(), [&] { return normal(generator); });
    z.row(i) = draw(styles[static_cast<size_t>(i)], e, temperature, generator);
  }
  return z;
}

ad::Matrix Latent::draw(Eigen::Index style, const ad::Matrix& normal, float temperature,
                        std::mt19937_64& generator) const {
  // Student's t: a Gaussian divided by sqrt(u / nu), u ~ chi-square(nu).
  std::chi_squared_distribution<float> chi_squared(nu_);
  const float spread = kind_ == LatentKind::student_t_mixture ? std::sqrt(nu_ / chi_squared(generator)) : 1.0f;
  return means_.row(style) + (temperature * spread) * normal;
}

LatentSequence::LatentSequence(const Latent& latent, float correlation, std::mt19937_64 generator)
    : latent_(latent), correlation_(correlation), generator_(generator) {}

ad::Matrix LatentSequence::next(Eigen::Index style, float temperature) {
  std::normal_distribution<float> normal;
  const ad::Matrix fresh = ad::Matrix::NullaryExpr(1, latent_.means().cols(), [&] { return normal(generator_); });
  normal_ = normal_.size() ? correlation_ * normal_ + std::sqrt(1.0f - correlation_ * correlation_) * fresh : fresh;
  return latent_.draw(style, normal_, temperature, generator_);
}

}  // namespace svr
