#include "kinematics/augment.h"

#include "core/conventions.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace sk = skeleton21;

namespace {

Poses mirror_joints(const Poses& poses) {
  Poses mirrored(poses.rows(), poses.cols());
  for (int j = 0; j < sk::kNumJoints; ++j) {
    mirrored.middleCols<3>(3 * sk::kMirror[j]) = poses.middleCols<3>(3 * j);
    mirrored.col(3 * sk::kMirror[j]) *= -1.0;
  }
  return mirrored;
}

}  // namespace

Clip mirror(const Clip& clip) {
  Clip out = clip;
  out.world = mirror_joints(clip.world);
  out.local = mirror_joints(clip.local);
  out.root.col(0) *= -1.0;
  out.root.col(2) = -clip.root.col(2);
  for (Eigen::Index t = 0; t < out.root.rows(); ++t) out.root(t, 2) = wrap_angle(out.root(t, 2));
  out.displacements.col(0) *= -1.0;
  out.displacements.col(2) *= -1.0;
  for (Eigen::Index t = 0; t < out.displacements.rows(); ++t)
    out.displacements(t, 2) = wrap_angle(out.displacements(t, 2));
  // kFootJoints is (left ankle, left toe, right ankle, right toe): swap the halves.
  out.contacts.leftCols(2) = clip.contacts.rightCols(2);
  out.contacts.rightCols(2) = clip.contacts.leftCols(2);
  return out;
}

Clip reverse_time(const Clip& clip, const ClipOptions& options) {
  Clip out = make_clip(clip.world.colwise().reverse(), clip.fps, options);
  out.contacts = clip.contacts.colwise().reverse();
  out.name = clip.name;
  out.style = clip.style;
  out.content = clip.content;
  return out;
}

}  // namespace svr
