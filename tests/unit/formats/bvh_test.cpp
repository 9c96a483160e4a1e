#include "formats/bvh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "core/conventions.h"
#include "core/error.h"
#include "tests/unit/test_data.h"

namespace svr {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr const char* kSource = "test.bvh";

// Root with 6 channels, a child with the odd order "Xrotation Zrotation Yrotation" and an
// End Site, a child with a single position channel, and a joint without channels.
const std::string kHierarchy =
    "HIERARCHY\n"
    "ROOT root\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "\tJOINT arm\n"
    "\t{\n"
    "\t\tOFFSET 1 0 0\n"
    "\t\tCHANNELS 3 Xrotation Zrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 2 0\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT slider\n"
    "\t{\n"
    "\t\tOFFSET 0.5 1 -0.5\n"
    "\t\tCHANNELS 4 Yposition Zrotation Yrotation Xrotation\n"
    "\t\tJOINT fixed\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 0 3\n"
    "\t\t\tEnd Site\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 1 1 1\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "}\n";
constexpr int kChannels = 13;
const std::string kFrame1 = "0 0 0 0 0 0 0 0 0 5 0 0 0";
const std::string kFrame2 = "10 20 30 90 0 0 0 90 0 7 0 0 0";

std::string with_frames(int declared, const std::vector<std::string>& lines,
                        const std::string& frame_time = "0.0333333") {
  std::string text = kHierarchy + "MOTION\nFrames: " + std::to_string(declared) +
                     "\nFrame Time: " + frame_time + "\n";
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

const std::string kTiny = with_frames(2, {kFrame1, kFrame2});

int count_lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}
const int kFirstFrameLine = count_lines(with_frames(1, {})) + 1;

// The 1-based number of the first line that contains `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n')) + 1;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string written(const BvhFile& bvh) {
  std::ostringstream out;
  write_bvh(out, bvh);
  return out.str();
}

bool bit_identical(const BvhFile& a, const BvhFile& b) {
  return a == b &&
         std::memcmp(a.frames.data(), b.frames.data(),
                     sizeof(double) * static_cast<size_t>(a.frames.size())) == 0 &&
         std::memcmp(&a.frame_time, &b.frame_time, sizeof(double)) == 0;
}

void expect_round_trip(const BvhFile& bvh) {
  const std::string text = written(bvh);
  const BvhFile back = parse_bvh(text, "written.bvh");
  EXPECT_TRUE(bit_identical(back, bvh)) << text.substr(0, 2000);
  EXPECT_EQ(written(back), text);
}

void expect_near(const Vector3d& actual, const Vector3d& expected) {
  EXPECT_LT((actual - expected).norm(), 1e-12)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

Vector3d position(const BvhPositions& positions, int frame, int joint) {
  return positions.block<1, 3>(frame, 3 * joint).transpose();
}

Quaterniond about(const Vector3d& axis, double degrees) {
  return Quaterniond(AngleAxisd(degrees * kPi / 180.0, axis));
}

// ---------------------------------------------------------------- parsing

TEST(BvhRead, ParsesTheStructure) {
  const BvhFile bvh = parse_bvh(kTiny, kSource);
  ASSERT_EQ(bvh.num_joints(), 4);
  EXPECT_EQ(bvh.num_channels(), kChannels);
  EXPECT_EQ(bvh.num_frames(), 2);
  EXPECT_EQ(bvh.frames.cols(), kChannels);
  EXPECT_EQ(bvh.frame_time, 0.0333333);
  EXPECT_EQ(bvh.parents(), (std::vector<int>{-1, 0, 0, 2}));
  EXPECT_EQ(bvh.find("slider"), 2);
  EXPECT_EQ(bvh.find("nobody"), -1);

  const BvhJoint& arm = bvh.joints[1];
  EXPECT_EQ(arm.name, "arm");
  EXPECT_EQ(arm.offset, Vector3d(1, 0, 0));
  EXPECT_EQ(arm.channels, (std::vector<BvhChannel>{BvhChannel::x_rotation, BvhChannel::z_rotation,
                                                   BvhChannel::y_rotation}));
  ASSERT_TRUE(arm.end_site.has_value());
  EXPECT_EQ(*arm.end_site, Vector3d(0, 2, 0));
  EXPECT_FALSE(bvh.joints[2].end_site.has_value());
  EXPECT_TRUE(bvh.joints[3].channels.empty());
  EXPECT_EQ(bvh.joints[0].channels.front(), BvhChannel::x_position);
  EXPECT_EQ(bvh.frames(1, 0), 10);
  EXPECT_EQ(bvh.frames(1, 9), 7);
}

TEST(BvhRead, AcceptsCrlfSpacesTabsBracesOnTheHeaderLineAndWrappedFrames) {
  std::string text = replaced(kTiny, "ROOT root\n{\n", "ROOT root {\n");
  text = replaced(text, "\t\tCHANNELS 3 Xrotation", "  \t CHANNELS   3\tXrotation");
  text = replaced(text, kFrame2, "10 20 30 90 0 0\n  0 90 0 7 0 0 0");  // one frame, two lines
  std::string crlf;
  for (const char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(parse_bvh(crlf, kSource), parse_bvh(kTiny, kSource));
}

TEST(BvhRead, KeepsNamesWithSpacesAndAnyPositionChannelOrder) {
  const std::string text =
      "HIERARCHY\nROOT Bip01\n{\n OFFSET 0 0 0\n CHANNELS 3 Zposition Xposition Yposition\n"
      " JOINT Bip01 L Thigh\n {\n  OFFSET 1 2 3\n  End Site\n  {\n   OFFSET 0 0 1\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n3 1 2\n";
  const BvhFile bvh = parse_bvh(text, kSource);
  EXPECT_EQ(bvh.joints[1].name, "Bip01 L Thigh");
  JointTransforms local;
  bvh.local_transforms(0, local);
  expect_near(local.translations[0], Vector3d(1, 2, 3));
  expect_near(local.translations[1], Vector3d(1, 2, 3));
  expect_round_trip(bvh);
}

TEST(BvhRead, SkipsAUtf8ByteOrderMark) {
  EXPECT_EQ(parse_bvh("\xEF\xBB\xBF" + kTiny, kSource), parse_bvh(kTiny, kSource));
}

TEST(BvhRead, WritesAndReadsAFile) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("svr_bvh_test_" + std::to_string(::getpid()) + ".bvh"))
                               .string();
  const BvhFile bvh = parse_bvh(kTiny, kSource);
  write_bvh_file(path, bvh);
  EXPECT_TRUE(bit_identical(read_bvh_file(path), bvh));
  std::filesystem::remove(path);
}

