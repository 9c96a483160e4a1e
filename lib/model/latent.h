// The latent distribution: per style s, a Student's t component t_nu(mu_s, I) (FlowSMM), a
// Gaussian N(mu_s, I) (the Gaussian-mixture ablation), or one N(0, I) for all (MoGlow).
// The means are drawn once from N(0, I) with the model's seed and then fixed.
#pragma once

#include <random>
#include <string>
#include <utility>
#include <vector>

#include "model/autodiff.h"
#include "model/config.h"

namespace svr {

// The default spread of the latents around their style's mean (flow-sample's --temperature):
// 0.7, as Glow's samples. On the Xia test controls and designed paths it keeps the styles
// recognised as often as at 1, with bones nearer their length and less shaking
// (examples/models/README.md).
inline constexpr float kDefaultTemperature = 0.7f;

class Latent {
 public:
  explicit Latent(const FlowConfig& config);
  // Restores means saved in a model file.
  Latent(const FlowConfig& config, ad::Matrix means);

  // log p(z_i | style_i), rows x 1.
  ad::Var log_density(const ad::Var& z, const std::vector<Eigen::Index>& styles) const;
  // One draw per style index; temperature scales the spread around the mean.
  ad::Matrix sample(const std::vector<Eigen::Index>& styles, float temperature, std::mt19937_64& generator) const;
  // One draw from the component of `style` whose Gaussian part is the given standard
  // normal vector `normal` (1 x size).
  ad::Matrix draw(Eigen::Index style, const ad::Matrix& normal, float temperature, std::mt19937_64& generator) const;
  // The Student's t spread sqrt(nu / u), u ~ chi-square(nu), of one draw; 1 for Gaussians.
  float spread(std::mt19937_64& generator) const;
  // mean + temperature * spread * normal.
  ad::Matrix draw(Eigen::Index style, const ad::Matrix& normal, float temperature, float spread) const;
  // The mean of each style's component (zeros for the single Gaussian): styles x size.
  const ad::Matrix& means() const { return means_; }

 private:
  LatentKind kind_;
  float nu_;
  ad::Matrix means_;
};

// How consecutive frames' latents are drawn: their Gaussian parts follow a stationary
// autoregression of unit variance, e_t = a1 e_{t-1} + a2 e_{t-2} + s n_t with n_t ~ N(0, I)
// and s what keeps the variance 1; no coefficients: independent draws, as in the paper.
// Real motion's latents under a trained flow are far from independent (lag-one
// correlation 0.8 to 0.9 on the Xia clips), and independent draws shake the motion frame to
// frame; flow-train measures the process on the training clips (measure_latent_process in
// model/generation.h) and flow-sample draws from it.
struct LatentProcess {
  std::vector<double> coefficients;  // a1 (AR(1)) or a1, a2 (AR(2)); empty: independent

  bool independent() const { return coefficients.empty(); }
  // AR(1) with correlation rho between consecutive frames (0: independent).
  static LatentProcess correlation(double rho);
  // The AR(2) with these correlations at lags 1 and 2 (Yule-Walker); InputError when
  // they are not those of a stationary process.
  static LatentProcess from_correlations(double lag1, double lag2);
  // The correlations at lags 1 and 2 of the process.
  std::pair<double, double> correlations() const;
};
// InputError at `where` unless none, one or two finite coefficients of a stationary process.
void check_latent_process(const LatentProcess& process, const std::string& where);

// Latents for one sequence, frame after frame, each a draw from its frame's component with
// the process's Gaussian parts, started in its stationary state. A correlated process
// draws the Student's t spread once for the sequence (a Student's t process) rather than
// frame by frame, so every frame's latent still follows its style's component.
class LatentSequence {
 public:
  LatentSequence(const Latent& latent, const LatentProcess& process, std::mt19937_64 generator);
  ad::Matrix next(Eigen::Index style, float temperature);

 private:
  const Latent& latent_;
  double a1_ = 0, a2_ = 0, innovation_ = 1, lag1_ = 0;
  std::mt19937_64 generator_;
  float spread_ = 0;                  // the sequence's t spread; 0: drawn frame by frame
  ad::Matrix previous_, before_;      // e_{t-1}, e_{t-2}; empty before they exist
};

}  // namespace svr
