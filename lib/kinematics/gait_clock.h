// The gait clock: where each frame is in the step cycle, read from the feet's contacts, as
// a model's control (model/config.h, gait_clock) beside the displacements. A recorded
// motion's clock comes from its contacts; a designed one's is generated at the data's
// cadence (synthesis/synthesis.h).
//
// Each frame's clock is (sin phi, cos phi). phi is 0 where the left foot takes over (a left
// touchdown, or a right lift-off) and pi where the right one does, and runs linearly between
// two such events; one foot's lift-off and the other's touchdown that follow within
// `merge_seconds` (a double support, or a run's flight) are one event, at their midpoint.
// Between events more than `max_step_seconds` apart, and more than `max_step_seconds` before
// the first event or after the last, there is no cycle and the clock is (0, 0): standing,
// or a motion that does not step.
#pragma once

#include <vector>

#include "core/motion.h"
#include "kinematics/dataset.h"
#include "kinematics/root_frame.h"

namespace svr {

struct GaitClockOptions {
  double max_step_seconds = 1.0;
  double merge_seconds = 0.34;
  // measure_cadence: steps shorter than this are both feet landing or taking off together.
  double min_step_seconds = 0.15;
};

// contacts: frames x 4, the flags of skeleton21::kFootJoints (left ankle, left toe, right
// ankle, right toe). Returns frames x 2. Needs fps > 0.
Poses gait_clock(const FrameFlags& contacts, double fps, const GaitClockOptions& options = {});

// What a model sees of the clock (model/config.h): its first kClockHarmonics harmonics,
// a (sin k phi, cos k phi) for k = 1.., with a = |clock| (0 where it does not run), so that
// a linear map of them is any periodic function of the phase up to that order. frames x
// kClockFeatures.
inline constexpr int kClockHarmonics = 4;
inline constexpr int kClockFeatures = 2 * kClockHarmonics;
Poses clock_features(const Poses& clock);

// A clock frame's phase, atan2(sin, cos); whether the clock runs there (|clock| > 1/2).
double clock_phase(const Eigen::Ref<const Eigen::RowVectorXd>& clock);
bool clock_runs(const Eigen::Ref<const Eigen::RowVectorXd>& clock);

// The clock of every frame of the dataset, clip by clip from its contacts: all frames x 2.
Poses dataset_gait_clock(const Dataset& dataset, const GaitClockOptions& options = {});

// The cadence of each (style, content) of the dataset's training clips: the median over the
// clips of their rate (rad per frame: pi over the mean number of frames from one foot's
// touchdown to the other's, and from one foot's lift-off to the other's, at most
// max_step_seconds and at least min_step_seconds apart: closer, the two feet land or take off
// together, as in a jump), and of their mean speed (m/s) from the first to the last of those
// touchdowns and lift-offs; clips whose intervals add up to fewer than `min_frames` frames are
// not counted. Touchdowns and lift-offs are taken kind by kind, not as the clock's events: a
// clock event is the midpoint of one foot's lift-off and the other's touchdown, and at a
// clip's ends one of the two may be outside, which in a Xia run clip of 16 frames with one
// stance would pass the stance itself for half a cycle. 0 where no clip counts. styles x
// contents, the dataset's indices.
struct GaitCadence {
  Eigen::MatrixXd rate;   // rad per frame
  Eigen::MatrixXd speed;  // m/s
};
GaitCadence measure_cadence(const Dataset& dataset, const GaitClockOptions& options = {}, int min_frames = 10);

// The clock of a designed motion, which has no contacts to read it from: frame t's phase
// is frame t-1's (`start_phase` before frame 0) plus the cadence rate of its (style,
// content) times clamp(v / speed, 0.6, 1.2), and its size clamp(v / (0.4 speed), 0, 1), v
// being its speed (|(dx, dz)| fps) and speed the cadence's: a designed walk steps at the
// data's cadence, a little faster or slower with its speed, and the clock stops where the
// motion stands still. (0, 0) where the cadence has no rate. displacements: frames x 3 (or
// more: the first 3 are read); styles and contents: the cadence's indices, one per frame.
Poses designed_clock(const GaitCadence& cadence, const Poses& displacements, const std::vector<Eigen::Index>& styles,
                     const std::vector<Eigen::Index>& contents, double fps, double start_phase);

}  // namespace svr
