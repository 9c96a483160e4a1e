#include "model/latent.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace svr {
namespace {

FlowConfig config_of(LatentKind kind) {
  FlowConfig c = preset("tiny");
  c.pose_size = 6;
  c.num_styles = 2;
  c.latent = kind;
  return c;
}

// Correlations at lags 0, 1 and 2 of `frames` draws of one sequence around style 1's mean,
// pooled over the channels, and the mean square.
struct Moments {
  double square = 0, lag1 = 0, lag2 = 0;
};
Moments moments(const Latent& latent, const LatentProcess& process, int frames, std::uint64_t seed) {
  LatentSequence sequence(latent, process, std::mt19937_64(seed));
  std::vector<ad::Matrix> e;
  for (int t = 0; t < frames; ++t) e.push_back(sequence.next(1, 1.0f) - latent.means().row(1));
  Moments m;
  for (int t = 2; t < frames; ++t) {
    m.square += e[size_t(t)].squaredNorm();
    m.lag1 += e[size_t(t)].cwiseProduct(e[size_t(t - 1)]).sum();
    m.lag2 += e[size_t(t)].cwiseProduct(e[size_t(t - 2)]).sum();
  }
  m.lag1 /= m.square;
  m.lag2 /= m.square;
  m.square /= double(frames - 2) * double(latent.means().cols());
  return m;
}

TEST(LatentProcess, TheAutoregressionHasTheCorrelationsItWasMadeFrom) {
  const LatentProcess p = LatentProcess::from_correlations(0.85, 0.62);
  ASSERT_EQ(p.coefficients.size(), 2u);
  EXPECT_NEAR(p.correlations().first, 0.85, 1e-12);
  EXPECT_NEAR(p.correlations().second, 0.62, 1e-12);
  // An AR(1) is the AR(2) whose lag-two correlation is the square of the first.
  EXPECT_NEAR(LatentProcess::from_correlations(0.5, 0.25).coefficients[1], 0.0, 1e-12);
  EXPECT_EQ(LatentProcess::correlation(0.7).correlations().second, 0.7 * 0.7);
  EXPECT_TRUE(LatentProcess::correlation(0.0).independent());
  EXPECT_EQ(LatentProcess{}.correlations(), std::make_pair(0.0, 0.0));
}

TEST(LatentProcess, OnlyStationaryProcessesAreAccepted) {
  EXPECT_THROW(LatentProcess::from_correlations(1.0, 1.0), InputError);
  EXPECT_THROW(LatentProcess::from_correlations(0.9, -0.9), InputError);  // no process has these
  EXPECT_THROW(LatentProcess::from_correlations(NAN, 0.5), InputError);
  EXPECT_THROW(LatentProcess::correlation(1.0), InputError);
  EXPECT_THROW(check_latent_process({{0.5, 0.6}}, "m.npz"), InputError);  // a1 + a2 >= 1
  EXPECT_THROW(check_latent_process({{0.1, 0.1, 0.1}}, "m.npz"), InputError);
  EXPECT_THROW(check_latent_process({{INFINITY}}, "m.npz"), InputError);
  EXPECT_NO_THROW(check_latent_process({{1.2, -0.4}}, "m.npz"));
  try {
    check_latent_process({{0.5, 0.6}}, "m.npz: latent_process");
  } catch (const InputError& error) {
    EXPECT_EQ(error.where(), "m.npz: latent_process");
  }
}

TEST(LatentSequence, DrawsFollowTheProcessAndKeepTheComponentsSpread) {
  const Latent gaussian(config_of(LatentKind::gaussian_mixture));
  const LatentProcess p = LatentProcess::from_correlations(0.85, 0.62);
  const Moments m = moments(gaussian, p, 20000, 7);
  EXPECT_NEAR(m.square, 1.0, 0.08);
  EXPECT_NEAR(m.lag1, 0.85, 0.03);
  EXPECT_NEAR(m.lag2, 0.62, 0.05);
  // Independent draws, as in the paper.
  const Moments independent = moments(gaussian, LatentProcess{}, 20000, 7);
  EXPECT_NEAR(independent.square, 1.0, 0.05);
  EXPECT_NEAR(independent.lag1, 0.0, 0.03);
  // Student's t: each sequence has one spread, so over many sequences each frame's latent
  // has the component's variance nu / (nu - 2).
  const FlowConfig t = config_of(LatentKind::student_t_mixture);
  const Latent student(t);
  double square = 0;
  const int sequences = 3000;
  for (int s = 0; s < sequences; ++s) square += moments(student, p, 5, 100 + s).square;
  const double nu = t.degrees_of_freedom;
  EXPECT_NEAR(square / sequences, nu / (nu - 2), 0.08);
}

TEST(LatentSequence, TheSameSeedGivesTheSameDraws) {
  const Latent latent(config_of(LatentKind::student_t_mixture));
  const LatentProcess p = LatentProcess::correlation(0.9);
  LatentSequence a(latent, p, std::mt19937_64(3)), b(latent, p, std::mt19937_64(3)), c(latent, p, std::mt19937_64(4));
  for (int t = 0; t < 5; ++t) {
    const ad::Matrix za = a.next(0, 1.0f), zb = b.next(0, 1.0f), zc = c.next(0, 1.0f);
    EXPECT_EQ(za, zb);
    EXPECT_NE(za, zc);
  }
}

}  // namespace
}  // namespace svr