TEST(BvhRead, ReadsFromAStream) {
  std::istringstream in(kTiny);
  EXPECT_EQ(read_bvh(in, kSource), parse_bvh(kTiny, kSource));
}

TEST(BvhRead, MissingFileNamesThePath) {
  try {
    read_bvh_file("/nonexistent/walk.bvh");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.where(), "/nonexistent/walk.bvh");
  }
}

TEST(BvhRead, DeepHierarchyNeedsNoRecursion) {
  constexpr int kDepth = 2000;  // the written file has kDepth^2 indenting tabs
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n";
  for (int j = 1; j < kDepth; ++j) text += "JOINT j" + std::to_string(j) + "\n{\nOFFSET 0 1 0\n";
  text += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int j = 0; j < kDepth; ++j) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 1\n90\n";
  const BvhFile bvh = parse_bvh(text, kSource);
  ASSERT_EQ(bvh.num_joints(), kDepth);
  EXPECT_EQ(bvh.joints.back().parent, kDepth - 2);
  const BvhPositions tip = bvh.world_positions(kDepth - 1, *bvh.joints.back().end_site);
  EXPECT_NEAR(tip(0, 0), -kDepth, 1e-6);  // the chain along y, turned 90 degrees about z
  EXPECT_NEAR(tip(0, 1), 0, 1e-6);
  expect_round_trip(bvh);
}

// ---------------------------------------------------------------- channel convention

TEST(BvhLocalTransforms, RotationIsTheProductOfTheChannelsInFileOrder) {
  const BvhFile bvh = parse_bvh(with_frames(1, {"0 0 0 10 20 30 40 50 60 0 70 80 90"}), kSource);
  JointTransforms local;
  bvh.local_transforms(0, local);
  ASSERT_EQ(local.num_joints(), 4);
  // Root "Zrotation Yrotation Xrotation" = Rz(10) * Ry(20) * Rx(30).
  const Quaterniond root =
      about(Vector3d::UnitZ(), 10) * about(Vector3d::UnitY(), 20) * about(Vector3d::UnitX(), 30);
  EXPECT_LT(local.rotations[0].angularDistance(root), 1e-12);
  // Arm "Xrotation Zrotation Yrotation" = Rx(40) * Rz(50) * Ry(60).
  const Quaterniond arm =
      about(Vector3d::UnitX(), 40) * about(Vector3d::UnitZ(), 50) * about(Vector3d::UnitY(), 60);
  EXPECT_LT(local.rotations[1].angularDistance(arm), 1e-12);
  const Quaterniond slider =
      about(Vector3d::UnitZ(), 70) * about(Vector3d::UnitY(), 80) * about(Vector3d::UnitX(), 90);
  EXPECT_LT(local.rotations[2].angularDistance(slider), 1e-12);
  EXPECT_LT(local.rotations[3].angularDistance(Quaterniond::Identity()), 1e-12);
}

