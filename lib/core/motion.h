// The in-memory motion: what the motion stream (formats/motion_stream.h) carries between
// tools. Every field is optional: a field is absent when its matrix has no rows (or its
// std::optional is empty), the frame rate when it is 0. Units and axes: core/conventions.h.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace svr {

// Per-frame arrays are row-major: row t is frame t, so that (frames, joints, 3) in the
// stream is this matrix's memory as it is.
using FrameMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using FrameFlags = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A joint tree in topological order: parents[j] < j, the root (parents = -1) first.
struct Skeleton {
  std::vector<std::string> joint_names;
  std::vector<int> parents;
  // Rest offset of each joint from its parent, metres (the root's is its rest position).
  std::vector<Eigen::Vector3d> offsets;

  int num_joints() const { return static_cast<int>(joint_names.size()); }
  // Index of the named joint, or -1.
  int find(const std::string& name) const;
  // Throws InputError when sizes differ, a parent is not before its child, or a name
  // repeats.
  void validate() const;
};

// A per-frame label (style or content) given by name: names[index[t]] is frame t's label.
struct LabelTrack {
  std::vector<std::string> names;
  std::vector<int> index;

  static LabelTrack constant(const std::string& name, int num_frames);
};

// Foot contacts: flags(t, k) = 1 when joints[k] touches the floor at frame t.
struct Contacts {
  std::vector<std::string> joints;
  FrameFlags flags;
};

struct Motion {
  double fps = 0.0;                 // frames per second; 0 = not known
  std::optional<Skeleton> skeleton;
  FrameMatrix positions;            // frames x (joints*3): world joint positions, metres
  FrameMatrix root;                 // frames x 3: root (x, z) on the floor, heading yaw
  FrameMatrix displacements;        // frames x 3: d_t = (dx, dz, dyaw)
  std::optional<LabelTrack> style;
  std::optional<LabelTrack> content;
  std::optional<Contacts> contacts;
  FrameMatrix rotations;            // frames x (joints*4): local rotations, (x, y, z, w)
  FrameMatrix root_translation;     // frames x 3: root joint translation, metres
  nlohmann::ordered_json metadata = nlohmann::ordered_json::object();  // carried through

  // The frame count shared by every per-frame field present (0 when none is).
  int num_frames() const;
  int num_joints() const;  // from the skeleton, else from positions; 0 when unknown
  // Throws InputError naming the field whose frame count, width or values (NaN, Inf,
  // label index out of range) do not fit.
  void validate() const;
};

}  // namespace svr
