// The speed dictionary of velocity design: for each (style, content) of a locomotion
// content (walk, run), how fast the data moves, how quickly its speed changes and how much
// it turns, measured from the root displacements of a dataset (kinematics/dataset.h).
// Stored by formats/speed_dictionary_file.h; used by kinematics/velocity_design.h.
//
// What is measured, per (style, content), over the chosen clips (by default the training
// split's original clips: the mirrored and time-reversed copies repeat the same speeds
// and turning magnitudes, so they would only count each capture four times):
//   v_t = |(dx_t, dz_t)| * fps   speed of the root on the floor, m/s
//   w_t = dyaw_t * fps           turning rate, rad/s
// on the clip's interior frames only: the root is Gaussian-smoothed with the values beyond
// the clip's ends mirrored through the end value (kinematics/root_frame.h), an
// extrapolation; `edge_frames` (6, 0.2 s at 30 fps) leaves it out.
// Percentiles interpolate linearly between order statistics (numpy's default).
#pragma once

#include <string>
#include <vector>

#include "kinematics/dataset.h"

namespace svr {

struct GaitStatistics {
  std::string style;
  std::string content;
  int num_clips = 0;   // clips measured
  int num_frames = 0;  // interior frames measured
  // Speed: the median of the clips' mean speeds (the typical speed of the pair), the
  // spread of those means (a robust standard deviation: interquartile range / 1.349; 0
  // with one clip), and their smallest and largest, m/s.
  double speed = 0.0;
  double speed_spread = 0.0;
  double speed_min = 0.0;
  double speed_max = 0.0;
  // Typical rate of speed change: the median of |u_(t+1) - u_t| * fps over consecutive
  // interior frames, m/s^2, where u_t is the speed of the hips' floor projection smoothed
  // over `acceleration_sigma_seconds`: the root, smoothed over most of a step, hides how
  // quickly the body changes its speed (within each step), and the clips hold no start
  // from rest to measure instead. Used for speeding up and slowing down between states.
  double acceleration = 0.0;
  // Turning bounds: the `turning_percentile` of v_t |w_t| (lateral acceleration, m/s^2)
  // and of |w_t| (rad/s) over the interior frames.
  double lateral_acceleration = 0.0;
  double turning_rate = 0.0;
  // The bounds ("acceleration", "lateral_acceleration", "turning_rate") that the pair's own
  // clips could not measure (under kMinimumRate: they never change speed, or never turn) and
  // that were taken instead from the same content's other styles, the median of theirs. Empty
  // when every bound is the pair's own.
  std::vector<std::string> borrowed;
};

struct SpeedDictionaryOptions {
  std::vector<std::string> contents = {"walk", "run"};  // locomotion contents measured
  int edge_frames = 6;            // frames left out at each end of a clip
  int min_interior_frames = 4;    // clips with fewer interior frames are skipped
  double turning_percentile = 0.95;
  double acceleration_sigma_seconds = 0.1;  // smoothing of the hips for the speed changes
  bool include_test = false;      // also measure the test split
  bool include_augmented = false; // also measure mirrored and reversed copies
};

// The least acceleration (m/s^2), lateral acceleration (m/s^2) and turning rate (rad/s) of
// a usable entry. Below it the clips never change speed or never turn (a synthetic gait
// measures about 1e-6 m/s^2, float noise), and a start from rest to 1 m/s or a quarter
// turn would take minutes to hours: measure_speed_dictionary borrows such a bound from the
// content's other styles, and a dictionary where none of them has it is refused.
inline constexpr double kMinimumRate = 0.01;

struct SpeedDictionary {
  double fps = 0.0;                 // of the measured dataset
  SpeedDictionaryOptions options;   // how it was measured
  std::string source;               // the dataset it was measured from (free text)
  std::vector<GaitStatistics> entries;  // sorted by style, then content; unique pairs

  // The entry of (style, content), or nullptr.
  const GaitStatistics* find(const std::string& style, const std::string& content) const;
  // The styles (contents) that have an entry, sorted, unique.
  std::vector<std::string> styles() const;
  std::vector<std::string> contents() const;
  // Throws InputError naming the first entry whose values are not finite, whose speed is
  // not positive, whose acceleration or turning bounds are under kMinimumRate, whose
  // speed_min, speed and speed_max are not in order, whose `borrowed` names something
  // other than a bound, or one twice, or whose (style, content) repeats.
  void validate() const;
};

// Measures the dictionary. Throws InputError when the dataset has no clips of the
// options' contents to measure (listing the dataset's contents), or no frame rate. A bound
// under kMinimumRate is the median of the same content's other entries that measured it
// (named in the entry's `borrowed`); where none did, the result keeps what was measured,
// even a 0 that validate() refuses (clips that never change speed or never turn cannot
// time a path).
SpeedDictionary measure_speed_dictionary(const Dataset& dataset, const SpeedDictionaryOptions& options = {});

// A readable table: one line per entry (style, content, clips, speed and spread,
// acceleration, turning bounds).
std::string summarize(const SpeedDictionary& dictionary);

}  // namespace svr
