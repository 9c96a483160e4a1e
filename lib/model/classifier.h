// Motion classifiers: which style (or content) a clip shows, judged by a small model of the
// toolkit's own, trained on real clips. The evaluation (evaluation/benchmark.h) asks them
// how often generated or restyled motion is recognised as the style and content it was made
// for: the automatic stand-in for the paper's user study. Stored by formats/classifier_file.h.
//
// Features of a window of n >= 3 frames of one clip, kClassifierFeatures values: for each of
// the 63 root-local pose values (kinematics/root_frame.h, metres), the 63 pose velocities
// (consecutive frames' difference times fps, m/s) and the 3 root rates (dx, dz in m/s, dyaw
// in rad/s), their mean and their standard deviation over the window (velocities and rates
// over its n - 1 frame pairs). Pooling over time makes the features independent of the
// phase of the step cycle; the model never sees a clip's absolute position or heading.
// Without the root rates (root_rates false), their 6 features are 0: the classifier then
// judges the body alone. In generated motion the root's rates are the control's, not the
// model's (flow-sample follows the designed path), so such a classifier cannot take a
// run for a run, or an old walk for an old one, by its speed alone.
//
// Model: the features standardised (training windows' mean and standard deviation), one
// hidden layer of ReLU units, a softmax over the labels. A clip's label is the arg-max of its
// windows' mean log-probability.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinematics/dataset.h"
#include "model/autodiff.h"

namespace svr {

inline constexpr int kClassifierFeatures = 2 * (63 + 63 + 3);

// One row of features per window: windows of `window` frames every `stride` frames, plus
// one ending at the clip's last frame so that every frame is seen; a clip of fewer than
// `window` frames (at least 3) gives one window of its own length. local: frames x 63,
// displacements: frames x 3 (d_t, core/conventions.h). Throws InputError on fewer than 3
// frames or mismatched rows.
ad::Matrix window_features(const Poses& local, const Poses& displacements, double fps, int window, int stride,
                           bool root_rates = true);

struct Classifier {
  std::string target;  // the label it recognises: "style" or "content"
  std::vector<std::string> label_names;
  int window = 16;  // frames per window (kinematics frame rate, 30 fps)
  int stride = 4;
  bool root_rates = true;  // the features hold the root's rates (above)
  Eigen::RowVectorXf feature_mean;  // 1 x kClassifierFeatures
  Eigen::RowVectorXf feature_std;
  ad::Matrix hidden_weight;  // features x hidden
  ad::Matrix hidden_bias;    // 1 x hidden
  ad::Matrix output_weight;  // hidden x labels
  ad::Matrix output_bias;    // 1 x labels
  nlohmann::ordered_json training = nlohmann::ordered_json::object();  // how it was trained, accuracies

  int num_labels() const { return static_cast<int>(label_names.size()); }
  // Throws InputError naming the first array whose shape does not fit the others.
  void validate(const std::string& where) const;
  // Log-probabilities of every label: windows x labels.
  ad::Matrix log_probabilities(const ad::Matrix& features) const;
  // A clip's: the mean of its windows' log-probabilities, 1 x labels.
  Eigen::RowVectorXf clip_log_probabilities(const Poses& local, const Poses& displacements, double fps) const;
  // The index of the recognised label.
  int classify(const Poses& local, const Poses& displacements, double fps) const;
};

struct ClassifierOptions {
  int window = 16;
  int stride = 4;
  int hidden = 64;
  int steps = 3000;      // Adam steps of `batch_size` windows
  int batch_size = 256;
  float learning_rate = 1e-3f;
  float weight_decay = 1e-3f;  // times the sum of the squared weights, added to the loss
  // A seeded share of the training source clips (with their mirrored copies) held out to
  // report a validation accuracy; 0 trains on them all.
  double validation_fraction = 0.1;
  bool mirrored = true;  // train on the mirrored copies too (never on time-reversed ones)
  bool root_rates = true;  // features with the root's rates (window_features)
  std::uint64_t seed = 1;
};

// Trains a classifier of `target` ("style" or "content") on the dataset's training clips:
// the source clips and (options.mirrored) their mirrored copies; time-reversed copies are
// left out, as reversed motion is not motion of the same content. Each label weighs the
// same in the loss whatever its number of windows. Deterministic for given options. The
// training summary records the options, the windows and clips used and the per-clip
// accuracies on the training, validation and test clips (test clips are never trained
// on). Throws InputError when the dataset has fewer than two labels of the target.
Classifier train_classifier(const Dataset& dataset, const std::string& target, const ClassifierOptions& options);

// Per-clip accuracy of a classifier on the dataset's source clips (not augmented copies)
// of the test split (test = true) or the training split; NAN when there is none.
double clip_accuracy(const Classifier& classifier, const Dataset& dataset, bool test);

}  // namespace svr
