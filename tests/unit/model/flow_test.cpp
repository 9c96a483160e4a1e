#include "model/flow.h"

#include <gtest/gtest.h>

#include <random>

#include <Eigen/LU>

namespace svr {
namespace {

FlowConfig tiny_config(LatentKind latent = LatentKind::student_t_mixture, bool local = true) {
  FlowConfig c = preset("tiny");
  c.pose_size = 7;
  c.displacement_size = 3;
  c.num_styles = 3;
  c.num_contents = 2;
  c.context_frames = 2;
  c.latent = latent;
  c.local_attention = local;
  return c;
}

ad::Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, float spread = 1.0f) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<float> normal(0.0f, spread);
  ad::Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(generator);
  return m;
}

// Random weights everywhere (the zero-initialised output layers too), so that no block is
// an identity.
void randomise(Flow& flow, std::uint64_t seed) {
  std::uint64_t k = seed;
  for (const auto& [name, var] : flow.parameters().all()) {
    ad::Matrix& value = var.mutable_value();
    value += random_matrix(value.rows(), value.cols(), ++k, 0.1f);
  }
}

FlowInput input_for(const FlowConfig& c, int sequences, int frames, std::uint64_t seed) {
  FlowInput input;
  input.layout = {sequences, frames};
  input.condition = ad::constant(random_matrix(input.layout.rows(), c.condition_size(), seed));
  for (Eigen::Index i = 0; i < input.layout.rows(); ++i) input.styles.push_back(i % c.num_styles);
  return input;
}

TEST(Flow, InverseOfForwardIsTheIdentity) {
  for (LatentKind latent : {LatentKind::student_t_mixture, LatentKind::gaussian}) {
    const FlowConfig c = tiny_config(latent);
    Flow flow(c);
    randomise(flow, 3);
    const FlowInput input = input_for(c, 2, 6, 5);
    const ad::Matrix x = random_matrix(input.layout.rows(), c.pose_size, 7);
    ad::NoGradGuard no_grad;
    const Flow::Encoded encoded = flow.forward(ad::constant(x), input);
    const ad::Matrix back = flow.inverse(encoded.z, input).value();
    EXPECT_LT((back - x).cwiseAbs().maxCoeff(), 1e-5f);
  }
}

TEST(Flow, ConditionContentIsTheOneHotsIndex) {
  FlowConfig c = tiny_config();
  c.num_contents = 4;
  ad::Matrix condition = ad::Matrix::Zero(c.num_contents, c.condition_size());
  for (int i = 0; i < c.num_contents; ++i) condition(i, c.content_column(c.num_contents - 1 - i)) = 1.0f;
  for (int i = 0; i < c.num_contents; ++i) EXPECT_EQ(condition_content(c, condition, i), c.num_contents - 1 - i);
}

TEST(Flow, ContentActnormGivesEachStyleAndContentPairItsOwnActnorm) {
  FlowConfig c = tiny_config();
  c.content_actnorm = true;
  Flow flow(c);
  randomise(flow, 41);
  // One frame per sequence, so that no row attends to another; row i has style i % 3 and
  // content (i / 3) % 2.
  const int rows = 12;
  FlowInput input = input_for(c, rows, 1, 43);
  ad::Matrix condition = input.condition.value();
  for (int i = 0; i < rows; ++i) {
    condition.row(i).segment(c.content_column(0), c.num_contents).setZero();
    condition(i, c.content_column((i / 3) % 2)) = 1.0f;
  }
  input.condition = ad::constant(condition);
  const ad::Matrix x = random_matrix(rows, c.pose_size, 47);
  ad::NoGradGuard no_grad;
  const ad::Matrix z = flow.forward(ad::constant(x), input).z.value();
  EXPECT_LT((flow.inverse(ad::constant(z), input).value() - x).cwiseAbs().maxCoeff(), 1e-5f);
  for (const auto& [name, var] : flow.parameters().all()) {
    if (name != "steps.0.actnorm.bias") continue;
    ASSERT_EQ(var.rows(), c.num_styles * c.num_contents);
    var.mutable_value().row(1 * c.num_contents + 1).array() += 0.5f;  // style 1, content 1
  }
  const ad::Matrix changed = flow.forward(ad::constant(x), input).z.value();
  for (int i = 0; i < rows; ++i) {
    const float change = (changed.row(i) - z.row(i)).cwiseAbs().maxCoeff();
    if (i % 3 == 1 && (i / 3) % 2 == 1) EXPECT_GT(change, 1e-3f) << "row " << i;
    else EXPECT_EQ(change, 0.0f) << "row " << i;
  }
}

TEST(Flow, LogDeterminantMatchesTheNumericalJacobian) {
  // One sequence of one frame: the Jacobian of z w.r.t. x is pose_size x pose_size.
  const FlowConfig c = tiny_config();
  Flow flow(c);
  randomise(flow, 11);
  const FlowInput input = input_for(c, 1, 1, 13);
  const ad::Matrix x = random_matrix(1, c.pose_size, 17);
  ad::NoGradGuard no_grad;
  const Flow::Encoded encoded = flow.forward(ad::constant(x), input);
  Eigen::MatrixXd jacobian(c.pose_size, c.pose_size);
  const double step = 1e-3;
  for (int k = 0; k < c.pose_size; ++k) {
    ad::Matrix plus = x, minus = x;
    plus(0, k) += static_cast<float>(step);
    minus(0, k) -= static_cast<float>(step);
    const ad::Matrix zp = flow.forward(ad::constant(plus), input).z.value();
    const ad::Matrix zm = flow.forward(ad::constant(minus), input).z.value();
    jacobian.col(k) = ((zp - zm).cast<double>() / (2 * step)).transpose();
  }
  const double numerical = std::log(std::abs(jacobian.determinant()));
  EXPECT_NEAR(encoded.log_det.value()(0, 0), numerical, 2e-2 * std::max(1.0, std::abs(numerical)));
}

