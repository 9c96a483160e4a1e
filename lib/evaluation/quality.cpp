#include "evaluation/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace sk = skeleton21;

namespace {

void check_poses(const Poses& world) {
  if (world.cols() != sk::kPoseSize)
    throw InputError("motion quality needs the 21 joints' positions, not " + std::to_string(world.cols() / 3) + " joints");
}

double median(std::vector<double> values) {
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + long(middle), values.end());
  double upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + long(middle)));
}

}  // namespace

std::vector<double> bone_lengths(const Eigen::Ref<const Eigen::RowVectorXd>& pose) {
  std::vector<double> lengths;
  for (int j = 1; j < sk::kNumJoints; ++j)
    lengths.push_back((pose.segment<3>(3 * j) - pose.segment<3>(3 * sk::kParents[size_t(j)])).norm());
  return lengths;
}

std::vector<double> median_bone_lengths(const Poses& world) {
  check_poses(world);
  if (world.rows() == 0) throw InputError("motion quality needs at least one frame");
  std::vector<std::vector<double>> per_bone(sk::kNumJoints - 1);
  for (Eigen::Index t = 0; t < world.rows(); ++t) {
    const std::vector<double> lengths = bone_lengths(world.row(t));
    for (size_t b = 0; b < lengths.size(); ++b) per_bone[b].push_back(lengths[b]);
  }
  std::vector<double> medians;
  for (auto& values : per_bone) medians.push_back(median(std::move(values)));
  return medians;
}

double bone_deviation(const Poses& world, const std::vector<double>& reference) {
  check_poses(world);
  if (reference.size() != size_t(sk::kNumJoints - 1)) throw InputError("a bone reference needs the 20 bone lengths");
  double sum = 0;
  for (Eigen::Index t = 0; t < world.rows(); ++t) {
    const std::vector<double> lengths = bone_lengths(world.row(t));
    for (size_t b = 0; b < lengths.size(); ++b) sum += std::abs(lengths[b] - reference[b]) / reference[b];
  }
  return world.rows() ? 100.0 * sum / double(world.rows() * (sk::kNumJoints - 1)) : NAN;
}

double jitter(const Poses& world, double fps) {
  check_poses(world);
  if (world.rows() < 4) return NAN;
  double sum = 0;
  for (Eigen::Index t = 3; t < world.rows(); ++t) {
    const Eigen::RowVectorXd third = world.row(t) - 3 * world.row(t - 1) + 3 * world.row(t - 2) - world.row(t - 3);
    for (int j = 0; j < sk::kNumJoints; ++j) sum += third.segment<3>(3 * j).norm();
  }
  return sum * fps * fps * fps / double((world.rows() - 3) * sk::kNumJoints);
}

double floor_penetration(const Poses& world) {
  check_poses(world);
  if (world.rows() == 0) return NAN;
  double sum = 0;
  for (Eigen::Index t = 0; t < world.rows(); ++t) {
    double lowest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < sk::kNumJoints; ++j) lowest = std::min(lowest, world(t, 3 * j + 1));
    sum += std::max(0.0, -lowest);
  }
  return 100.0 * sum / double(world.rows());
}

double planted_share(const FrameFlags& flags) {
  if (flags.rows() == 0) return NAN;
  long planted = 0;
  for (Eigen::Index t = 0; t < flags.rows(); ++t) planted += flags.row(t).any();
  return double(planted) / double(flags.rows());
}

MotionQuality motion_quality(const Poses& world, double fps, const std::vector<double>& reference_bones,
                             const QualityOptions& options) {
  check_poses(world);
  if (world.rows() < 2) throw InputError("motion quality needs at least two frames");
  if (!(fps > 0)) throw InputError("motion quality needs the frame rate");
  MotionQuality q;
  q.frames = world.rows();
  const ContactOptions low{.max_speed = std::numeric_limits<double>::infinity(), .max_height = options.sliding_height};
  q.foot_sliding = 100.0 * foot_sliding(world, detect_contacts(world, fps, low), fps, &q.sliding_pairs);
  q.bone_deviation = bone_deviation(world, reference_bones.empty() ? median_bone_lengths(world) : reference_bones);
  q.jitter = jitter(world, fps);
  q.floor_penetration = floor_penetration(world);
  q.planted_share = planted_share(detect_contacts(world, fps, options.contacts));
  return q;
}