TEST(BvhLocalTransforms, PositionChannelsReplaceTheOffset) {
  const BvhFile bvh = parse_bvh(kTiny, kSource);
  JointTransforms local;
  bvh.local_transforms(1, local);
  expect_near(local.translations[0], Vector3d(10, 20, 30));    // root OFFSET is 0 0 0
  expect_near(local.translations[1], Vector3d(1, 0, 0));       // no position channels: OFFSET
  expect_near(local.translations[2], Vector3d(0.5, 7, -0.5));  // Yposition replaces y only
  expect_near(local.translations[3], Vector3d(0, 0, 3));
  EXPECT_THROW(bvh.local_transforms(2, local), InputError);
}

TEST(BvhForwardKinematics, HandComputedTinySkeleton) {
  const BvhFile bvh = parse_bvh(kTiny, kSource);
  const BvhPositions world = bvh.world_positions();
  ASSERT_EQ(world.rows(), 2);
  ASSERT_EQ(world.cols(), 12);
  // Frame 1: no rotation.
  expect_near(position(world, 0, 0), Vector3d(0, 0, 0));
  expect_near(position(world, 0, 1), Vector3d(1, 0, 0));
  expect_near(position(world, 0, 2), Vector3d(0.5, 5, -0.5));
  expect_near(position(world, 0, 3), Vector3d(0.5, 5, 2.5));
  // Frame 2: root at (10, 20, 30) turned 90 degrees about z, so (x, y, z) -> (-y, x, z);
  // the arm turns another 90 degrees about z.
  expect_near(position(world, 1, 0), Vector3d(10, 20, 30));
  expect_near(position(world, 1, 1), Vector3d(10, 21, 30));
  expect_near(position(world, 1, 2), Vector3d(3, 20.5, 29.5));
  expect_near(position(world, 1, 3), Vector3d(3, 20.5, 32.5));

  const BvhPositions arm_tip = bvh.world_positions(1, *bvh.joints[1].end_site);
  expect_near(arm_tip.row(0).transpose(), Vector3d(1, 2, 0));
  expect_near(arm_tip.row(1).transpose(), Vector3d(10, 19, 30));  // (0, 2, 0) turned 180 degrees
  const BvhPositions fixed_tip = bvh.world_positions(3, *bvh.joints[3].end_site);
  expect_near(fixed_tip.row(0).transpose(), Vector3d(1.5, 6, 3.5));
  expect_near(fixed_tip.row(1).transpose(), Vector3d(2, 21.5, 33.5));
  EXPECT_THROW(bvh.world_positions(4, Vector3d::Zero()), InputError);
}

// ---------------------------------------------------------------- writing

TEST(BvhWrite, RoundTripsTheInlineExamplesExactly) {
  expect_round_trip(parse_bvh(kTiny, kSource));
  expect_round_trip(parse_bvh(with_frames(3,
                                          {kFrame1, kFrame2,
                                           "-0 1e-300 0.1 5e-324 "
                                           "123456789.123456789 -2.5e+17 0.3 1e22 "
                                           "-7.000001 1e-7 359.99999999999994 -180 0"},
                                          "0.008333"),
                              kSource));
}

TEST(BvhWrite, UsesTabsAndEndSiteBlocks) {
  const std::string text = written(parse_bvh(kTiny, kSource));
  EXPECT_EQ(text.substr(0, kHierarchy.size()), kHierarchy);
  EXPECT_NE(text.find("MOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0"), std::string::npos)
      << text;
}

TEST(BvhWrite, RoundTripsRandomDoublesBitForBit) {
  BvhFile bvh = parse_bvh(kTiny, kSource);
  std::mt19937_64 random(7);
  std::uniform_int_distribution<std::uint64_t> bits;
  bvh.frames.resize(50, kChannels);
  for (Eigen::Index i = 0; i < bvh.frames.size(); ++i) {
    double value;
    do {
      const std::uint64_t pattern = bits(random);
      std::memcpy(&value, &pattern, sizeof value);
    } while (!std::isfinite(value));
    bvh.frames.data()[i] = i % 2 ? value : value * 1e-300;  // also subnormals
  }
  bvh.frame_time = 1.0 / 120.0;
  bvh.joints[2].offset = Vector3d(1.0 / 3.0, -1e-310, 6.02214076e23);
  expect_round_trip(bvh);
}

