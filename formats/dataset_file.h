// The training dataset file (kinematics/dataset.h) as a numpy archive (NPZ), version 1:
//   format "stylevr-dataset" (str), version (int32), fps (float64)
//   style_names, content_names (str)
//   clip_names (str, C), clip_style, clip_content, clip_first_frame, clip_frames (int32, C),
//   clip_test, clip_augmentation (uint8, C: a bit set, 1 mirrored, 2 reversed, 4 stitched)
//   poses (float32, N x 21 x 3, root-local), displacements (float32, N x 3),
//   contacts (uint8, N x 4: left ankle, left toe, right ankle, right toe)
//   windows (int32, W x 3: clip, start, length)
//   mean, std (float32, 66: pose channels then dx, dz, dyaw), constant_channels (int32)
//   options (str, JSON of DatasetOptions and dropped_frames), dropped_clips (str),
//   summary (str)
#pragma once

#include <string>
#include <string_view>

#include "kinematics/dataset.h"

namespace svr::dataset_file {

inline constexpr int kVersion = 1;
inline constexpr std::string_view kFormatName = "stylevr-dataset";

std::string encode(const Dataset& dataset);
Dataset decode(std::string_view bytes, const std::string& where);

}  // namespace svr::dataset_file
