// Data augmentation: left/right mirroring and time reversal of a clip, and clips of one
// style and content joined into a longer one.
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

// b played on from a: cut at the frames i of a and j of b whose neighbourhoods of
// 2 * blend + 1 frames match best (root-local poses, and displacements weighted 100),
// with i among a's last `search` frames and j among b's first `search`; the root-local
// poses and displacements crossfaded linearly over those 2 * blend + 1 frames; b's path
// continued from a's root; the representation recomputed from the joined world positions
// (make_clip). Keeps a's name and labels. Throws InputError when a or b has fewer than
// 2 * blend + 2 frames.
Clip stitch(const Clip& a, const Clip& b, int blend, int search, const ClipOptions& options = {});

}  // namespace svr
