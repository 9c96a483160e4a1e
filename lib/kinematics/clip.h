// A motion clip in the paper's representation: what the model trains on and generates.
#pragma once

#include <string>

#include "core/motion.h"
#include "kinematics/contacts.h"
#include "kinematics/root_frame.h"

namespace svr {

struct Clip {
  std::string name;
  std::string style;
  std::string content;
  double fps = 0.0;
  Poses world;          // frames x 63: world positions, floor at y = 0
  Poses root;           // frames x 3: (x, z, yaw)
  Poses local;          // frames x 63: root-local pose
  Poses displacements;  // frames x 3: d_t
  FrameFlags contacts;  // frames x 4, for skeleton21::kFootJoints

  Eigen::Index num_frames() const { return world.rows(); }
};

struct ClipOptions {
  RootFrameOptions root;
  ContactOptions contacts;
};

// Builds the representation from world positions whose floor is already at y = 0.
Clip make_clip(Poses world, double fps, const ClipOptions& options = {});

// The clip as a motion stream: skeleton (21 joints, offsets from the first frame's bone
// vectors), positions, root, displacements, labels, contacts.
Motion to_motion(const Clip& clip);

}  // namespace svr
