// Shared data of the model tests: a dataset of one random clip.
#pragma once

#include "kinematics/dataset.h"

namespace svr::test {

// One clip of random poses and displacements (scaled by `spread`), one window over all of
// it, statistics 0 and 1.
inline Dataset random_clip(int frames, double spread = 1.0) {
  Dataset dataset;
  dataset.fps = 30;
  dataset.style_names = {"neutral"};
  dataset.content_names = {"walk"};
  dataset.clips.push_back({.name = "clip", .num_frames = frames});
  dataset.poses = spread * Poses::Random(frames, 63);
  dataset.displacements = spread * Poses::Random(frames, 3);
  dataset.windows.push_back({.clip = 0, .start = 0, .length = frames});
  dataset.mean = Eigen::VectorXd::Zero(kNumChannels);
  dataset.std = Eigen::VectorXd::Ones(kNumChannels);
  return dataset;
}

}  // namespace svr::test