void expect_write_error(const BvhFile& bvh, const std::string& what, const std::string& where) {
  try {
    written(bvh);
    FAIL() << "no error, expected: " << what;
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(what), std::string::npos) << error.what();
    EXPECT_EQ(error.where(), where) << error.what();
  }
}

TEST(BvhWrite, RefusesWhatTheReaderWouldNotRead) {
  const BvhFile good = parse_bvh(kTiny, kSource);
  BvhFile bvh = good;
  std::swap(bvh.joints[1], bvh.joints[3]);  // "fixed" (parent 2) before "slider"
  bvh.joints[1].parent = 2;
  expect_write_error(bvh, "depth-first", "joints[1]");
  bvh = good;
  bvh.joints[2].parent = -1;
  expect_write_error(bvh, "only root", "joints[2]");
  bvh = good;
  bvh.joints[1].name = "two\nlines";
  expect_write_error(bvh, "cannot be written", "joints[1]");
  bvh = good;
  bvh.joints[3].name = "arm";
  expect_write_error(bvh, "duplicate joint name", "joints[3]");
  bvh = good;
  bvh.joints[1].channels.push_back(BvhChannel::x_rotation);
  expect_write_error(bvh, "repeats channel Xrotation", "joints[1]");
  bvh = good;
  bvh.joints[3].channels.push_back(BvhChannel::x_position);
  expect_write_error(bvh, "columns", "frames");
  bvh = good;
  bvh.frames.resize(0, kChannels);
  expect_write_error(bvh, "at least one frame", "frames");
  bvh = good;
  bvh.frames(1, 3) = std::numeric_limits<double>::quiet_NaN();
  expect_write_error(bvh, "NaN", "frames");
  bvh = good;
  bvh.frame_time = 0;
  expect_write_error(bvh, "not positive", "frame_time");
}

// ---------------------------------------------------------------- errors

void expect_error(const std::string& text, const std::string& what, int line) {
  try {
    parse_bvh(text, kSource);
    FAIL() << "no error, expected: " << what << "\n" << text;
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(what), std::string::npos)
        << "message: " << error.what() << "\nexpected to contain: " << what;
    EXPECT_EQ(error.where(), std::string(kSource) + ":" + std::to_string(line)) << error.what();
  }
}

TEST(BvhErrors, EmptyFile) {
  expect_error("", "empty file", 1);
  expect_error(" \r\n\t\n", "empty file", 1);
}

TEST(BvhErrors, MissingHierarchy) {
  expect_error("\nROOT root\n{\n", "missing HIERARCHY: the file starts with 'ROOT root'", 2);
  expect_error("hierarchy\n", "missing HIERARCHY", 1);  // keywords are case-sensitive
}

TEST(BvhErrors, UnknownKeyword) {
  const std::string text = replaced(kTiny, "\t\tOFFSET 1 0 0", "\t\tOFSET 1 0 0");
  expect_error(text,
               "unknown keyword 'OFSET' in JOINT 'arm' (expected OFFSET, CHANNELS, JOINT, "
               "End Site or })",
               line_of(text, "OFSET"));
  const std::string end_site = replaced(kTiny, "\t\tEnd Site\n", "\t\tEnd Sight\n");
  expect_error(end_site, "unknown keyword 'End'", line_of(end_site, "End Sight"));
  expect_error(kHierarchy + "FRAMES\n",
               "unknown keyword 'FRAMES' after the ROOT block (expected MOTION)",
               count_lines(kHierarchy) + 1);
}

TEST(BvhErrors, UnknownChannel) {
  const std::string text = replaced(kTiny, "CHANNELS 3 Xrotation Zrotation Yrotation",
                                    "CHANNELS 3 Xrotation Zrot Yrotation");
  expect_error(text,
               "unknown channel 'Zrot' (expected Xposition, Yposition, Zposition, "
               "Xrotation, Yrotation or Zrotation)",
               line_of(text, "Zrot "));
}

TEST(BvhErrors, ChannelCountDoesNotMatchTheNames) {
  const std::string fewer =
      replaced(kTiny, "CHANNELS 3 Xrotation Zrotation Yrotation", "CHANNELS 3 Xrotation Zrotation");
  expect_error(fewer, "'CHANNELS 3' lists 2 channel names", line_of(fewer, "CHANNELS 3"));
  const std::string more = replaced(kTiny, "CHANNELS 4 Yposition", "CHANNELS 2 Yposition");
  expect_error(more, "'CHANNELS 2' lists 4 channel names", line_of(more, "CHANNELS 2"));
  const std::string bad = replaced(kTiny, "CHANNELS 4 Yposition", "CHANNELS four Yposition");
  expect_error(bad, "bad channel count 'four'", line_of(bad, "CHANNELS four"));
  const std::string repeated = replaced(kTiny, "CHANNELS 3 Xrotation Zrotation Yrotation",
                                        "CHANNELS 3 Xrotation Zrotation Xrotation");
  expect_error(repeated, "channel 'Xrotation' repeats", line_of(repeated, "CHANNELS 3 X"));
}

