#include "synthesis/synthesis.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"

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
  const Motion motion = transfer_style(model, clip, clip);
  EXPECT_LT((motion.positions - clip.positions).cwiseAbs().maxCoeff(), 1e-3f);
}

}  // namespace
}  // namespace svr
