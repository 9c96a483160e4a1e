#include "model/latent.h"

#include <cmath>

#include "core/conventions.h"
#include "core/error.h"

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
  return draw(style, normal, temperature, spread(generator));
}

float Latent::spread(std::mt19937_64& generator) const {
  // Student's t: a Gaussian divided by sqrt(u / nu), u ~ chi-square(nu).
  if (kind_ != LatentKind::student_t_mixture) return 1.0f;
  std::chi_squared_distribution<float> chi_squared(nu_);
  return std::sqrt(nu_ / chi_squared(generator));
}

ad::Matrix Latent::draw(Eigen::Index style, const ad::Matrix& normal, float temperature, float spread) const {
  return means_.row(style) + (temperature * spread) * normal;
}

LatentProcess LatentProcess::correlation(double rho) {
  LatentProcess process;
  if (rho != 0.0) process.coefficients = {rho};
  check_latent_process(process, "latent correlation");
  return process;
}

LatentProcess LatentProcess::from_correlations(double lag1, double lag2) {
  const double denominator = 1.0 - lag1 * lag1;
  const std::string where = "latent correlations " + std::to_string(lag1) + " and " + std::to_string(lag2);
  if (!std::isfinite(lag1) || !std::isfinite(lag2) || !(denominator > 0.0))
    throw InputError("the latent correlations are not a stationary process's", where);
  LatentProcess process{{lag1 * (1.0 - lag2) / denominator, (lag2 - lag1 * lag1) / denominator}};
  check_latent_process(process, where);
  return process;
}

std::pair<double, double> LatentProcess::correlations() const {
  if (independent()) return {0.0, 0.0};
  const double a1 = coefficients[0], a2 = coefficients.size() > 1 ? coefficients[1] : 0.0;
  const double lag1 = a1 / (1.0 - a2);
  return {lag1, a1 * lag1 + a2};
}

void check_latent_process(const LatentProcess& process, const std::string& where) {
  const std::vector<double>& a = process.coefficients;
  if (a.size() > 2) throw InputError("a latent process has one or two coefficients, not " + std::to_string(a.size()), where);
  for (double v : a)
    if (!std::isfinite(v)) throw InputError("a latent process coefficient is not finite", where);
  const double a1 = a.empty() ? 0.0 : a[0], a2 = a.size() > 1 ? a[1] : 0.0;
  // The stationarity triangle of an AR(2).
  if (!(std::abs(a2) < 1.0 && a1 + a2 < 1.0 && a2 - a1 < 1.0))
    throw InputError("latent process coefficients " + std::to_string(a1) + ", " + std::to_string(a2) +
                         " are not those of a stationary process",
                     where);
}

LatentSequence::LatentSequence(const Latent& latent, const LatentProcess& process, std::mt19937_64 generator)
    : latent_(latent), generator_(generator) {
  check_latent_process(process, "latent process");
  if (process.independent()) return;
  a1_ = process.coefficients[0];
  a2_ = process.coefficients.size() > 1 ? process.coefficients[1] : 0.0;
  const auto [lag1, lag2] = process.correlations();
  lag1_ = lag1;
  innovation_ = std::sqrt(std::max(0.0, 1.0 - a1_ * lag1 - a2_ * lag2));
  spread_ = latent_.spread(generator_);
}

ad::Matrix LatentSequence::next(Eigen::Index style, float temperature) {
  std::normal_distribution<float> normal;
  ad::Matrix e = ad::Matrix::NullaryExpr(1, latent_.means().cols(), [&] { return normal(generator_); });
  if (spread_ == 0.0f) return latent_.draw(style, e, temperature, generator_);
  // The stationary start: e_0 ~ N(0, I), e_1 given e_0 by the lag-one correlation.
  if (before_.size())
    e = float(a1_) * previous_ + float(a2_) * before_ + float(innovation_) * e;
  else if (previous_.size())
    e = float(lag1_) * previous_ + float(std::sqrt(1.0 - lag1_ * lag1_)) * e;
  if (previous_.size()) before_ = previous_;
  previous_ = e;
  return latent_.draw(style, e, temperature, spread_);
}

}  // namespace svr