TEST(Flow, FrameDependsOnlyOnItsPastWithinTheWindow) {
  const FlowConfig c = tiny_config();
  Flow flow(c);
  randomise(flow, 19);
  const FlowInput input = input_for(c, 1, 8, 23);
  ad::Matrix x = random_matrix(8, c.pose_size, 29);
  ad::NoGradGuard no_grad;
  const ad::Matrix z = flow.forward(ad::constant(x), input).z.value();
  x.row(5) *= 2.0f;  // a change at frame 5
  const ad::Matrix changed = flow.forward(ad::constant(x), input).z.value();
  EXPECT_EQ(z.topRows(5), changed.topRows(5));                 // the past is untouched
  EXPECT_GT((z.row(6) - changed.row(6)).cwiseAbs().maxCoeff(), 1e-6f);  // the future sees it
}

TEST(Flow, GradientOfTheNllMatchesFiniteDifferences) {
  const FlowConfig c = tiny_config();
  Flow flow(c);
  randomise(flow, 31);
  const FlowInput input = input_for(c, 2, 3, 37);
  const ad::Var x = ad::constant(random_matrix(input.layout.rows(), c.pose_size, 41));
  auto loss = [&] { return ad::mean(flow.negative_log_likelihood(x, input)); };
  const ad::Var value = loss();
  ad::backward(value);
  int checked = 0;
  for (const auto& [name, var] : flow.parameters().all()) {
    ad::Matrix& p = var.mutable_value();
    const Eigen::Index at = (checked * 7919) % p.size();  // one entry per tensor
    const float original = p.data()[at], step = 1e-2f;
    p.data()[at] = original + step;
    double up;
    double down;
    {
      ad::NoGradGuard no_grad;
      up = loss().value()(0, 0);
      p.data()[at] = original - step;
      down = loss().value()(0, 0);
    }
    p.data()[at] = original;
    const double numerical = (up - down) / (2 * step);
    const double analytic = var.grad().data()[at];
    EXPECT_NEAR(analytic, numerical, 2e-2 * std::max(1.0, std::abs(numerical))) << name;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(Latent, StudentTDensityIntegratesLikeTheFormula) {
  FlowConfig c = tiny_config();
  Latent latent(c);
  const ad::Matrix z = latent.means().row(1);
  ad::NoGradGuard no_grad;
  const double at_mean = latent.log_density(ad::constant(z), {1}).value()(0, 0);
  const double d = c.pose_size, nu = c.degrees_of_freedom;
  EXPECT_NEAR(at_mean, std::lgamma((nu + d) / 2) - std::lgamma(nu / 2) - d / 2 * std::log(nu * 3.14159265358979), 1e-4);
  std::mt19937_64 generator(3);
  const ad::Matrix samples = latent.sample(std::vector<Eigen::Index>(4000, 2), 1.0f, generator);
  const Eigen::RowVectorXf mean = samples.colwise().mean();
  EXPECT_LT((mean - latent.means().row(2)).cwiseAbs().maxCoeff(), 0.1f);
  // Variance of t_nu is nu / (nu - 2).
  const float variance = (samples.rowwise() - mean).cwiseAbs2().mean();
  EXPECT_NEAR(variance, nu / (nu - 2), 0.08);
}

}  // namespace
}  // namespace svr

namespace svr {
namespace {

TEST(Flow, CachedFrameByFrameGenerationEqualsTheFullInverse) {
  for (bool local : {true, false}) {
    const FlowConfig c = tiny_config(LatentKind::student_t_mixture, local);
    Flow flow(c);
    randomise(flow, 43);
    const int sequences = 2, frames = 9;  // longer than the window of 2 frames
    const FlowInput input = input_for(c, sequences, frames, 47);
    const ad::Matrix z = random_matrix(input.layout.rows(), c.pose_size, 53);
    ad::NoGradGuard no_grad;
    const ad::Matrix full = flow.inverse(ad::constant(z), input).value();
    Flow::GenerationState state;
    for (int t = 0; t < frames; ++t) {
      std::vector<Eigen::Index> rows, styles;
      for (int s = 0; s < sequences; ++s) rows.push_back(s * frames + t);
      for (Eigen::Index r : rows) styles.push_back(input.styles[static_cast<size_t>(r)]);
      const ad::Matrix next = flow.inverse_next(z(rows, Eigen::all), input.condition.value()(rows, Eigen::all), styles, state);
      EXPECT_LT((next - full(rows, Eigen::all)).cwiseAbs().maxCoeff(), 1e-4f) << "frame " << t << " local " << local;
    }
  }
}

}  // namespace
}  // namespace svr
