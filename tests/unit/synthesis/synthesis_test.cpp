#include "synthesis/synthesis.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"
#include "kinematics/low_pass.h"

namespace svr {
namespace {

LoadedModel tiny_model() {
  const std::string path = std::string(SVR_TEST_FIXTURES_DIR) + "/model/tiny.npz";
  std::ifstream in(path, std::ios::binary);
  return model_file::decode(std::string(std::istreambuf_iterator<char>(in), {}), path);
}

Motion synthetic_clip(const std::string& style, const std::string& content) {
  ImportOptions options;
  options.style = style;
  options.content = content;
  Clip clip = import_bvh(synthetic_gait({}), "synthetic.bvh", options);
  clip.style = style;
  clip.content = content;
  return to_motion(clip);
}

TEST(LabelIndices, MapsNamesAndListsTheModelsOnAnUnknownOne) {
  const std::vector<std::string> names = {"neutral", "old", "proud"};
  const LabelTrack track{{"proud", "old"}, {0, 0, 1}};
  EXPECT_EQ(label_indices(track, names, "style"), (std::vector<Eigen::Index>{2, 2, 1}));
  EXPECT_EQ(label_indices(track, names, "style", "neutral"), (std::vector<Eigen::Index>{0, 0, 0}));
  try {
    label_indices(LabelTrack{{"happy"}, {0}}, names, "style");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("unknown style 'happy'; the model's are neutral, old, proud"), std::string::npos)
        << e.message();
  }
}

TEST(SampleMotions, FollowTheControlsRootWithOneMotionPerTake) {
  const LoadedModel model = tiny_model();
  const Motion control = synthetic_clip("old", "walk");
  SampleOptions options;
  options.takes = 2;
  options.temperature = 0.5f;
  const std::vector<Motion> takes = sample_motions(model, control, options);
  ASSERT_EQ(takes.size(), 2u);
  for (const Motion& motion : takes) {
    EXPECT_EQ(motion.num_frames(), control.num_frames());
    EXPECT_TRUE(motion.positions.allFinite());
    EXPECT_LT((motion.root - control.root).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_EQ(motion.style->names[size_t(motion.style->index[0])], "old");
  }
  EXPECT_GT((takes[0].positions - takes[1].positions).cwiseAbs().mean(), 1e-4f);
}

// At temperature 0 every take draws the same latents: in step, the takes are one motion;
// out of step, each starts its clock at its own phase and they differ, take k the same
// however many are made.
TEST(SampleMotions, OutOfStepTakesStartTheirClocksApart) {
  const LoadedModel model = tiny_model();
  ASSERT_TRUE(model.flow->config().gait_clock);
  const Motion control = synthetic_clip("old", "walk");
  SampleOptions options;
  options.takes = 3;
  options.temperature = 0;
  const std::vector<Motion> in_step = sample_motions(model, control, options);
  EXPECT_EQ(in_step[0].positions, in_step[1].positions);
  options.out_of_step = true;
  const std::vector<Motion> apart = sample_motions(model, control, options);
  EXPECT_GT((apart[0].positions - apart[1].positions).cwiseAbs().maxCoeff(), 1e-3f);
  EXPECT_GT((apart[1].positions - apart[2].positions).cwiseAbs().maxCoeff(), 1e-3f);
  options.takes = 2;
  const std::vector<Motion> fewer = sample_motions(model, control, options);
  EXPECT_LT((fewer[1].positions - apart[1].positions).cwiseAbs().maxCoeff(), 1e-4f);
  options.seed = 1;
  EXPECT_GT((sample_motions(model, control, options)[1].positions - apart[1].positions).cwiseAbs().maxCoeff(), 1e-3f);
}

// A straight control of `style` and `content` at `speed` m/s, placed from its displacements.
Motion straight_control(const std::string& style, const std::string& content, double speed) {
  Motion control = synthetic_clip(style, content);
  control.displacements.setZero();
  control.displacements.col(1).setConstant(static_cast<float>(speed / control.fps));
  control.root.resize(0, 3);
  return control;
}

TEST(SampleMotions, FadeARunsStrengthToOneAtTheWalksSpeed) {
  // The tiny model's old walk goes at 0.70 m/s, its old run at 1.72: a run is told its
  // strength from 1.21 m/s on, 1 at 0.70 and below.
  const LoadedModel model = tiny_model();
  LoadedModel unfaded = tiny_model();  // no walking speed: the run's strength everywhere
  unfaded.info.cadence.speed.col(1).setZero();
  SampleOptions doubled, single;
  single.label_strength.named = {{"run", 1.0f}};
  ASSERT_EQ(doubled.label_strength.named, (std::vector<std::pair<std::string, float>>{{"run", 2.0f}}));
  auto positions = [](const LoadedModel& m, const Motion& control, const SampleOptions& options) {
    return sample_motions(m, control, options).front().positions;
  };
  const Motion slow = straight_control("old", "run", 0.6), fast = straight_control("old", "run", 1.5);
  EXPECT_EQ(positions(model, slow, doubled), positions(model, slow, single));
  EXPECT_GT((positions(unfaded, slow, doubled) - positions(model, slow, doubled)).cwiseAbs().maxCoeff(), 1e-3f);
  EXPECT_EQ(positions(model, fast, doubled), positions(unfaded, fast, doubled));
  EXPECT_GT((positions(model, fast, doubled) - positions(model, fast, single)).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(SampleMotions, LowPassTheModelsPosesWithoutFeedingThemBack) {
  const LoadedModel model = tiny_model();
  const Motion control = synthetic_clip("old", "walk");
  SampleOptions options;
  options.warmup_frames = 0;  // no warm-up frames for the filter to read: its start is mirrored
  options.smoothing_hz = 0;
  const Motion raw = sample_motions(model, control, options).front();
  options.smoothing_hz = kDefaultSmoothingHz;
  const Motion smoothed = sample_motions(model, control, options).front();
  const Poses root = control.root.cast<double>();
  const Poses raw_local = to_local_poses(raw.positions.cast<double>(), root);
  const Poses expected = low_pass(raw_local, kDefaultSmoothingHz, control.fps);
  // The filter's output is what the raw poses low-passed are: the model went on from the
  // raw poses, not from the filtered ones.
  EXPECT_LT((to_local_poses(smoothed.positions.cast<double>(), root) - expected).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_GT((smoothed.positions - raw.positions).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(SampleMotions, RejectsAnotherFrameRateAndMissingLabels) {
  const LoadedModel model = tiny_model();
  Motion control = synthetic_clip("old", "walk");
  control.fps = 60;
  EXPECT_THROW(sample_motions(model, control, {}), InputError);
  control = synthetic_clip("old", "walk");
  control.content.reset();
  EXPECT_THROW(sample_motions(model, control, {}), InputError);
}

TEST(TransferStyle, KeepsTheContentClipsLengthAndTakesTheStyleLabel) {
  const LoadedModel model = tiny_model();
  const Motion content = synthetic_clip("neutral", "walk");
  Motion style = synthetic_clip("proud", "run");
  const Motion motion = transfer_style(model, content, style);
  EXPECT_EQ(motion.num_frames(), content.num_frames());
  EXPECT_LT((motion.root - content.root).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_EQ(motion.style->names[size_t(motion.style->index.back())], "proud");
  EXPECT_EQ(motion.content->names[size_t(motion.content->index.back())], "walk");
  EXPECT_TRUE(motion.positions.allFinite());
}

// Decoding starts where encoding does, so the latents of a clip, decoded along its own
// trajectory with its own labels, give the clip back.
TEST(TransferStyle, GivesAClipRestyledWithItselfBack) {
  const LoadedModel model = tiny_model();
  const Motion clip = synthetic_clip("proud", "walk");
  const Motion motion = transfer_style(model, clip, clip, 0);
  EXPECT_LT((motion.positions - clip.positions).cwiseAbs().maxCoeff(), 1e-3f);
  // Low-passed, it comes back within a few millimetres: the filter keeps a real gait.
  const Motion smoothed = transfer_style(model, clip, clip);
  EXPECT_LT((smoothed.positions - clip.positions).cwiseAbs().maxCoeff(), 1e-2f);
}

}  // namespace
}  // namespace svr
