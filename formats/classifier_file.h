// The classifier file: the style and content classifiers of the evaluation
// (model/classifier.h) as a numpy archive (NPZ), version 1. Self-describing; np.load reads it.
//   format "stylevr-classifiers" (str), version (int32)
//   targets (str, K): the labels the classifiers recognise, in file order ("style", "content")
//   for each target T:
//     T/labels (str, C): label names, in the index order of the outputs
//     T/window, T/stride (int32): frames per window and between window starts, at 30 fps
//     T/root_rates (int32, 1 when absent): 0 when the features leave the root's rates out
//     T/feature_mean, T/feature_std (float32, F = 258): the feature standardisation
//     T/hidden_weight (float32, F x H), T/hidden_bias (float32, 1 x H)
//     T/output_weight (float32, H x C), T/output_bias (float32, 1 x C)
//     T/training (str): JSON of the training options, data and accuracies
// Loading checks every array's presence and shape and says which one is wrong.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "model/classifier.h"

namespace svr::classifier_file {

inline constexpr int kVersion = 1;
inline constexpr std::string_view kFormatName = "stylevr-classifiers";

// Throws InputError when two classifiers have the same target.
std::string encode(const std::vector<Classifier>& classifiers);
std::vector<Classifier> decode(std::string_view bytes, const std::string& where);

// The classifier of `target` among them, or nullptr.
const Classifier* find(const std::vector<Classifier>& classifiers, const std::string& target);

}  // namespace svr::classifier_file