TEST(BvhErrors, UnbalancedBraces) {
  // The arm's block is not closed, so the hierarchy is still open at MOTION.
  const std::string unclosed =
      replaced(kHierarchy, "\t\t}\n\t}\n\tJOINT slider", "\t\t}\n\tJOINT slider");
  expect_error(unclosed + "MOTION\n",
               "unbalanced braces: ROOT 'root' opened at line 2 is not closed",
               count_lines(unclosed) + 1);
  expect_error(kHierarchy + "}\nMOTION\n", "unbalanced braces: '}' without an open '{'",
               count_lines(kHierarchy) + 1);
  const std::string extra_open = replaced(kTiny, "\t\tOFFSET 1 0 0\n", "\t\t{\n");
  expect_error(extra_open, "unbalanced braces: '{' without",
               line_of(extra_open, "\t\t{\n\t\tCHANNELS"));
  const std::string truncated = kHierarchy.substr(0, kHierarchy.find("\tJOINT slider"));
  expect_error(truncated,
               "unbalanced braces: ROOT 'root' opened at line 2 is not closed at the end",
               count_lines(truncated) + 1);
  const std::string no_brace = replaced(kTiny, "\tJOINT arm\n\t{\n", "\tJOINT arm\n");
  expect_error(no_brace, "expected '{' after the line 6", 7);
}

TEST(BvhErrors, MissingMotion) {
  expect_error(kHierarchy, "missing MOTION section", count_lines(kHierarchy) + 1);
  expect_error("HIERARCHY\n", "no ROOT", 2);
}

TEST(BvhErrors, MissingOrBadFrames) {
  const int motion = count_lines(kHierarchy) + 1;
  expect_error(kHierarchy + "MOTION\n", "missing 'Frames:'", motion + 1);
  expect_error(
      kHierarchy + "MOTION\nFrame Time: 0.1\n",
      "missing 'Frames:' after MOTION, found 'Frame Time: 0.1' (expected 'Frames: <count>')",
      motion + 1);
  const std::string bad = replaced(kTiny, "Frames: 2", "Frames: two");
  expect_error(bad,
               "bad frame count 'Frames: two' (expected 'Frames: <count>', a positive integer)",
               motion + 1);
  expect_error(replaced(kTiny, "Frames: 2", "Frames: -2"), "bad frame count", motion + 1);
  expect_error(replaced(kTiny, "Frames: 2", "Frames: 99999999999999"), "bad frame count",
               motion + 1);
}

TEST(BvhErrors, ZeroFrames) {
  expect_error(with_frames(0, {}), "zero frames", count_lines(kHierarchy) + 2);
}

TEST(BvhErrors, MissingOrBadFrameTime) {
  const int frame_time_line = count_lines(kHierarchy) + 3;
  expect_error(kHierarchy + "MOTION\nFrames: 1\n", "missing 'Frame Time:'", frame_time_line);
  expect_error(kHierarchy + "MOTION\nFrames: 1\nFrameTime: 0.1\n" + kFrame1,
               "missing 'Frame Time:' after 'Frames:', found 'FrameTime: 0.1'", frame_time_line);
  expect_error(with_frames(2, {kFrame1, kFrame2}, "fast"),
               "bad frame time 'Frame Time: fast' (expected 'Frame Time: <seconds>'",
               frame_time_line);
  expect_error(with_frames(2, {kFrame1, kFrame2}, "nan"), "bad frame time", frame_time_line);
}

TEST(BvhErrors, NonPositiveFrameTime) {
  const int frame_time_line = count_lines(kHierarchy) + 3;
  expect_error(with_frames(2, {kFrame1, kFrame2}, "-0.0333"),
               "frame time must be positive, found '-0.0333'", frame_time_line);
  expect_error(with_frames(2, {kFrame1, kFrame2}, "0"), "frame time must be positive",
               frame_time_line);
}

