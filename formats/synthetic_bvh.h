// Synthetic motion capture made by our own code: a procedural walk or run on a CMU-named
// 31-joint skeleton (the hierarchy of the Xia / Aberman data, with proportions of our own),
// so that the BVH, import and dataset paths are covered on a fresh clone without
// ../shared/data. The gait is simple (sinusoidal hips, knees and arms) but real enough for
// the checks that matter there: bone lengths, floor, contacts, trajectory. The legs swing
// just enough for the stride, so that a stance foot stands still as it passes under the
// hips, as a planted foot does.
#pragma once

#include <string>

#include "formats/bvh.h"

namespace svr {

struct SyntheticGait {
  int num_frames = 240;
  double fps = 120.0;
  double cycles_per_second = 0.9;  // full gait cycles (two steps)
  double stride = 1.3;             // metres per cycle
  double turn_degrees_per_second = 0.0;
  double knee_bend_degrees = 40.0;
  double arm_swing_degrees = 20.0;
  double spine_lean_degrees = 0.0;  // forward lean, a "style"
};

// A BVH in CMU units (1 unit = 0.0254 / 0.45 m) at gait.fps.
BvhFile synthetic_gait(const SyntheticGait& gait);

// Writes a small labelled data set into `folder` (created if absent): for the styles
// neutral, old and proud, walk (content 01) and run (content 13) clips, three takes each,
// named as in the Xia data (<style>_<CC>_<take>.bvh). Returns the number of files.
int write_synthetic_dataset(const std::string& folder);

}  // namespace svr
