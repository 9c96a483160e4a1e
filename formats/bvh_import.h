// From a BVH file to a clip of the paper's representation (kinematics/clip.h):
// forward kinematics of the whole source hierarchy, the 21 joints picked through a joint
// map, converted to metres, resampled to the model's frame rate, the floor moved to y = 0.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "formats/bvh.h"
#include "formats/joint_map.h"
#include "kinematics/clip.h"
#include "kinematics/dataset.h"

namespace svr {

struct ImportOptions {
  const JointMap* joint_map = nullptr;  // nullptr: detect a built-in map from joint names
  double metres_per_unit = 0.0;         // 0: the joint map's unit
  double fps = 30.0;                    // output frame rate
  std::string style;                    // labels; empty: from the file name
  std::string content;
  ClipOptions clip;
};

struct FileLabels {
  std::string style;
  std::string content;
};

// Labels from a file name (directory and extension ignored):
//   Xia / Aberman   <style>_<CC>_<take>.bvh, style one of the 8 Xia styles, CC 01..28 the
//                   content index (01-12 walk, 13-15 run, 16-17 jump, 18-21 punch,
//                   22-23 kick, 24-28 trans)
//   Bandai-Namco    dataset-1_<content>_<style>_<take>.bvh
// std::nullopt when the name follows neither rule.
std::optional<FileLabels> labels_from_file_name(std::string_view path);

// World positions of the 21 joints at the file's own frame rate, in metres.
Poses world_positions21(const BvhFile& bvh, const JointMap& map, double metres_per_unit);

// The whole import; `path` is used for the labels and in error places.
Clip import_bvh(const BvhFile& bvh, const std::string& path, const ImportOptions& options);

// Every *.bvh file of a folder (sorted by name), imported and split into train and test:
// by `test_list` (a file of file names, one a line) when given, else by the folder's
// aberman_test_files.txt when it has one (the official Xia split), else by a seeded
// per-style fraction (DatasetOptions::test_fraction, seed). `split` says which was used.
std::vector<LabelledClip> import_folder(const std::string& folder, const ImportOptions& options,
                                        const std::string& test_list,
                                        const DatasetOptions& dataset_options, std::string& split);

}  // namespace svr