TEST(BvhErrors, FrameWithTheWrongNumberOfValues) {
  const std::string twelve = "1 2 3 4 5 6 7 8 9 10 11 12";
  // Too few values on frame 3, followed by a complete frame.
  expect_error(with_frames(4, {kFrame1, kFrame2, twelve, kFrame1}),
               "frame 3 of 4 has 12 values, expected 13", kFirstFrameLine + 2);
  // Too many.
  expect_error(with_frames(4, {kFrame1, kFrame2, kFrame1 + " 1 2", kFrame1}),
               "frame 3 of 4 has 15 values, expected 13", kFirstFrameLine + 2);
  // Too few on the last line.
  expect_error(with_frames(3, {kFrame1, kFrame2, twelve}),
               "frame 3 of 3 has 12 values, expected 13", kFirstFrameLine + 2);
}

TEST(BvhErrors, ValueThatIsNotANumber) {
  expect_error(with_frames(2, {kFrame1, "10 20 30 abc 0 0 0 90 0 7 0 0 0"}),
               "frame 2 of 2: value 'abc' is not a number", kFirstFrameLine + 1);
  expect_error(with_frames(2, {kFrame1, "10 20 30 1.5x 0 0 0 90 0 7 0 0 0"}),
               "value '1.5x' is not a number", kFirstFrameLine + 1);
  expect_error(with_frames(2, {kFrame1, "10 20 30 1,5 0 0 0 90 0 7 0 0 0"}),
               "value '1,5' is not a number", kFirstFrameLine + 1);
}

TEST(BvhErrors, NanOrInfValue) {
  for (const std::string value : {"nan", "-inf", "inf", "1e999", "NaN"})
    expect_error(with_frames(2, {kFrame1, "10 20 30 " + value + " 0 0 0 90 0 7 0 0 0"}),
                 "frame 2 of 2: value '" + value + "' is NaN or Inf", kFirstFrameLine + 1);
  const std::string offset = replaced(kTiny, "OFFSET 1 0 0", "OFFSET 1 inf 0");
  expect_error(offset, "bad OFFSET value 'inf'", line_of(offset, "OFFSET 1 inf"));
}

TEST(BvhErrors, FewerFramesThanDeclared) {
  const int frames_line = count_lines(kHierarchy) + 2;
  expect_error(with_frames(5, {kFrame1, kFrame2}),
               "fewer frames than declared: 'Frames: 5' but the file ends after 2 frames",
               frames_line);
  // A lying count must not make the reader allocate for it.
  expect_error(with_frames(2000000000, {kFrame1, kFrame2}), "ends after 2 frames", frames_line);
}

TEST(BvhErrors, MoreFramesThanDeclared) {
  expect_error(with_frames(1, {kFrame1, kFrame2}), "more frame values than 'Frames: 1' declares",
               kFirstFrameLine + 1);
}

TEST(BvhErrors, DuplicateJointNames) {
  const std::string text = replaced(kTiny, "JOINT fixed", "JOINT arm");
  expect_error(text, "duplicate joint name 'arm' (first at line 6)",
               line_of(text, "\t\tJOINT arm"));
}

TEST(BvhErrors, SecondRoot) {
  const std::string text = kHierarchy + "ROOT other\n{\n\tOFFSET 0 0 0\n}\nMOTION\n";
  expect_error(text, "second ROOT 'ROOT other'", count_lines(kHierarchy) + 1);
}

TEST(BvhErrors, OtherStructuralErrors) {
  const std::string no_offset = replaced(kTiny, "\t\t\tOFFSET 0 0 3\n", "");
  expect_error(no_offset, "JOINT 'fixed' (line 19) has no OFFSET",
               line_of(no_offset, "\t\t\tEnd Site") + 4);
  const std::string short_offset = replaced(kTiny, "OFFSET 1 0 0", "OFFSET 1 0");
  expect_error(short_offset, "OFFSET needs three numbers, found 2",
               line_of(short_offset, "OFFSET 1 0\n"));
  const std::string two_end_sites = replaced(
      kTiny, "\t\tEnd Site\n", "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 0 0\n\t\t}\n\t\tEnd Site\n");
  expect_error(two_end_sites, "second End Site in JOINT 'arm'", 14);
  const std::string control = replaced(kTiny, "JOINT slider",
                                       "JOINT sli\x01"
                                       "der");
  expect_error(control,
               "bad joint name 'sli\x01"
               "der'",
               line_of(control, "JOINT sli"));
  const std::string nameless = replaced(kTiny, "JOINT slider", "JOINT");
  expect_error(nameless, "JOINT without a name", line_of(nameless, "JOINT\n"));
  expect_error("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 1\n\n",
               "no channels", 6);
}

// ---------------------------------------------------------------- the real data

