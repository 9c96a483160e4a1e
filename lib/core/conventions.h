// The conventions every tool and file of the toolkit keeps. They are written here once;
// everything else refers to this header.
//
// Units   lengths in metres, angles in radians, time in seconds (frame rates in frames/s).
//         Source files in other units (BVH in CMU units or centimetres, degrees) are
//         converted once, on import.
// Axes    right-handed, y up, the floor is the plane y = 0. A character at heading 0 faces
//         +z; its left is +x.
// Yaw     heading yaw is a rotation about +y, counter-clockwise seen from above (from +y):
//         R_y(yaw) maps +z to (sin yaw, 0, cos yaw), so the facing direction of heading
//         yaw is (sin yaw, 0, cos yaw) and yaw = atan2(facing.x, facing.z). Yaw values are
//         kept in (-pi, pi]; yaw changes (dyaw) are wrapped into the same range.
// Root    the root frame sits on the floor under the hips: its origin is the (smoothed)
//         projection of the hips onto the floor, its z axis the (smoothed) facing.
// Displacement d_t = (dx, dz, dyaw): the root's translation from frame t-1 to frame t,
//         expressed in the axes of the root frame of t-1, and its heading change
//         yaw_t - yaw_{t-1}. d_0 = (0, 0, 0): the first frame has no predecessor.
// Local pose  joint positions in the root frame of their own frame: x and z rotated by
//         -yaw about the root origin, y kept (height above the floor).
// Frame rate  the model and its tools work at kModelFps; importers resample to it.
#pragma once

namespace svr {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kModelFps = 30.0;

// Wraps an angle into (-pi, pi].
double wrap_angle(double radians);

}  // namespace svr
