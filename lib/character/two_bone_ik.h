// Two-bone inverse kinematics on positions (a hip, knee and ankle; a shoulder, elbow and
// wrist): exact, keeps both bone lengths and the plane the limb bends in.
#pragma once

#include <Eigen/Core>

namespace svr {

// The middle joint's new position for the end to reach `target`, with the root fixed.
// Bone lengths are the current |middle - root| and |end - middle|. The middle joint bends
// toward `bend` across the root-target line (a direction; its part along the line does not
// count), by default its current offset from that line: it stays in the plane through
// root, target and its current position, on the same side. A target out of reach (farther
// than the two bones, or nearer than their difference) is reached as near as the bones
// allow, along the same line; `reached` says whether it was reached.
Eigen::Vector3d two_bone_ik(const Eigen::Vector3d& root, const Eigen::Vector3d& middle,
                            const Eigen::Vector3d& end, const Eigen::Vector3d& target,
                            bool* reached = nullptr, const Eigen::Vector3d* bend = nullptr);

}  // namespace svr