std::map<std::string, int> frame_counts_from_labels(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  EXPECT_TRUE(in) << csv;
  std::string line;
  std::getline(in, line);
  const auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream stream(text);
    for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
    return fields;
  };
  const std::vector<std::string> header = split(line);
  const auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const size_t file_column = column("file"), frames_column = column("frames");
  EXPECT_LT(frames_column, header.size()) << csv;
  std::map<std::string, int> counts;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() > std::max(file_column, frames_column))
      counts[fields[file_column]] = std::stoi(fields[frames_column]);
  }
  return counts;
}

std::vector<std::filesystem::path> bvh_files_in(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.is_regular_file() && entry.path().extension() == ".bvh")
      paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  return paths;
}

bool is_rotation_channel(BvhChannel channel) {
  return channel == BvhChannel::x_rotation || channel == BvhChannel::y_rotation ||
         channel == BvhChannel::z_rotation;
}

struct DataSet {
  std::string folder;
  std::vector<std::string> joint_names;
  std::vector<int> parents;
  std::vector<BvhChannel> root_channels, other_channels;
  double fps;
};

struct Checked {
  std::vector<BvhFile> files;
  double read_seconds = 0;
  int total_frames = 0;
  std::set<std::string> moving;  // joints whose position channels change over a clip
};

// Reads every file, checks it against the data set's description and labels.csv, writes it
// back and reads it again, and checks the bone lengths from forward kinematics. Bones whose
// child has position channels that change over the clip (by more than 1e-6 file units:
// Bandai-Namco's constant channels carry noise of about 1e-11) carry the root motion; their
// names are collected instead of checked.
Checked check_data_set(const DataSet& set) {
  Checked checked;
  const std::filesystem::path folder =
      std::filesystem::path(svr::test::shared_data_dir()) / set.folder;
  const std::map<std::string, int> labelled = frame_counts_from_labels(folder / "labels.csv");
  const std::vector<std::filesystem::path> paths = bvh_files_in(folder);
  EXPECT_EQ(paths.size(), labelled.size());

  const auto start = std::chrono::steady_clock::now();
  checked.files.reserve(paths.size());
  for (const auto& path : paths) checked.files.push_back(read_bvh_file(path.string()));
  checked.read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  for (size_t i = 0; i < checked.files.size(); ++i) {
    const BvhFile& bvh = checked.files[i];
    const std::string name = paths[i].filename().string();
    SCOPED_TRACE(name);
    checked.total_frames += bvh.num_frames();
    EXPECT_EQ(bvh.num_joints(), static_cast<int>(set.joint_names.size()));
    if (bvh.num_joints() != static_cast<int>(set.joint_names.size())) continue;
    for (int j = 0; j < bvh.num_joints(); ++j) {
      EXPECT_EQ(bvh.joints[j].name, set.joint_names[j]);
      EXPECT_EQ(bvh.joints[j].channels, j == 0 ? set.root_channels : set.other_channels);
    }
    EXPECT_EQ(bvh.parents(), set.parents);
    EXPECT_TRUE(labelled.count(name)) << "not in labels.csv";
    if (labelled.count(name)) {
      EXPECT_EQ(bvh.num_frames(), labelled.at(name));
    }
    EXPECT_NEAR(bvh.frame_time, 1.0 / set.fps, 1e-6);

    const BvhFile back = parse_bvh(written(bvh), name);
    EXPECT_TRUE(bit_identical(back, bvh)) << "write and read back differ";

    const BvhPositions world = bvh.world_positions();
    int column = 0;
    for (int j = 0; j < bvh.num_joints(); ++j) {
      const BvhJoint& joint = bvh.joints[j];
      bool translation_moves = false;
      for (size_t c = 0; c < joint.channels.size(); ++c, ++column)
        if (!is_rotation_channel(joint.channels[c]))
          translation_moves |=
              (bvh.frames.col(column).array() - bvh.frames(0, column)).abs().maxCoeff() > 1e-6;
      if (joint.parent < 0) continue;
      if (translation_moves) {
        checked.moving.insert(joint.name);
        continue;
      }
      // Position channels replace the offset, so the bone is as long as the channels say
      // (the offset itself when there are none), and stays so over the clip.
      JointTransforms local;
      bvh.local_transforms(0, local);
      const double expected = local.translations[j].norm();
      double worst = 0;
      for (int t = 0; t < bvh.num_frames(); ++t) {
        const double length = (position(world, t, j) - position(world, t, joint.parent)).norm();
        worst = std::max(worst, std::abs(length - expected));
      }
      EXPECT_LE(worst, 1e-6 * std::max(expected, 1.0)) << "bone to " << joint.name;
      EXPECT_NEAR(expected, joint.offset.norm(), 1e-4 * std::max(joint.offset.norm(), 1.0))
          << "position channels of " << joint.name << " differ from its OFFSET";
    }
  }
  return checked;
}

