// Physical quality of motion: how a viewer would find fault with it, measured on world joint
// positions of the 21-joint skeleton (kinematics/skeleton21.h; frames x 63, metres, floor
// y = 0, core/conventions.h). Every function is defined for any motion, real or generated,
// so that real clips through the same functions give the reference level.
#pragma once

#include <vector>

#include "kinematics/contacts.h"
#include "kinematics/root_frame.h"

namespace svr {

struct QualityOptions {
  // Planted feet (planted_share): detect_contacts's speed and height thresholds.
  ContactOptions contacts;
  // Foot sliding: a foot joint this close (m) to its standing height is in contact whatever
  // its speed; a speed threshold would hide the very sliding being measured.
  double sliding_height = kFloorHeight;
};

struct MotionQuality {
  long frames = 0;
  // cm/s: mean horizontal speed of the foot joints over the frame pairs at which they are in
  // contact (foot_sliding with the height-only contacts above); sliding_pairs counts them.
  double foot_sliding = 0;
  long sliding_pairs = 0;
  // %: mean over frames and the 20 bones of |length - reference| / reference.
  double bone_deviation = 0;
  // m/s^3: mean over frames and joints of the norm of the third finite difference of the
  // positions times fps^3 (the jerk); NAN under 4 frames.
  double jitter = 0;
  // cm: mean over frames of how far the lowest joint is below the floor (0 when above).
  double floor_penetration = 0;
  // Share of frames with at least one foot joint planted (detect_contacts).
  double planted_share = 0;
};

// The 20 bone lengths (joint j to its parent, j = 1..20) of a pose or of a skeleton's rest
// offsets; median_bone_lengths takes each bone's median over the frames.
std::vector<double> bone_lengths(const Eigen::Ref<const Eigen::RowVectorXd>& pose);
std::vector<double> median_bone_lengths(const Poses& world);

double bone_deviation(const Poses& world, const std::vector<double>& reference);  // %
double jitter(const Poses& world, double fps);                                    // m/s^3
double floor_penetration(const Poses& world);                                     // cm
double planted_share(const FrameFlags& flags);

// All of the above. `reference_bones`: the skeleton's lengths; empty: the motion's own
// median lengths (so that only stretching within the motion counts).
MotionQuality motion_quality(const Poses& world, double fps, const std::vector<double>& reference_bones,
                             const QualityOptions& options = {});

// Several motions as one: foot sliding weighted by contact pairs, jitter by third
// differences, the rest by frames.
MotionQuality combine(const std::vector<MotionQuality>& parts);

// Diversity of takes: the mean over pairs of takes of their mean per-joint distance (cm)
// over their common frames, on root-local poses (frames x 63). NAN with fewer than two.
// With max_shift > 0, each pair's distance is the least over the shifts of one take
// against the other by up to max_shift frames either way that keep at least half of the
// shorter take in common: the pair compared at its best match in time, so that two takes
// that step out of phase are not counted apart for that alone.
double pose_diversity(const std::vector<Poses>& local_takes, int max_shift = 0);
// The shift of the shifted diversity: half a second, more than half of a Xia walk's or
// run's stride, so that any two phases of the step cycle can be matched.
inline constexpr int kDiversityShiftFrames = 15;

// Mean per-joint distance (cm) between root-local poses `result` and `target`, frame t of
// `result` against frame t modulo its length of `target`: the style consistency of a
// transfer (evaluation/benchmark.h).
double pose_distance(const Poses& result, const Poses& target);

}  // namespace svr