MotionQuality combine(const std::vector<MotionQuality>& parts) {
  MotionQuality all;
  double sliding = 0, bones = 0, jerk = 0, jerk_weight = 0, penetration = 0, planted = 0;
  for (const MotionQuality& q : parts) {
    all.frames += q.frames;
    all.sliding_pairs += q.sliding_pairs;
    sliding += q.foot_sliding * double(q.sliding_pairs);
    bones += q.bone_deviation * double(q.frames);
    if (q.frames >= 4) {
      jerk += q.jitter * double(q.frames - 3);
      jerk_weight += double(q.frames - 3);
    }
    penetration += q.floor_penetration * double(q.frames);
    planted += q.planted_share * double(q.frames);
  }
  const double frames = double(all.frames);
  all.foot_sliding = all.sliding_pairs ? sliding / double(all.sliding_pairs) : 0.0;
  all.bone_deviation = frames > 0 ? bones / frames : NAN;
  all.jitter = jerk_weight > 0 ? jerk / jerk_weight : NAN;
  all.floor_penetration = frames > 0 ? penetration / frames : NAN;
  all.planted_share = frames > 0 ? planted / frames : NAN;
  return all;
}

namespace {

double mean_joint_distance(const Eigen::Ref<const Eigen::RowVectorXd>& a, const Eigen::Ref<const Eigen::RowVectorXd>& b) {
  double sum = 0;
  const int joints = static_cast<int>(a.size() / 3);
  for (int j = 0; j < joints; ++j) sum += (a.segment<3>(3 * j) - b.segment<3>(3 * j)).norm();
  return sum / joints;
}

}  // namespace

double pose_diversity(const std::vector<Poses>& takes, int max_shift) {
  if (takes.size() < 2) return NAN;
  double sum = 0;
  long pairs = 0;
  for (size_t a = 0; a < takes.size(); ++a)
    for (size_t b = a + 1; b < takes.size(); ++b) {
      const Poses &first = takes[a], &second = takes[b];
      const Eigen::Index shortest = std::min(first.rows(), second.rows());
      if (shortest == 0 || first.cols() != second.cols()) throw InputError("takes without common frames or joints");
      // Frame t of the first against frame t + shift of the second.
      auto distance_at = [&](Eigen::Index shift) {
        const Eigen::Index begin = std::max<Eigen::Index>(0, -shift),
                           end = std::min(first.rows(), second.rows() - shift);
        double distance = 0;
        for (Eigen::Index t = begin; t < end; ++t) distance += mean_joint_distance(first.row(t), second.row(t + shift));
        return distance / double(end - begin);
      };
      double best = INFINITY;
      for (Eigen::Index shift = -max_shift; shift <= max_shift; ++shift) {
        const Eigen::Index common = std::min(first.rows(), second.rows() - shift) - std::max<Eigen::Index>(0, -shift);
        if (shift == 0 || 2 * common >= shortest) best = std::min(best, distance_at(shift));
      }
      sum += best;
      ++pairs;
    }
  return 100.0 * sum / double(pairs);
}

double pose_distance(const Poses& result, const Poses& target) {
  if (result.rows() == 0 || target.rows() == 0 || result.cols() != target.cols())
    throw InputError("pose distance needs poses of the same joints");
  double sum = 0;
  for (Eigen::Index t = 0; t < result.rows(); ++t)
    sum += mean_joint_distance(result.row(t), target.row(t % target.rows()));
  return 100.0 * sum / double(result.rows());
}

}  // namespace svr