TEST(BvhRealData, EveryXiaFile) {
  if (svr::test::shared_data_dir().empty())
    GTEST_SKIP()
        << "../shared/data not found (set STYLEVR_DATA): skipping the real-data BVH checks";
  using C = BvhChannel;
  const DataSet xia{
      "mocap_xia",
      {"Hips",         "LHipJoint",      "LeftUpLeg",      "LeftLeg",         "LeftFoot",
       "LeftToeBase",  "RHipJoint",      "RightUpLeg",     "RightLeg",        "RightFoot",
       "RightToeBase", "LowerBack",      "Spine",          "Spine1",          "Neck",
       "Neck1",        "Head",           "LeftShoulder",   "LeftArm",         "LeftForeArm",
       "LeftHand",     "LeftFingerBase", "LeftHandIndex1", "LThumb",          "RightShoulder",
       "RightArm",     "RightForeArm",   "RightHand",      "RightFingerBase", "RightHandIndex1",
       "RThumb"},
      {-1, 0,  1,  2,  3,  4,  0,  6,  7,  8,  9,  0,  11, 12, 13, 14,
       15, 13, 17, 18, 19, 20, 21, 20, 13, 24, 25, 26, 27, 28, 27},
      {C::x_position, C::y_position, C::z_position, C::z_rotation, C::y_rotation, C::x_rotation},
      {C::z_rotation, C::y_rotation, C::x_rotation},
      120.0};
  const Checked checked = check_data_set(xia);
  EXPECT_EQ(checked.files.size(), 572u);
  EXPECT_TRUE(checked.moving.empty());  // only the root moves, and it has no bone
  EXPECT_EQ(checked.total_frames, 79829);
  std::cout << "[ timing   ] read " << checked.files.size() << " Xia BVH files ("
            << checked.total_frames << " frames) in " << checked.read_seconds
            << " s, single thread\n";
  RecordProperty("xia_read_seconds", std::to_string(checked.read_seconds));

  // One skeleton: every clip has the hierarchy of the reference rest pose.
  const std::filesystem::path folder =
      std::filesystem::path(svr::test::shared_data_dir()) / xia.folder;
  const BvhFile rest = read_bvh_file((folder / "reference" / "rest.bvh").string());
  EXPECT_EQ(rest.num_frames(), 1);
  expect_round_trip(rest);
  for (const BvhFile& bvh : checked.files) EXPECT_TRUE(bvh.joints == rest.joints);
}

TEST(BvhRealData, EveryBandaiNamcoFile) {
  if (svr::test::shared_data_dir().empty())
    GTEST_SKIP()
        << "../shared/data not found (set STYLEVR_DATA): skipping the real-data BVH checks";
  using C = BvhChannel;
  const std::vector<BvhChannel> six{C::x_position, C::y_position, C::z_position,
                                    C::z_rotation, C::x_rotation, C::y_rotation};
  const DataSet bandai{
      "bandai_namco_motiondataset_1",
      {"joint_Root", "Hips",       "Spine",      "Chest",      "Neck",       "Head",
       "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",     "Shoulder_R", "UpperArm_R",
       "LowerArm_R", "Hand_R",     "UpperLeg_L", "LowerLeg_L", "Foot_L",     "Toes_L",
       "UpperLeg_R", "LowerLeg_R", "Foot_R",     "Toes_R"},
      {-1, 0, 1, 2, 3, 4, 3, 6, 7, 8, 3, 10, 11, 12, 1, 14, 15, 16, 1, 18, 19, 20},
      six,
      six,
      30.0};
  const Checked checked = check_data_set(bandai);
  EXPECT_EQ(checked.files.size(), 105u);
  EXPECT_EQ(checked.moving, std::set<std::string>{"Hips"});
  EXPECT_EQ(checked.total_frames, 18184);
  std::cout << "[ timing   ] read " << checked.files.size() << " Bandai-Namco BVH files ("
            << checked.total_frames << " frames) in " << checked.read_seconds << " s\n";

  // The Hips position channels replace its OFFSET (y about 94 cm): added to it, the hips
  // would float about 1.8 m up.
  for (const BvhFile& bvh : checked.files) {
    const BvhPositions hips = bvh.world_positions(1, Vector3d::Zero());
    EXPECT_GT(hips.col(1).minCoeff(), 50);
    EXPECT_LT(hips.col(1).maxCoeff(), 130);
  }
}

}  // namespace
}  // namespace svr
