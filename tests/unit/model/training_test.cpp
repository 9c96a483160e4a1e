#include "model/training.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "kinematics/root_frame.h"
#include "kinematics/skeleton21.h"

#include "unit/model/model_test_util.h"

namespace svr {
namespace {

// A flow with random parameters (so that no step is the identity) over tau = 3.
struct Fixture {
  FlowConfig config;
  std::unique_ptr<Flow> flow;
  Dataset dataset = test::random_clip(20, 0.5);
  Fixture() {
    config = preset("tiny");
    config.context_frames = 3;
    flow = std::make_unique<Flow>(config);
    std::mt19937_64 generator(7);
    std::normal_distribution<float> normal(0.0f, 0.05f);
    for (const auto& [name, var] : flow->parameters().all())
      var.mutable_value() += ad::Matrix::NullaryExpr(var.rows(), var.cols(), [&] { return normal(generator); });
  }
  Batch batch() const { return make_batch(dataset, normalisation_of(dataset), {0, 0}, 14, config); }
};

// A clip whose root walks and turns (random displacements) while its left ankle is at
// `ankle(t)` in the world, in contact throughout; the other feet are never in contact.
Dataset standing_foot(const std::function<Eigen::Vector3d(int)>& ankle) {
  const int frames = 20;
  Dataset d = test::random_clip(frames, 0.3);
  std::mt19937_64 generator(5);
  std::uniform_real_distribution<double> step(-0.03, 0.03), turn(-0.06, 0.06);
  for (int t = 1; t < frames; ++t) d.displacements.row(t) << step(generator), 0.02 + step(generator), turn(generator);
  d.displacements.row(0).setZero();
  const Poses root = root_from_displacements(d.displacements, Eigen::Vector3d(0.2, -0.1, 0.4));
  Poses world = to_world_poses(d.poses, root);
  for (int t = 0; t < frames; ++t) world.row(t).segment<3>(3 * skeleton21::kLeftFoot) = ankle(t).transpose();
  d.poses = to_local_poses(world, root);
  d.contacts = FrameFlags::Zero(frames, 4);
  d.contacts.col(0).setOnes();  // kFootJoints[0] is the left ankle
  return d;
}

TEST(FootContact, AStandingFootDoesNotSlideWhileTheRootWalksAndTurns) {
  FlowConfig config = preset("tiny");
  config.context_frames = 3;
  const Dataset still = standing_foot([](int) { return Eigen::Vector3d(0.3, 0.1, 0.5); });
  const Batch batch = make_batch(still, normalisation_of(still), {0}, 20, config);
  const ad::Var x = ad::constant(batch.x);
  // Nothing but the smoothing's floor: 0.1 mm a frame, 0.003 m/s.
  EXPECT_NEAR(foot_contact_loss(config, batch, normalisation_of(still), x, 30.0).value()(0, 0), 0.003, 1e-4);
  // Sliding 1 cm a frame along x, whichever way the root faces: 0.3 m/s.
  const Dataset sliding = standing_foot([](int t) { return Eigen::Vector3d(0.3 + 0.01 * t, 0.1, 0.5); });
  const Batch slid = make_batch(sliding, normalisation_of(sliding), {0}, 20, config);
  EXPECT_NEAR(foot_contact_loss(config, slid, normalisation_of(sliding), ad::constant(slid.x), 30.0).value()(0, 0),
              std::hypot(0.01, 1e-4) * 30.0, 1e-4);
  // Without contacts there is nothing to measure.
  Dataset none = still;
  none.contacts.setZero();
  const Batch free = make_batch(none, normalisation_of(none), {0}, 20, config);
  EXPECT_FALSE(foot_contact_loss(config, free, normalisation_of(none), ad::constant(free.x), 30.0).defined());
}

TEST(BoneLength, MeasuresTheRelativeDeviationOfSampledBonesFromTheData) {
  Fixture f;
  const Batch batch = f.batch();
  const Normalisation n = normalisation_of(f.dataset);
  EXPECT_NEAR(bone_length_loss(batch, n, ad::constant(batch.x)).value()(0, 0), 0.0, 1e-5);
  // Every joint 10% farther from the root, so every bone 10% longer; then 10% shorter.
  for (const double factor : {1.1, 0.9}) {
    ad::Matrix scaled = batch.x;
    for (Eigen::Index c = 0; c < scaled.cols(); ++c)
      scaled.col(c) = (((batch.x.col(c).array() * n.std(c) + n.mean(c)) * factor - n.mean(c)) / n.std(c)).matrix();
    EXPECT_NEAR(bone_length_loss(batch, n, ad::constant(scaled)).value()(0, 0), 0.1, 1e-4) << factor;
  }
}

TEST(ContentWeights, BalanceOneDrawsEveryContentAlikeAndZeroEveryWindow) {
  Dataset d;
  d.content_names = {"walk", "run", "jump"};
  for (int content : {0, 0, 0, 1, 2}) {
    DatasetClip clip;
    clip.content = content;
    d.clips.push_back(clip);
    DatasetWindow window;
    window.clip = static_cast<int>(d.clips.size()) - 1;
    d.windows.push_back(window);
  }
  const std::vector<int> all = {0, 1, 2, 3, 4};
  const std::vector<double> balanced = content_weights(d, all, 1.0);
  EXPECT_NEAR(balanced[0] + balanced[1] + balanced[2], 1.0, 1e-12);
  EXPECT_NEAR(balanced[3], 1.0, 1e-12);
  EXPECT_NEAR(balanced[4], 1.0, 1e-12);
  const std::vector<double> half = content_weights(d, all, 0.5);
  EXPECT_NEAR(half[0], 1.0 / std::sqrt(3.0), 1e-12);  // walks drawn sqrt(3) times as often as a run
  for (double w : content_weights(d, all, 0.0)) EXPECT_EQ(w, 1.0);
  // Counted over the windows given, not the whole dataset.
  EXPECT_EQ(content_weights(d, {0, 3}, 1.0), (std::vector<double>{1.0, 1.0}));
}

TEST(DivergenceGuard, StopsARunThatStaysFarAboveItsBestNotANoisyOne) {
  DivergenceGuard guard(1000, 20);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(guard.update(-100 + 80 * ((i * 7) % 3)));  // noise up to 160
  EXPECT_EQ(guard.best(), -100);
  for (int i = 0; i < 19; ++i) EXPECT_FALSE(guard.update(1e5));
  EXPECT_TRUE(guard.above());
  EXPECT_FALSE(guard.update(-120));  // back under: the count starts again
  EXPECT_FALSE(guard.above());
  for (int i = 0; i < 19; ++i) EXPECT_FALSE(guard.update(1e6));
  EXPECT_TRUE(guard.update(1e6));
  DivergenceGuard off(0);
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(off.update(i * 1e6));
}

TEST(RollOut, WithoutNoiseTheModelsOwnContextsAreTheData) {
  Fixture f;
  const Batch clean = f.batch();
  Batch rolled = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), rolled, 0.0f, 1);
  // The real frames' own latents decode back to them (up to float rounding through the flow).
  EXPECT_LT((rolled.input.condition.value() - clean.input.condition.value()).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(RollOut, WithNoiseOnlyTheGeneratedFramesOfTheContextsChange) {
  Fixture f;
  const int tau = f.config.context_frames, pose = f.config.pose_size, modelled = 14 - tau;
  const Batch clean = f.batch();
  Batch rolled = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), rolled, 0.5f, 1);
  const ad::Matrix& a = rolled.input.condition.value();
  const ad::Matrix& b = clean.input.condition.value();
  EXPECT_TRUE(rolled.x.isApprox(clean.x));
  for (int w = 0; w < 2; ++w)
    for (int m = 0; m < modelled; ++m)
      for (int k = 0; k < tau; ++k) {
        const Eigen::Index row = w * modelled + m;
        const float change = (a.row(row).segment(f.config.pose_column(k), pose) -
                              b.row(row).segment(f.config.pose_column(k), pose)).cwiseAbs().maxCoeff();
        if (m + k < tau) EXPECT_EQ(change, 0.0f) << "a real frame of the context changed";
        else EXPECT_GT(change, 1e-3f) << "a generated frame of the context is the data's";
      }
  // The two copies of the window drew their own noise: their generated contexts differ.
  EXPECT_GT((a.row(modelled - 1) - a.row(2 * modelled - 1)).cwiseAbs().maxCoeff(), 1e-3f);
  // Displacements and labels stay.
  const Eigen::Index from = f.config.displacement_column(0);
  EXPECT_TRUE(a.rightCols(a.cols() - from).isApprox(b.rightCols(b.cols() - from)));
  // The same seed, the same contexts.
  Batch again = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), again, 0.5f, 1);
  EXPECT_EQ(again.input.condition.value(), a);
}

