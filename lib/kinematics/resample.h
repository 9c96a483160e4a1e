// Changing the frame rate of per-frame values (joint positions, not angles).
#pragma once

#include "kinematics/root_frame.h"

namespace svr {

// Frames of a clip of num_frames at from_fps, resampled to to_fps: the count of frames at
// times 0, 1/to_fps, ... that lie within the clip.
Eigen::Index resampled_frame_count(Eigen::Index num_frames, double from_fps, double to_fps);

// When from_fps is an integer multiple of to_fps (within 0.1%, for rounded BVH frame
// times), keeps every k-th frame from the first (as the paper does for 120 -> 30 fps);
// otherwise interpolates linearly between the two nearest frames. Positions only: angles
// must not be interpolated this way.
Poses resample(const Poses& values, double from_fps, double to_fps);

}  // namespace svr
