#include "kinematics/dataset.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"

namespace svr {
namespace {

LabelledClip clip_of(int frames, const std::string& style, bool test, double lean = 0.0) {
  SyntheticGait gait;
  gait.num_frames = frames * 4;
  gait.spine_lean_degrees = lean;
  ImportOptions options;
  options.style = style;
  options.content = "walk";
  Clip clip = import_bvh(synthetic_gait(gait), style + std::to_string(frames) + ".bvh", options);
  return {clip, test};
}

TEST(Dataset, WindowsCoverEveryFrameAndShortClipsFollowThePolicy) {
  std::vector<LabelledClip> clips = {clip_of(50, "old", false), clip_of(20, "old", false),
                                     clip_of(10, "proud", false), clip_of(40, "proud", true)};
  DatasetOptions options;
  options.mirror = options.reverse = false;
  const Dataset d = build_dataset(clips, options);
  ASSERT_EQ(d.clips.size(), 3u);  // the 10-frame clip is below min_frames
  EXPECT_EQ(d.dropped_clips.size(), 1u);
  EXPECT_EQ(d.dropped_frames, 10);
  std::vector<std::set<int>> covered(d.clips.size());
  for (const DatasetWindow& w : d.windows) {
    EXPECT_LE(w.start + w.length, d.clips[w.clip].num_frames);
    EXPECT_TRUE(w.length == options.window || w.length == d.clips[w.clip].num_frames);
    for (int t = w.start; t < w.start + w.length; ++t) covered[w.clip].insert(t);
  }
  for (size_t c = 0; c < d.clips.size(); ++c)
    EXPECT_EQ(static_cast<int>(covered[c].size()), d.clips[c].num_frames) << d.clips[c].name;
  // 50 frames: starts 0, 8, 16 and one aligned with the end (18).
  int windows_of_first = 0;
  for (const DatasetWindow& w : d.windows) windows_of_first += w.clip == 0;
  EXPECT_EQ(windows_of_first, 4);
}

TEST(Dataset, StatisticsComeFromTrainingFramesOnly) {
  std::vector<LabelledClip> clips = {clip_of(40, "old", false), clip_of(40, "proud", true, 40.0)};
  DatasetOptions options;
  options.mirror = options.reverse = false;
  const Dataset with_test = build_dataset(clips, options);
  const Dataset without_test = build_dataset({clips[0]}, options);
  EXPECT_LT((with_test.mean - without_test.mean).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((with_test.std - without_test.std).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE((with_test.std.array() > 0).all());
}

TEST(Dataset, AugmentationAppliesToTrainingClipsOnly) {
  std::vector<LabelledClip> clips = {clip_of(40, "old", false), clip_of(40, "proud", true)};
  const Dataset d = build_dataset(clips, DatasetOptions{});
  int train = 0, test = 0;
  for (const DatasetClip& c : d.clips) (c.test ? test : train) += 1;
  EXPECT_EQ(train, 4);
  EXPECT_EQ(test, 1);
  // With mirrored copies, the mean sideways position of the hips is zero.
  EXPECT_NEAR(d.mean(0), 0.0, 1e-9);
}

TEST(Dataset, StitchedClipsJoinEachStylesTrainingClipsOfTheContent) {
  std::vector<LabelledClip> clips = {clip_of(40, "old", false),   clip_of(30, "old", false),
                                     clip_of(36, "old", false),   clip_of(44, "old", true),
                                     clip_of(40, "proud", false), clip_of(30, "proud", false)};
  DatasetOptions options;
  options.mirror = options.reverse = false;
  options.stitch_contents = {"walk"};
  const Dataset d = build_dataset(clips, options);
  std::vector<const DatasetClip*> stitched;
  for (const DatasetClip& c : d.clips)
    if (c.augmentation == Augmentation::stitched) stitched.push_back(&c);
  ASSERT_EQ(stitched.size(), 2u);  // one a style
  EXPECT_EQ(d.clips.size(), clips.size() + 2);
  for (const DatasetClip* c : stitched) {
    EXPECT_FALSE(c->test);
    EXPECT_EQ(c->name.rfind("stitched 1: ", 0), 0u) << c->name;
    EXPECT_GT(c->num_frames, 40) << c->name;
  }
  // Three old clips joined into one longer than the two longest; the test clip is not in it.
  const DatasetClip& old = *stitched[d.style_names[size_t(stitched[0]->style)] == "old" ? 0 : 1];
  EXPECT_GT(old.num_frames, 76);
  EXPECT_EQ(old.name.find("old44.bvh"), std::string::npos) << old.name;

  options.mirror = options.reverse = true;
  options.stitch_copies = 2;
  int copies = 0;
  for (const DatasetClip& c : build_dataset(clips, options).clips)
    copies += (static_cast<int>(c.augmentation) & static_cast<int>(Augmentation::stitched)) != 0;
  EXPECT_EQ(copies, 2 * 2 * 4);  // two orders a style, each with its mirrored and reversed copies

  options.stitch_contents = {"run"};
  EXPECT_THROW(build_dataset(clips, options), InputError);
}

TEST(Dataset, PerStyleSplitIsSeededAndIndependentOfOrder) {
  std::vector<std::string> names, styles;
  for (int i = 0; i < 30; ++i) {
    names.push_back("clip" + std::to_string(i));
    styles.push_back(i % 3 ? "old" : "proud");
  }
  const std::vector<bool> split = split_by_style(names, styles, 0.1, 7);
  std::vector<std::string> reversed_names(names.rbegin(), names.rend());
  std::vector<std::string> reversed_styles(styles.rbegin(), styles.rend());
  const std::vector<bool> split_reversed = split_by_style(reversed_names, reversed_styles, 0.1, 7);
  int proud_test = 0, old_test = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(split[i], split_reversed[names.size() - 1 - i]);
    if (split[i]) (styles[i] == "proud" ? proud_test : old_test) += 1;
  }
  EXPECT_EQ(proud_test, 1);  // ceil(10% of 10)
  EXPECT_EQ(old_test, 2);    // ceil(10% of 20)
  EXPECT_NE(split, split_by_style(names, styles, 0.1, 8));
}

}  // namespace
}  // namespace svr