TEST(RollOut, FreeRollOutsDecodeTheirOwnDrawsNotTheRealFramesLatents) {
  Fixture f;
  const Batch clean = f.batch();
  Batch free = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), free, 0.0f, 1, 1.0f);
  // Without noise, a rollout of the real latents gives the data back; a free one does not.
  EXPECT_GT((free.input.condition.value() - clean.input.condition.value()).cwiseAbs().maxCoeff(), 1e-2f);
  // The modelled frames' own poses do not reach the free contexts: change them, and the
  // contexts stay as they were.
  Batch changed = f.batch();
  changed.x.array() += 0.3f;
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), changed, 0.0f, 1, 1.0f);
  EXPECT_EQ(changed.input.condition.value(), free.input.condition.value());
  Batch followed = f.batch();
  followed.x.array() += 0.3f;
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), followed, 0.0f, 1, 0.0f);
  EXPECT_GT((followed.input.condition.value() - clean.input.condition.value()).cwiseAbs().maxCoeff(), 1e-2f);
}

TEST(RollOut, StandstillWindowsStartFromTheMeanPoseNotMoving) {
  Fixture f;
  const int tau = f.config.context_frames, pose = f.config.pose_size, disp = f.config.displacement_size;
  const int modelled = 14 - tau;
  const Normalisation n = normalisation_of(f.dataset);
  const Batch clean = f.batch();
  Batch moving = f.batch(), unchanged = f.batch(), still = f.batch();
  roll_out_contexts(*f.flow, n, moving, 0.5f, 1);
  roll_out_contexts(*f.flow, n, unchanged, 0.5f, 1, 0.0f, 0.0f);
  EXPECT_EQ(unchanged.input.condition.value(), moving.input.condition.value());  // share 0: as before
  roll_out_contexts(*f.flow, n, still, 0.5f, 1, 0.0f, 1.0f);
  const ad::Matrix &a = still.input.condition.value(), &b = clean.input.condition.value();
  const Eigen::RowVectorXf standing = normalised(Eigen::MatrixXf::Zero(1, disp), n, pose).row(0);
  for (int w = 0; w < 2; ++w)
    for (int m = 0; m < modelled; ++m) {
      const Eigen::Index row = w * modelled + m;
      for (int k = 0; k < tau - m; ++k) {  // the real frames of the context: standing still
        EXPECT_EQ(a.row(row).segment(f.config.pose_column(k), pose).cwiseAbs().maxCoeff(), 0.0f);
        EXPECT_EQ(a.row(row).segment(f.config.displacement_column(k), disp), standing);
      }
      for (int k = std::max(0, tau - m); k <= tau; ++k)  // the window's own displacements stay
        EXPECT_EQ(a.row(row).segment(f.config.displacement_column(k), disp),
                  b.row(row).segment(f.config.displacement_column(k), disp));
    }
  // The frames generated from the standstill are not those generated from the real start.
  const ad::Matrix& c = moving.input.condition.value();
  EXPECT_GT((a.row(modelled - 1).segment(f.config.pose_column(tau - 1), pose) -
             c.row(modelled - 1).segment(f.config.pose_column(tau - 1), pose)).cwiseAbs().maxCoeff(), 1e-3f);
  // Labels and the modelled frames stay.
  const Eigen::Index labels = f.config.style_column(0);
  EXPECT_EQ(a.rightCols(a.cols() - labels), b.rightCols(b.cols() - labels));
  EXPECT_EQ(still.x, clean.x);
}

TEST(RollOut, TheFreeShareGrowsFromAQuarterToHalfOfTheSteps) {
  TrainOptions options;
  options.steps = 101;
  options.free_rollout = 0.5f;
  EXPECT_EQ(free_rollout_share(options, 0), 0.0f);
  EXPECT_EQ(free_rollout_share(options, 25), 0.0f);
  EXPECT_NEAR(free_rollout_share(options, 35), 0.2f, 1e-6f);  // 0.5 * (4 * 0.35 - 1)
  EXPECT_EQ(free_rollout_share(options, 50), 0.5f);
  EXPECT_EQ(free_rollout_share(options, 100), 0.5f);
}

}  // namespace
}  // namespace svr
