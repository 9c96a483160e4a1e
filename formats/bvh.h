// BVH (Biovision Hierarchy) motion files: reader and writer.
//
// Supported subset. One statement per line in the HIERARCHY section: `HIERARCHY`,
// `ROOT name`, `JOINT name`, `End Site`, `{`, `}` (a `{` may also end the ROOT / JOINT /
// End Site line), `OFFSET x y z`, `CHANNELS n name...`; then `MOTION`, `Frames: n`,
// `Frame Time: seconds` and the frame values. Keywords are case-sensitive; spaces, tabs and
// CRLF line endings (and a UTF-8 byte order mark) are accepted. Exactly one ROOT; any depth; per
// joint 0 to 6 channels, each of Xposition Yposition Zposition Xrotation Yrotation Zrotation at
// most once, in any order; at most one End Site per joint. A joint name is the rest of its line (it
// may contain spaces). Frame values may be split over any whitespace, one frame per line being the
// norm; a frame may wrap over several lines only when its lines hold exactly the channel count
// together. There must be exactly the number of frames that `Frames:` declares, at least one, and
// every value must be a finite number.
//
// Units are the file's: offsets and position channels in file units (CMU units, cm, ...),
// rotation channels in degrees, frame time in seconds. Nothing is converted here.
//
// Channel convention. The rotation of a joint is the product of its rotation channels in
// the order written, for column vectors: `Zrotation Yrotation Xrotation` means
// R = Rz * Ry * Rx. The translation of a joint from its parent is its OFFSET, except that
// position channels REPLACE the matching offset components (they are not added to them):
// a joint with `Xposition Yposition Zposition` is translated by exactly those values, and
// one with only `Yposition` takes x and z from its offset.
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kinematics/forward_kinematics.h"

namespace svr {

enum class BvhChannel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

// "Xposition", ..., "Zrotation".
const char* bvh_channel_name(BvhChannel channel);

struct BvhJoint {
  std::string name;
  int parent = -1;                                   // index into BvhFile::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units
  std::vector<BvhChannel> channels;                  // in file order
  std::optional<Eigen::Vector3d> end_site;           // offset of the joint's End Site, file units

  bool operator==(const BvhJoint&) const = default;
};

using BvhFrames = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Row t holds the positions of frame t, (x, y, z) per joint or point, file units.
using BvhPositions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct BvhFile {
  std::vector<BvhJoint> joints;  // file order: depth first, parents before children
  double frame_time = 0;         // seconds
  BvhFrames frames;              // frames x channels, file units and degrees

  int num_joints() const { return static_cast<int>(joints.size()); }
  int num_frames() const { return static_cast<int>(frames.rows()); }
  int num_channels() const;                       // summed over the joints
  int find(const std::string& joint_name) const;  // -1 if absent
  std::vector<int> parents() const;

  // Local transforms (to the parent) of every joint at one frame, by the channel
  // convention above; translations in file units.
  void local_transforms(int frame, JointTransforms& out) const;
  // World positions of every joint: frames x (joints * 3), file units.
  BvhPositions world_positions() const;
  // World positions of a point fixed in a joint's frame (an End Site, a tool point):
  // frames x 3, file units.
  BvhPositions world_positions(int joint, const Eigen::Vector3d& point_in_joint) const;

  // Exact equality: structure, names and every number (so -0 == 0, as for doubles).
  friend bool operator==(const BvhFile& a, const BvhFile& b);
};

// A failure in the text throws InputError with where = "source_name:line"; a file that
// cannot be opened or read, with where = its path.
BvhFile parse_bvh(std::string_view text, const std::string& source_name);
BvhFile read_bvh(std::istream& in, const std::string& source_name);
BvhFile read_bvh_file(const std::string& path);

// Writes the structure back with tab indentation and every number in the shortest form
// that reads back to the same double, so that parse_bvh(write_bvh(x)) == x bit for bit.
// Throws InputError (where = "joints[j]", "frames" or "frame_time") for a BvhFile that the reader
// would not accept: parents not in depth-first order, several roots, a bad or repeated name, a
// channel count that does not match the frame width, no frames, a value that is not finite, or a
// frame time that is not positive.
void write_bvh(std::ostream& out, const BvhFile& bvh);
void write_bvh_file(const std::string& path, const BvhFile& bvh);

}  // namespace svr
