#include "formats/dataset_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"

namespace svr {
namespace {

Dataset small_dataset(const DatasetOptions& dataset_options = {}) {
  std::vector<LabelledClip> clips;
  for (int i = 0; i < 4; ++i) {
    SyntheticGait gait;
    gait.num_frames = 100 + 40 * i;
    gait.spine_lean_degrees = 10.0 * i;
    ImportOptions options;
    options.style = i % 2 ? "old" : "proud";
    options.content = "walk";
    clips.push_back({import_bvh(synthetic_gait(gait), "clip" + std::to_string(i) + ".bvh", options), i == 3});
  }
  SyntheticGait tiny;
  tiny.num_frames = 20;
  ImportOptions options;
  options.style = "old";
  options.content = "run";
  clips.push_back({import_bvh(synthetic_gait(tiny), "tiny.bvh", options), false});
  return build_dataset(clips, dataset_options);
}

TEST(DatasetFile, RoundTrip) {
  const Dataset d = small_dataset();
  const std::string bytes = dataset_file::encode(d);
  const Dataset back = dataset_file::decode(bytes, "ds.npz");
  EXPECT_EQ(back.fps, d.fps);
  EXPECT_EQ(back.style_names, d.style_names);
  EXPECT_EQ(back.content_names, d.content_names);
  ASSERT_EQ(back.clips.size(), d.clips.size());
  for (size_t c = 0; c < d.clips.size(); ++c) {
    EXPECT_EQ(back.clips[c].name, d.clips[c].name);
    EXPECT_EQ(back.clips[c].test, d.clips[c].test);
    EXPECT_EQ(back.clips[c].augmentation, d.clips[c].augmentation);
    EXPECT_EQ(back.clips[c].first_frame, d.clips[c].first_frame);
  }
  EXPECT_EQ(back.windows.size(), d.windows.size());
  EXPECT_LT((back.poses - d.poses).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(back.contacts == d.contacts);
  EXPECT_LT((back.std - d.std).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(back.dropped_clips, std::vector<std::string>{"tiny.bvh"});
  EXPECT_EQ(summarize(back), summarize(d));
  EXPECT_EQ(dataset_file::encode(back).size(), bytes.size());
}

TEST(DatasetFile, RoundTripOfStitchedClipsAndTheirOptions) {
  DatasetOptions options;
  options.stitch_contents = {"walk"};
  options.stitch_copies = 2;
  const Dataset d = small_dataset(options);
  const Dataset back = dataset_file::decode(dataset_file::encode(d), "ds.npz");
  int stitched = 0;
  for (size_t c = 0; c < d.clips.size(); ++c) {
    EXPECT_EQ(back.clips[c].augmentation, d.clips[c].augmentation);
    EXPECT_EQ(back.clips[c].name, d.clips[c].name);
    stitched += static_cast<int>(d.clips[c].augmentation) >= static_cast<int>(Augmentation::stitched);
  }
  EXPECT_EQ(stitched, 2 * 4);  // proud's two training walks (old has one) in two orders, four copies each
  EXPECT_EQ(back.options.stitch_contents, options.stitch_contents);
  EXPECT_EQ(back.options.stitch_copies, 2);
  EXPECT_EQ(back.options.stitch_blend, options.stitch_blend);
}

TEST(DatasetFile, RejectsOtherFilesAndTruncation) {
  const std::string bytes = dataset_file::encode(small_dataset());
  EXPECT_THROW(dataset_file::decode(bytes.substr(0, bytes.size() / 2), "ds.npz"), InputError);
  EXPECT_THROW(dataset_file::decode("not a zip", "ds.npz"), InputError);
}

}  // namespace
}  // namespace svr
