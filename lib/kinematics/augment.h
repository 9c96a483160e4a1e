// Data augmentation: left/right mirroring and time reversal of a clip.
#pragma once

#include "kinematics/clip.h"

namespace svr {

// Mirror across the root's sagittal plane: negates x of every joint (world and local),
// swaps left and right joints and foot contacts, negates the root's x and yaw, dx and dyaw.
// Equal to make_clip() of the mirrored world positions; mirror(mirror(c)) == c.
Clip mirror(const Clip& clip);

// The clip played backwards. The root, local poses and displacements are recomputed from
// the reversed world positions (negating d_t is only approximately right: d_t is taken in
// the previous frame's axes). The character keeps its facing and walks backwards.
Clip reverse_time(const Clip& clip, const ClipOptions& options = {});

}  // namespace svr
