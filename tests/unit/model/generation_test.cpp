#include "model/generation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace svr {
namespace {

FlowConfig small_config() {
  FlowConfig c = preset("tiny");
  c.pose_size = 7;
  c.num_styles = 3;
  c.num_contents = 2;
  c.context_frames = 2;
  return c;
}

ad::Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, float spread = 1.0f) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<float> normal(0.0f, spread);
  return ad::Matrix::NullaryExpr(rows, cols, [&] { return normal(generator); });
}

struct Fixture {
  FlowConfig config = small_config();
  Flow flow{config};
  Normalisation normalisation;
  Fixture() {
    std::uint64_t k = 11;
    for (const auto& [name, var] : flow.parameters().all())
      var.mutable_value() += random_matrix(var.rows(), var.cols(), ++k, 0.1f);
    const int channels = config.pose_size + config.displacement_size;
    normalisation.mean = random_matrix(channels, 1, 3).col(0);
    normalisation.std = random_matrix(channels, 1, 4).col(0).cwiseAbs().array() + 0.5f;
  }
};

TEST(Generator, EncodingItsOwnMotionGivesBackTheLatents) {
  Fixture f;
  const int frames = 12;
  const ad::Matrix z = random_matrix(frames, f.config.pose_size, 5, 0.5f);
  const Eigen::MatrixXf displacements = random_matrix(frames, 3, 6, 0.05f);
  const std::vector<Eigen::Index> styles(frames, 2), contents(frames, 1);
  Generator generator(f.flow, f.normalisation, 1);
  Eigen::MatrixXf poses(frames, f.config.pose_size);
  for (int t = 0; t < frames; ++t)
    poses.row(t) = generator.next(z.row(t), {displacements.row(t), {styles[size_t(t)]}, {contents[size_t(t)]}});
  // The encoder pads the first tau frames' context with the first pose, the generator
  // starts from the mean pose: from frame tau on, both see the same context, and once the
  // attention of every layer (tau frames back each) has passed those frames, the same
  // latents come out, up to the rounding of the poses' trip through metres (the encoder
  // normalises them again), which the random flow amplifies to about 1e-3.
  const ad::Matrix encoded = encode_clip(f.flow, f.normalisation, poses, displacements, styles, contents);
  const int same = (f.config.num_layers + 1) * f.config.context_frames;
  EXPECT_LT((encoded.bottomRows(frames - same) - z.bottomRows(frames - same)).cwiseAbs().maxCoeff(), 5e-3f);
  EXPECT_GT((encoded.topRows(1) - z.topRows(1)).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(LatentProcess, MeasuredOnMotionGeneratedFromAKnownProcess) {
  // Motion decoded from latents of a known process gives that process back: encoding
  // recovers each frame's latent (above), up to the first frames of each clip.
  Fixture f;
  const LatentProcess truth = LatentProcess::from_correlations(0.8, 0.5);
  const int clips = 4, frames = 400;
  Dataset d;
  d.fps = 30;
  d.style_names = {"a", "b", "c"};
  d.content_names = {"x", "y"};
  d.poses.resize(clips * frames, f.config.pose_size);
  d.displacements.resize(clips * frames, f.config.displacement_size);
  for (int c = 0; c < clips; ++c) {
    LatentSequence latents(f.flow.latent(), truth, std::mt19937_64(20 + c));
    Generator generator(f.flow, f.normalisation, 1);
    const Eigen::MatrixXf displacements = random_matrix(frames, 3, 30 + c, 0.05f);
    for (int t = 0; t < frames; ++t) {
      const ad::Matrix z = latents.next(c % 3, 1.0f);
      d.poses.row(c * frames + t) = generator.next(z, {displacements.row(t), {c % 3}, {0}}).cast<double>();
      d.displacements.row(c * frames + t) = displacements.row(t).cast<double>();
    }
    d.clips.push_back({"clip" + std::to_string(c), c % 3, 0, false, Augmentation::none, c * frames, frames});
  }
  const LatentProcess measured = measure_latent_process(f.flow, f.normalisation, d);
  EXPECT_NEAR(measured.correlations().first, 0.8, 0.03);
  EXPECT_NEAR(measured.correlations().second, 0.5, 0.05);
  // No test clip to measure.
  EXPECT_THROW(measure_latent_process(f.flow, f.normalisation, d, true), InputError);
}

TEST(Generator, SequencesGeneratedTogetherEqualThoseGeneratedAlone) {
  Fixture f;
  const int frames = 6, sequences = 3;
  Generator together(f.flow, f.normalisation, sequences);
  std::vector<Generator> alone;
  for (int s = 0; s < sequences; ++s) alone.emplace_back(f.flow, f.normalisation, 1);
  for (int t = 0; t < frames; ++t) {
    const ad::Matrix z = random_matrix(sequences, f.config.pose_size, 20 + t, 0.5f);
    const FrameControl control{random_matrix(sequences, 3, 40 + t, 0.05f), {0, 1, 2}, {1, 0, 1}};
    const Eigen::MatrixXf all = together.next(z, control);
    for (int s = 0; s < sequences; ++s) {
      const FrameControl one{control.displacement.row(s), {control.styles[size_t(s)]}, {control.contents[size_t(s)]}};
      EXPECT_LT((alone[size_t(s)].next(z.row(s), one) - all.row(s)).cwiseAbs().maxCoeff(), 1e-4f);
    }
  }
}

TEST(Generator, WritesItsLabelStrengthsAsTheOneHotsOfTheCondition) {
  Fixture f;
  const FlowConfig& c = f.config;
  const ad::Matrix z = random_matrix(1, c.pose_size, 7, 0.5f);
  const Eigen::MatrixXf d = random_matrix(1, c.displacement_size, 8, 0.05f);
  const LabelStrength strength{2.0f, {0.5f, 3.0f}};  // content 0 at 0.5, content 1 at 3
  Generator generator(f.flow, f.normalisation, 1, strength);
  const Eigen::MatrixXf pose = generator.next(z, {d, {1}, {0}});
  // The first frame by hand: the mean pose standing still before it, the labels' one-hots
  // holding the strengths.
  ad::Matrix condition = ad::Matrix::Zero(1, c.condition_size());
  const ad::Matrix still = normalised(Eigen::MatrixXf::Zero(1, c.displacement_size), f.normalisation, c.pose_size);
  for (int k = 0; k < c.context_frames; ++k) condition.block(0, c.displacement_column(k), 1, c.displacement_size) = still;
  condition.block(0, c.displacement_column(c.context_frames), 1, c.displacement_size) =
      normalised(d, f.normalisation, c.pose_size);
  condition(0, c.style_column(1)) = 2.0f;
  condition(0, c.content_column(0)) = 0.5f;
  const FlowInput input{{1, 1}, ad::constant(condition), {1}};
  const Eigen::MatrixXf expected = denormalised(f.flow.inverse(ad::constant(z), input).value(), f.normalisation, 0);
  EXPECT_LT((pose - expected).cwiseAbs().maxCoeff(), 1e-4f);
  Generator as_trained(f.flow, f.normalisation, 1);
  EXPECT_GT((as_trained.next(z, {d, {1}, {0}}) - pose).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(Generator, TakesAFramesContentStrengthsInsteadOfItsOwn) {
  Fixture f;
  const ad::Matrix z = random_matrix(2, f.config.pose_size, 7, 0.5f);
  const Eigen::MatrixXf d = random_matrix(2, f.config.displacement_size, 8, 0.05f);
  Generator own(f.flow, f.normalisation, 2, {1.0f, {3.0f, 0.5f}});
  Generator told(f.flow, f.normalisation, 2);
  const Eigen::MatrixXf expected = own.next(z, {d, {1, 2}, {0, 1}});
  EXPECT_LT((told.next(z, {d, {1, 2}, {0, 1}, {3.0f, 0.5f}}) - expected).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_THROW(told.next(z, {d, {1, 2}, {0, 1}, {3.0f}}), InputError);
  EXPECT_THROW(told.next(z, {d, {1, 2}, {0, 1}, {3.0f, 0.0f}}), InputError);
}

TEST(Generator, RejectsLabelStrengthsThatAreNotAbove0) {
  Fixture f;
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {0.0f, {1.0f, 1.0f}}), InputError);
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {1.0f, {1.0f, -1.0f}}), InputError);
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {NAN, {1.0f, 1.0f}}), InputError);
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {1.0f, {INFINITY, 1.0f}}), InputError);
}

TEST(Generator, RejectsContentStrengthsThatAreNotOneAContent) {
  Fixture f;
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {1.0f, {2.0f}}), InputError);
  EXPECT_THROW(Generator(f.flow, f.normalisation, 1, {1.0f, {2.0f, 2.0f, 2.0f}}), InputError);
}

TEST(Generator, RejectsLabelsOutsideTheModelAndMismatchedRows) {
  Fixture f;
  Generator generator(f.flow, f.normalisation, 1);
  const ad::Matrix z = ad::Matrix::Zero(1, f.config.pose_size);
  EXPECT_THROW(generator.next(z, {Eigen::MatrixXf::Zero(1, 3), {3}, {0}}), InputError);
  EXPECT_THROW(generator.next(z, {Eigen::MatrixXf::Zero(2, 3), {0, 0}, {0, 0}}), InputError);
}

}  // namespace
}  // namespace svr
