#include "formats/bvh_import.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "formats/synthetic_bvh.h"
#include "kinematics/resample.h"
#include "unit/test_data.h"

namespace svr {
namespace {

namespace sk = skeleton21;
namespace fs = std::filesystem;

// The checks the issue asks of every imported clip, on any data.
struct ClipChecks {
  double reconstruction_error = 0;  // m: world from float32 local poses + displacements vs FK
  double bone_length_spread = 0;    // m: largest change of a bone's length within the clip
  double toe_contact_height = 0;    // m: mean of the two toes' median height in contact
  double worst_toe = 0;             // m: the farther toe's |median height| in contact
  double lowest_foot = 0;           // m: lowest foot joint over the clip
};

ClipChecks check_clip(const BvhFile& bvh, const std::string& path, const ImportOptions& options) {
  const Clip clip = import_bvh(bvh, path, options);
  std::vector<std::string> names;
  for (const BvhJoint& j : bvh.joints) names.push_back(j.name);
  const JointMap& map = options.joint_map ? *options.joint_map : *detect_joint_map(names);
  const double unit = options.metres_per_unit > 0 ? options.metres_per_unit : map.metres_per_unit;
  Poses fk = resample(world_positions21(bvh, map, unit), 1.0 / bvh.frame_time, options.fps);
  const double floor = floor_height(fk);
  for (int j = 0; j < sk::kNumJoints; ++j) fk.col(3 * j + 1).array() -= floor;

  ClipChecks checks;
  // What a tool downstream has: float32 local poses, displacements and the first root.
  const Poses local = clip.local.cast<float>().cast<double>();
  const Poses displacements = clip.displacements.cast<float>().cast<double>();
  const Eigen::Vector3d first_root = clip.root.row(0).cast<float>().cast<double>().transpose();
  const Poses rebuilt = to_world_poses(local, root_from_displacements(displacements, first_root));
  checks.reconstruction_error = (rebuilt - fk).cwiseAbs().maxCoeff();
  for (int j = 1; j < sk::kNumJoints; ++j) {
    // A bone that skips a source joint (Bandai-Namco's shoulders) bends: only the bones that
    // are one source bone, or a point fixed in one joint, must keep their length.
    const int source = bvh.find(map.sources[j].joint);
    const int parent_source = bvh.find(map.sources[sk::kParents[j]].joint);
    if (bvh.joints[source].parent != parent_source && source != parent_source) continue;
    Eigen::VectorXd lengths(clip.num_frames());
    for (Eigen::Index t = 0; t < clip.num_frames(); ++t)
      lengths(t) = (clip.world.row(t).segment<3>(3 * j) - clip.world.row(t).segment<3>(3 * sk::kParents[j])).norm();
    checks.bone_length_spread = std::max(checks.bone_length_spread, lengths.maxCoeff() - lengths.minCoeff());
  }
  for (int k : {1, 3}) {
    std::vector<double> heights;
    for (Eigen::Index t = 0; t < clip.num_frames(); ++t)
      if (clip.contacts(t, k)) heights.push_back(clip.world(t, 3 * sk::kFootJoints[k] + 1));
    if (heights.empty()) continue;
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    checks.toe_contact_height += 0.5 * heights[heights.size() / 2];
    checks.worst_toe = std::max(checks.worst_toe, std::abs(heights[heights.size() / 2]));
  }
  checks.lowest_foot = INFINITY;
  for (int j : sk::kFootJoints) checks.lowest_foot = std::min(checks.lowest_foot, clip.world.col(3 * j + 1).minCoeff());
  return checks;
}

void expect_good(const ClipChecks& c, const std::string& name) {
  EXPECT_LT(c.reconstruction_error, 1e-3) << name;
  EXPECT_LT(c.bone_length_spread, 1e-4) << name;
  // The feet stand on the floor. Some Xia captures plant one toe up to 6 cm above the
  // other, so each toe alone may be up to 3.5 cm off, and the lower one sink as far.
  EXPECT_LT(std::abs(c.toe_contact_height), 0.02) << name;
  EXPECT_LT(c.worst_toe, 0.035) << name;
  EXPECT_GT(c.lowest_foot, -0.03) << name;
}

std::vector<fs::path> bvh_files(const std::string& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(LabelsFromFileName, XiaAndBandaiNamco) {
  EXPECT_EQ(labels_from_file_name("/a/b/old_13_002.bvh")->style, "old");
  EXPECT_EQ(labels_from_file_name("old_13_002.bvh")->content, "run");
  EXPECT_EQ(labels_from_file_name("proud_07_000.bvh")->content, "walk");
  EXPECT_EQ(labels_from_file_name("sexy_26_000.bvh")->content, "trans");
  EXPECT_EQ(labels_from_file_name("dataset-1_walk-back_not-confident_001.bvh")->style, "not-confident");
  EXPECT_EQ(labels_from_file_name("dataset-1_walk-back_not-confident_001.bvh")->content, "walk-back");
  EXPECT_FALSE(labels_from_file_name("happy_01_000.bvh"));   // not a Xia style
  EXPECT_FALSE(labels_from_file_name("old_29_000.bvh"));     // no content 29
  EXPECT_FALSE(labels_from_file_name("walk.bvh"));
}

TEST(ImportBvh, SyntheticClipPassesEveryCheck) {
  for (double turn : {0.0, 25.0, -40.0}) {
    SyntheticGait gait;
    gait.turn_degrees_per_second = turn;
    expect_good(check_clip(synthetic_gait(gait), "neutral_01_000.bvh", {}), "synthetic");
  }
}

TEST(ImportBvh, UnknownNameNeedsLabelsByFlag) {
  const BvhFile bvh = synthetic_gait({});
  EXPECT_THROW(import_bvh(bvh, "walk.bvh", {}), InputError);
  ImportOptions options;
  options.style = "old";
  options.content = "walk";
  EXPECT_EQ(import_bvh(bvh, "walk.bvh", options).style, "old");
}

TEST(ImportBvh, MissingJointIsNamed) {
  BvhFile bvh = synthetic_gait({});
  JointMap map = *builtin_joint_map("cmu");
  map.sources[sk::kLeftHand].joint = "LeftPalm";
  ImportOptions options;
  options.joint_map = &map;
  try {
    import_bvh(bvh, "old_01_000.bvh", options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'LeftPalm'"), std::string::npos) << e.what();
  }
  bvh.joints[3].name = "Knee";  // LeftLeg: no built-in map fits any more
  EXPECT_THROW(import_bvh(bvh, "old_01_000.bvh", {}), InputError);
}

TEST(ImportBvh, EveryXiaClip) {
  const std::string data = test::shared_data_dir();
  if (data.empty()) GTEST_SKIP() << "../shared/data not found (set STYLEVR_DATA): skipping the Xia import checks";
  ClipChecks worst;
  int files = 0;
  for (const fs::path& file : bvh_files(data + "/mocap_xia")) {
    const ClipChecks c = check_clip(read_bvh_file(file.string()), file.string(), {});
    expect_good(c, file.filename().string());
    worst.reconstruction_error = std::max(worst.reconstruction_error, c.reconstruction_error);
    worst.bone_length_spread = std::max(worst.bone_length_spread, c.bone_length_spread);
    worst.toe_contact_height = std::max(worst.toe_contact_height, std::abs(c.toe_contact_height));
    worst.worst_toe = std::max(worst.worst_toe, c.worst_toe);
    ++files;
  }
  EXPECT_EQ(files, 572);
  std::printf("Xia: %d clips; worst: reconstruction %.2e m, bone length spread %.2e m, "
              "planted toes %.3f m (mean of both), %.3f m (one toe)\n", files,
              worst.reconstruction_error, worst.bone_length_spread, worst.toe_contact_height,
              worst.worst_toe);
}

TEST(ImportBvh, EveryBandaiNamcoClip) {
  const std::string data = test::shared_data_dir();
  if (data.empty()) GTEST_SKIP() << "../shared/data not found (set STYLEVR_DATA): skipping the Bandai-Namco import checks";
  int files = 0;
  for (const fs::path& file : bvh_files(data + "/bandai_namco_motiondataset_1")) {
    expect_good(check_clip(read_bvh_file(file.string()), file.string(), {}), file.filename().string());
    ++files;
  }
  EXPECT_EQ(files, 105);
}

}  // namespace
}  // namespace svr
