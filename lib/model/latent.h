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
  // One draw from the component of `style` whose Gaussian part is the given standard
  // normal vector `normal` (1 x size).
  ad::Matrix draw(Eigen::Index style, const ad::Matrix& normal, float temperature, std::mt19937_64& generator) const;
  // The mean of each style's component (zeros for the single Gaussian): styles x size.
  const ad::Matrix& means() const { return means_; }

 private:
  LatentKind kind_;
  float nu_;
  ad::Matrix means_;
};

// Latents for one sequence, frame after frame, each a draw from its frame's component whose
// Gaussian part follows e_t = rho e_{t-1} + sqrt(1 - rho^2) n_t: rho = 0 gives the paper's
// independent draws; rho near 1 varies the motion slowly instead of frame to frame.
class LatentSequence {
 public:
  LatentSequence(const Latent& latent, float correlation, std::mt19937_64 generator);
  ad::Matrix next(Eigen::Index style, float temperature);

 private:
  const Latent& latent_;
  float correlation_;
  std::mt19937_64 generator_;
  ad::Matrix normal_;  // e_{t-1}; empty before the first frame
};

}  // namespace svr
