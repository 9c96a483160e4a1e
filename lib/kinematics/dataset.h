// The training dataset: clips in the paper's representation, split into train and test by
// file, augmented, cut into windows, with normalisation statistics from training frames.
// Stored by formats/dataset_file.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kinematics/clip.h"

namespace svr {

struct DatasetOptions {
  // Windows of `window` frames, a new one every `stride` frames, plus one aligned with the
  // clip's end so that every frame is covered. A clip shorter than `window` but at least
  // `min_frames` long gives one window of its own length (trainers pad it; the model is
  // causal, so padding after a window never changes its frames). Shorter clips are dropped.
  int window = 32;
  int stride = 8;
  int min_frames = 16;
  bool mirror = true;        // add mirrored copies of the training clips
  bool reverse = true;       // add time-reversed copies (and mirrored reversed ones)
  double test_fraction = 0.1;  // per style, when no test list is given
  std::uint64_t seed = 1;      // for the per-style test split
  // Longer training clips of these contents: for each style, `stitch_copies` chains of all
  // its training clips of the content, each chain in its own seeded order, joined by
  // stitch() (kinematics/augment.h) with a crossfade of 2 * stitch_blend + 1 frames, the
  // cuts in the later and earlier halves of the clips joined. They are added beside the
  // clips they join, with their own mirrored and reversed copies.
  std::vector<std::string> stitch_contents;
  int stitch_copies = 1;
  int stitch_blend = 3;
};

// How a training clip was made from the source clips: a bit set (1 mirrored, 2 reversed,
// 4 stitched from several).
enum class Augmentation : std::uint8_t {
  none = 0, mirrored = 1, reversed = 2, mirrored_reversed = 3,
  stitched = 4, stitched_mirrored = 5, stitched_reversed = 6, stitched_mirrored_reversed = 7
};

struct DatasetClip {
  std::string name;   // source file name
  int style = 0;      // index into Dataset::style_names
  int content = 0;    // index into Dataset::content_names
  bool test = false;
  Augmentation augmentation = Augmentation::none;
  int first_frame = 0;  // row of its first frame in the frame arrays
  int num_frames = 0;
};

struct DatasetWindow {
  int clip = 0;   // index into Dataset::clips
  int start = 0;  // first frame, relative to the clip
  int length = 0;
};

// Channels of the normalisation statistics: the 63 local pose values, then dx, dz, dyaw.
inline constexpr int kNumChannels = 66;

struct Dataset {
  double fps = 0.0;
  DatasetOptions options;
  std::vector<std::string> style_names;
  std::vector<std::string> content_names;
  std::vector<DatasetClip> clips;
  Poses poses;           // all frames x 63, root-local
  Poses displacements;   // all frames x 3
  FrameFlags contacts;   // all frames x 4
  std::vector<DatasetWindow> windows;
  Eigen::VectorXd mean;  // kNumChannels, over training frames (augmented copies included)
  Eigen::VectorXd std;   // the same; 1 where a channel is constant (see constant_channels)
  std::vector<int> constant_channels;
  // Clips left out as shorter than options.min_frames, and their frames.
  std::vector<std::string> dropped_clips;
  long dropped_frames = 0;
};

// One source clip with its labels and split, as the importer gives it.
struct LabelledClip {
  Clip clip;
  bool test = false;
};

// Test flags for clips of the given styles: a seeded `fraction` of each style's clips
// (rounded up, at least one when the fraction is not 0 and the style has two or more
// clips, never all of them), chosen independently of input order.
std::vector<bool> split_by_style(const std::vector<std::string>& names,
                                 const std::vector<std::string>& styles, double fraction,
                                 std::uint64_t seed);

// Builds the dataset. Test clips are kept as they are (no augmentation); training clips
// get their augmented copies. Labels are indexed in order of first appearance, sorted.
Dataset build_dataset(const std::vector<LabelledClip>& clips, const DatasetOptions& options,
                      const ClipOptions& clip_options = {});

// A readable summary: clips, frames, windows, per-style counts, what was dropped.
std::string summarize(const Dataset& dataset);

// A real beginning of motion for generation to start from: the first `frames` root-local
// poses and displacements of a training clip.
struct StartContext {
  int style = 0;  // indices into the dataset's names
  int content = 0;
  Poses poses;          // frames x 63
  Poses displacements;  // frames x 3
};
// One for each (style, content) pair of the training clips that are not augmented copies:
// the beginning of the first such clip (by name) with at least `frames` frames.
std::vector<StartContext> start_contexts(const Dataset& dataset, int frames);

}  // namespace svr
