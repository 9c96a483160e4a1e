// The paper's evaluation (Table I) and the toolkit's own measures of motion, on the test
// clips of a dataset (kinematics/dataset.h) with a model (formats/model_file.h) and,
// optionally, the style and content classifiers (model/classifier.h). Test clips only: no
// measure here ever reads a training clip. motion-eval(1) describes every measure; in short:
//
// SCoeff   silhouette (evaluation/clustering.h) of the style codes by style label: a test
//          clip's code is its latents (encode_clip, under its own labels) averaged over the
//          frames with a full context (t >= tau). Reference: the same with the normalised
//          root-local poses standing in for the latents.
// SC       style consistency of transfers: for every ordered pair of test clips (content
//          input, style input) with the same content label and different styles, the first
//          `sc_frames` frames of the content clip restyled with the style clip
//          (transfer_style), and pose_distance (evaluation/quality.h, cm) from the result to
//          the style input. Mean and standard deviation over the pairs. Reference: the same
//          distance between two real test clips of one style and content. sc_self: each
//          test clip restyled with itself, what the transfer alone loses.
// continuity  L_con of eq. 17 exactly as training computes it (model/training.h,
//          continuity_loss): teacher-forced on the test windows; and with the model's own
//          long trajectories (below) standing in for the data.
// NLL      test NLL per modelled frame (mean_negative_log_likelihood), normalised units.
// lines    motion quality (evaluation/quality.h) and recognition by the classifiers of: the
//          real test clips (the reference), motion generated along each test clip's own
//          control (`takes` takes each, temperature `temperature`), the transfers of SC, and
//          the long trajectories: for each walk or run test clip, `long_frames` frames
//          generated along a straight path timed from rest by velocity design
//          (kinematics/velocity_design.h) in the clip's style and gait, the control a user's
//          drawn path gets; and those trajectories again after footfix (character/footfix.h,
//          the paper's Algorithm 1 with its default options), as the README's pipeline ends
//          them. Diversity between the takes of one control; for the real clips, between test
//          clips of the same style and content.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/quality.h"
#include "formats/model_file.h"
#include "kinematics/speed_dictionary.h"
#include "model/classifier.h"
#include "synthesis/synthesis.h"

namespace svr {

struct BenchmarkOptions {
  float temperature = kDefaultTemperature;  // of generation (flow-sample's default)
  LabelStrengths label_strength;  // of generation (SampleOptions)
  std::optional<float> latent_correlation;  // of generation (SampleOptions)
  double smoothing_hz = kDefaultSmoothingHz;  // of generation and transfer (SampleOptions)
  bool out_of_step = false;  // of generation (SampleOptions)
  int takes = 5;             // generated takes per control
  int sc_frames = 160;       // frames of each transfer measured (the paper's 160)
  int long_frames = 600;     // frames of each long trajectory (20 s at 30 fps)
  // Contents whose test clips give the long trajectories: gaits of velocity design.
  std::vector<std::string> long_contents = {"walk", "run"};
  // Test clips left out, by name (the Xia data's two test clips that copy training clips);
  // a name that is no test clip is an InputError.
  std::vector<std::string> leave_out;
  std::uint64_t seed = 0;
  QualityOptions quality;
};

// How often motions are recognised as what they were made to be.
struct Recognition {
  std::string target;               // "style" or "content"
  std::vector<std::string> labels;  // the classifier's
  Eigen::MatrixXi confusion;        // intended x recognised, classifier label indices
  long right() const { return confusion.trace(); }
  long total() const { return confusion.sum(); }
  double rate() const { return total() ? double(right()) / double(total()) : NAN; }
};

struct Line {
  std::string name;  // "real", "generated", "transferred", "long"
  long motions = 0;
  MotionQuality quality;
  double diversity = NAN;          // cm
  double shifted_diversity = NAN;  // cm, each pair at its best match in time (pose_diversity)
  std::optional<Recognition> style, content;
};

struct Spread {
  double mean = NAN, std = NAN;  // the standard deviation over the items (n - 1)
  long count = 0;
};
Spread spread_of(const std::vector<double>& values);

struct StyleCodes {
  std::vector<std::string> clips;
  std::vector<int> styles;     // dataset style indices
  Eigen::MatrixXd codes;       // clips x 63: latents averaged over time
  Eigen::MatrixXd projection;  // clips x 2: principal_components of the codes
};

struct BenchmarkResult {
  std::vector<std::string> style_names, content_names;  // the dataset's = the model's
  long test_clips = 0, test_frames = 0;
  double scoeff = NAN, scoeff_reference = NAN;
  Spread sc, sc_reference;
  // SC of each test clip restyled with itself: how far the transfer lands from a clip whose
  // latents it was given, the floor under SC.
  Spread sc_self;
  long sc_frames = 0;  // frames measured over all transfers
  double continuity_test = NAN, continuity_long = NAN;
  double nll = NAN;
  long nll_windows = 0;
  std::vector<Line> lines;  // real, generated, transferred, long
  StyleCodes codes;
};

// The test clip `clip` of the dataset as a motion stream: positions, root (integrated from
// its displacements from the origin, heading +z), displacements, labels, fps.
Motion dataset_motion(const Dataset& dataset, int clip);

// Recognition of every motion by the classifier of `target`; intended[i] is motion i's label
// name. Throws InputError when the classifier does not know an intended label.
Recognition recognise(const Classifier& classifier, const std::vector<Motion>& motions,
                      const std::vector<std::string>& intended);

// Root-local poses of a motion with positions (frames x 63) along its root (the stream's,
// else root_trajectory of its positions), and its displacements.
struct LocalMotion {
  Poses local, displacements;
};
LocalMotion local_motion(const Motion& motion);

// Runs everything. The dataset's label names must be the model's (InputError otherwise);
// `speeds` times the long trajectories' paths, and must have the (style, content) of at least
// one walk or run test clip (InputError otherwise); without classifiers the lines have no
// recognition. `progress`, when given, hears one line
// per stage.
BenchmarkResult run_benchmark(const LoadedModel& model, const Dataset& dataset,
                              const std::vector<Classifier>& classifiers, const SpeedDictionary& speeds,
                              const BenchmarkOptions& options,
                              const std::function<void(const std::string&)>& progress = {});

}  // namespace svr
