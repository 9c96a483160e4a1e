#include "formats/motion_stream.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "core/error.h"
#include "formats/npy.h"

namespace svr::stream {
namespace {

Motion full_motion() {
  Motion m;
  m.fps = 29.97;
  m.skeleton = Skeleton{{"root", "knee", "ankle"}, {-1, 0, 1},
                        {Eigen::Vector3d(0, 0.9, 0), Eigen::Vector3d(0.1, -0.45, 0), Eigen::Vector3d(0, -0.42, 0.01)}};
  const int frames = 5;
  m.positions = FrameMatrix::Random(frames, 9);
  m.root = FrameMatrix::Random(frames, 3);
  m.displacements = FrameMatrix::Random(frames, 3);
  m.style = LabelTrack{{"old", "proud"}, {0, 0, 1, 1, 1}};
  m.content = LabelTrack::constant("walk", frames);
  m.contacts = Contacts{{"ankle"}, FrameFlags::Zero(frames, 1)};
  m.contacts->flags(2, 0) = 1;
  m.rotations = FrameMatrix::Random(frames, 12);
  m.root_translation = FrameMatrix::Random(frames, 3);
  m.metadata["source"] = "test";
  m.metadata["seed"] = 7;
  return m;
}

void expect_equal(const Motion& a, const Motion& b) {
  EXPECT_EQ(a.fps, b.fps);
  ASSERT_EQ(a.skeleton.has_value(), b.skeleton.has_value());
  if (a.skeleton) {
    EXPECT_EQ(a.skeleton->joint_names, b.skeleton->joint_names);
    EXPECT_EQ(a.skeleton->parents, b.skeleton->parents);
    for (int j = 0; j < a.skeleton->num_joints(); ++j)
      EXPECT_LT((a.skeleton->offsets[j] - b.skeleton->offsets[j]).norm(), 1e-7);  // float32 in the stream
  }
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.root, b.root);
  EXPECT_EQ(a.displacements, b.displacements);
  EXPECT_EQ(a.rotations, b.rotations);
  EXPECT_EQ(a.root_translation, b.root_translation);
  ASSERT_EQ(a.style.has_value(), b.style.has_value());
  if (a.style) {
    EXPECT_EQ(a.style->names, b.style->names);
    EXPECT_EQ(a.style->index, b.style->index);
  }
  ASSERT_EQ(a.content.has_value(), b.content.has_value());
  ASSERT_EQ(a.contacts.has_value(), b.contacts.has_value());
  if (a.contacts) {
    EXPECT_EQ(a.contacts->joints, b.contacts->joints);
    EXPECT_TRUE(a.contacts->flags == b.contacts->flags);
  }
  EXPECT_EQ(a.metadata, b.metadata);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string error_of(std::string_view bytes) {
  try {
    decode(bytes, "in.json");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

TEST(MotionStream, AnOutputsEncodingIsItsFormatElseItsExtension) {
  EXPECT_EQ(encoding_for("", "out.npz"), Encoding::npz);
  EXPECT_EQ(encoding_for("", "dir.npz/out.npy"), Encoding::npy);
  EXPECT_EQ(encoding_for("", "out.json"), Encoding::json);
  EXPECT_EQ(encoding_for("", "-"), Encoding::json);
  EXPECT_EQ(encoding_for("json", "out.npz"), Encoding::json);
  EXPECT_EQ(encoding_for("npy", "-"), Encoding::npy);
}

TEST(MotionStream, JsonRoundTripIsExact) {
  const Motion m = full_motion();
  const std::string json = encode(m, Encoding::json);
  EXPECT_EQ(detect(json, "x"), Encoding::json);
  expect_equal(decode(json, "x"), m);
  EXPECT_EQ(encode(decode(json, "x"), Encoding::json), json);
}

TEST(MotionStream, NpzRoundTripIsExact) {
  const Motion m = full_motion();
  const std::string npz = encode(m, Encoding::npz);
  EXPECT_EQ(detect(npz, "x"), Encoding::npz);
  expect_equal(decode(npz, "x"), m);
}

TEST(MotionStream, NpyIsThePositionsAlone) {
  const Motion m = full_motion();
  const std::string npy = encode(m, Encoding::npy);
  EXPECT_EQ(detect(npy, "x"), Encoding::npy);
  const npy::Array array = npy::decode(npy, "x");
  EXPECT_EQ(array.dtype, npy::DType::float32);
  EXPECT_EQ(array.shape, (std::vector<std::size_t>{5, 3, 3}));
  const Motion back = decode(npy, "x");
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(back.fps, 0.0);  // not carried by a bare NPY
  EXPECT_THROW(require(back, {Field::fps}, "x"), InputError);
}

TEST(MotionStream, EveryReleasedVersionStillLoads) {
  for (int version = 1; version <= kVersion; ++version)
    for (const char* extension : {".json", ".npz"}) {
      const std::string path = std::string(SVR_TEST_FIXTURES_DIR) + "/motion/v" + std::to_string(version) + extension;
      const Motion m = decode(read_file(path), path);
      EXPECT_EQ(m.fps, 10.0) << path;
      EXPECT_EQ(m.num_joints(), 21) << path;
      EXPECT_GT(m.num_frames(), 5) << path;
      EXPECT_EQ(m.style->names, std::vector<std::string>{"proud"}) << path;
      EXPECT_EQ(m.content->names, std::vector<std::string>{"walk"}) << path;
      EXPECT_EQ(m.metadata["source"], "proud_01_000.bvh") << path;
    }
}

TEST(MotionStream, RequireNamesTheMissingFieldAndItsProducer) {
  Motion m;
  m.fps = 30;
  try {
    require(m, {Field::fps, Field::displacements}, "in.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no displacements (bvh-import or velocity-design"), std::string::npos);
  }
}

TEST(MotionStream, BadInputsGiveOneClearError) {
  EXPECT_NE(error_of("").find("input is empty"), std::string::npos);
  EXPECT_NE(error_of("hello").find("not a motion stream"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"fps\": 30,").find("malformed JSON"), std::string::npos);
  EXPECT_NE(error_of("{\"fps\": 30}").find("version"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 2}").find("stream version 2"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"fps\": -3}").find("positive"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"speed\": 3}").find("unknown field"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"root\": [[0, 0, 0], [0, 0]]}").find("root[1]"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"root\": [[0, 0, \"a\"]]}").find("not a number"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"root\": [[0, 0, 0]], \"displacements\": [[0, 0, 0], [0, 0, 0]]}")
                .find("frames but the motion has"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"labels\": {\"style\": {\"names\": [\"a\"], \"index\": [1]}}}")
                .find("outside"), std::string::npos);
  EXPECT_NE(error_of("{\"version\": 1, \"root\": [[0, 0, 1e999]]}").find("in.json"), std::string::npos);
}

TEST(MotionStream, TruncatedBinaryStreamsFail) {
  const Motion m = full_motion();
  for (Encoding encoding : {Encoding::npz, Encoding::npy}) {
    const std::string bytes = encode(m, encoding);
    for (size_t length = 0; length < bytes.size(); length += 7)
      EXPECT_THROW(decode(std::string_view(bytes).substr(0, length), "x"), InputError) << length;
  }
}

}  // namespace
}  // namespace svr::stream
