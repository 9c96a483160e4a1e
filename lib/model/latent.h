// The latent distribution: per style s, a Student's t component t_nu(mu_s, I) (FlowSMM), a
// Gaussian N(mu_s, I) (the Gaussian-mixture ablation), or one N(0, I) for all (MoGlow).
// The means are drawn once from N(0, I) with the model's seed and then fixed.
#pragma once

#include <random>
#include <vector>

#include "model/autodiff.h"
#include "model/config.h"

namespace svr {

class Latent {
 public:
  explicit Latent(const FlowConfig& config);
  // Restores means saved in a model file.
  Latent(const FlowConfig& config, ad::Matrix means);

  // log p(z_i | style_i), rows x 1.
  ad::Var log_density(const ad::Var& z, const std::vector<Eigen::Index>& styles) const;
  // One draw per style index; temperature scales the spread around the mean.
  ad::Matrix sample(const std::vector<Eigen::Index>& styles, float temperature, std::mt19937_64& generator) const;
  // The mean of each style's component (zeros for the single Gaussian): styles x size.
  const ad::Matrix& means() const { return means_; }

 private:
  LatentKind kind_;
  float nu_;
  ad::Matrix means_;
};

}  // namespace svr
