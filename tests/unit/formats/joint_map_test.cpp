#include "formats/joint_map.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace svr {
namespace {

namespace sk = skeleton21;

std::string full_map(const std::string& extra = "") {
  std::string text = "{\"metres_per_unit\": 0.01, \"joints\": {";
  for (int j = 0; j < sk::kNumJoints; ++j)
    text += (j ? ", \"" : "\"") + std::string(sk::kJointNames[j]) + "\": \"src_" + std::to_string(j) + "\"";
  return text + extra + "}}";
}

std::string error_of(const std::string& text) {
  try {
    parse_joint_map(text, "map.json");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

TEST(JointMap, ParsesNamesAndPoints) {
  const JointMap map = parse_joint_map(full_map(), "map.json");
  EXPECT_EQ(map.metres_per_unit, 0.01);
  EXPECT_EQ(map.sources[sk::kHead].joint, "src_12");
  const JointMap with_point = parse_joint_map(
      full_map(", \"LeftHandIndex1\": {\"joint\": \"hand\", \"offset\": [4, 0, 1]}"), "map.json");
  EXPECT_EQ(with_point.sources[sk::kLeftHandIndex1].joint, "hand");
  EXPECT_EQ(with_point.sources[sk::kLeftHandIndex1].offset, Eigen::Vector3d(4, 0, 1));
}

TEST(JointMap, BuiltInMapsAreCompleteAndDetected) {
  EXPECT_EQ(builtin_joint_map_names(), (std::vector<std::string>{"cmu", "bandai-namco"}));
  std::vector<std::string> names;
  for (const JointSource& s : builtin_joint_map("bandai-namco")->sources) names.push_back(s.joint);
  EXPECT_EQ(detect_joint_map(names)->name, "bandai-namco");
  EXPECT_EQ(missing_joints(*builtin_joint_map("cmu"), names).size(), 18u);  // all but Hips, Spine, Head
  EXPECT_EQ(builtin_joint_map("nope"), nullptr);
}

TEST(JointMap, ErrorsSayWhatIsWrong) {
  EXPECT_NE(error_of("{\"joints\": {").find("malformed JSON"), std::string::npos);
  EXPECT_NE(error_of("[]").find("\"joints\" object"), std::string::npos);
  EXPECT_NE(error_of("{\"joints\": {\"Hips\": \"a\"}}").find("which joint is 'LeftUpLeg'"), std::string::npos);
  EXPECT_NE(error_of(full_map(", \"Tail\": \"t\"")).find("unknown joint 'Tail'"), std::string::npos);
  EXPECT_NE(error_of(full_map(", \"Head\": 3")).find("must map to a joint name"), std::string::npos);
  EXPECT_NE(error_of(full_map(", \"Head\": {\"joint\": \"h\", \"offset\": [1, 2]}")).find("[x, y, z]"),
            std::string::npos);
  std::string negative = full_map();
  negative.replace(negative.find("0.01"), 4, "-1");
  EXPECT_NE(error_of(negative).find("positive number"), std::string::npos);
  EXPECT_NE(error_of(full_map()).find("no error"), std::string::npos);
}

}  // namespace
}  // namespace svr
