#include "kinematics/augment.h"

#include <algorithm>
#include <limits>

#include "core/conventions.h"
#include "core/error.h"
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

Clip stitch(const Clip& a, const Clip& b, int blend, int search, const ClipOptions& options) {
  const int na = static_cast<int>(a.num_frames()), nb = static_cast<int>(b.num_frames());
  if (blend < 0 || na < 2 * blend + 2 || nb < 2 * blend + 2)
    throw InputError("clips to stitch need " + std::to_string(2 * blend + 2) + " frames or more ('" + a.name +
                     "' has " + std::to_string(na) + ", '" + b.name + "' " + std::to_string(nb) + ")");
  constexpr double kDisplacementWeight = 100.0;
  int best_i = na - 1 - blend, best_j = blend;
  double best = std::numeric_limits<double>::infinity();
  const int first_i = std::max(blend, std::min(na - search, na - 1 - blend));
  const int last_j = std::min(nb - 1 - blend, std::max(search - 1, blend));
  for (int i = first_i; i <= na - 1 - blend; ++i)
    for (int j = blend; j <= last_j; ++j) {
      double cost = 0.0;
      for (int m = -blend; m <= blend; ++m)
        cost += (a.local.row(i + m) - b.local.row(j + m)).squaredNorm() +
                kDisplacementWeight * (a.displacements.row(i + m) - b.displacements.row(j + m)).squaredNorm();
      if (cost < best) best = cost, best_i = i, best_j = j;
    }
  // Frames of a before the blend, the blend, then b after it.
  const int before = best_i - blend, after = nb - (best_j + blend + 1), frames = before + 2 * blend + 1 + after;
  Poses local(frames, a.local.cols()), displacements(frames, 3);
  local.topRows(before) = a.local.topRows(before);
  displacements.topRows(before) = a.displacements.topRows(before);
  for (int m = -blend; m <= blend; ++m) {
    const double w = static_cast<double>(m + blend + 1) / (2 * blend + 2);
    local.row(best_i + m) = (1.0 - w) * a.local.row(best_i + m) + w * b.local.row(best_j + m);
    displacements.row(best_i + m) = (1.0 - w) * a.displacements.row(best_i + m) + w * b.displacements.row(best_j + m);
  }
  local.bottomRows(after) = b.local.bottomRows(after);
  displacements.bottomRows(after) = b.displacements.bottomRows(after);
  const Poses root = root_from_displacements(displacements, a.root.row(0).transpose());
  Clip out = make_clip(to_world_poses(local, root), a.fps, options);
  out.name = a.name;
  out.style = a.style;
  out.content = a.content;
  return out;
}

}  // namespace svr
