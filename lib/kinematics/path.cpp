#include "kinematics/path.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {

namespace {

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

}  // namespace

double path_length(const FloorPoints& points) {
  double length = 0.0;
  for (size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

bool is_closed(const FloorPoints& points) {
  return points.size() >= 4 && (points.back() - points.front()).norm() < kCoincidentDistance;
}

FloorPoints remove_coincident_points(const FloorPoints& points, double tolerance) {
  FloorPoints kept;
  kept.reserve(points.size());
  for (const Eigen::Vector2d& point : points)
    if (kept.empty() || (point - kept.back()).norm() >= tolerance) kept.push_back(point);
  return kept;
}

FloorPoints resample_by_arc_length(const FloorPoints& points, double spacing, double* actual_spacing) {
  const double length = path_length(points);
  const long steps = std::max(1L, std::lround(length / spacing));
  const double step = length / static_cast<double>(steps);
  if (actual_spacing) *actual_spacing = step;
  FloorPoints out;
  out.reserve(static_cast<size_t>(steps) + 1);
  out.push_back(points.front());
  size_t segment = 1;              // the segment points[segment - 1] -> points[segment]
  double segment_start = 0.0;      // arc length at points[segment - 1]
  double segment_length = (points[1] - points[0]).norm();
  for (long k = 1; k < steps; ++k) {
    const double target = static_cast<double>(k) * step;
    while (segment + 1 < points.size() && segment_start + segment_length < target) {
      segment_start += segment_length;
      ++segment;
      segment_length = (points[segment] - points[segment - 1]).norm();
    }
    const double along = std::clamp((target - segment_start) / segment_length, 0.0, 1.0);
    out.push_back(points[segment - 1] + along * (points[segment] - points[segment - 1]));
  }
  out.push_back(points.back());  // exactly, not by summing steps
  return out;
}

namespace {

// Indices of the points that thin_points keeps.
std::vector<size_t> thinned_indices(const FloorPoints& points, double distance) {
  const size_t last = points.size() - 1;
  std::vector<size_t> kept = {0};
  for (size_t i = 1; i < last; ++i)
    if ((points[i] - points[kept.back()]).norm() >= distance) kept.push_back(i);
  if (kept.size() > 1 && (points[last] - points[kept.back()]).norm() < distance) kept.pop_back();
  kept.push_back(last);
  return kept;
}

// A point of the polyline at arc length `at` along the thinned path, standing for `weight`
// metres of the polyline.
struct ArcSample {
  double at;
  Eigen::Vector2d point;
  double weight;
};

}  // namespace

FloorPoints thin_points(const FloorPoints& points, double distance) {
  FloorPoints kept;
  for (size_t i : thinned_indices(points, distance)) kept.push_back(points[i]);
  return kept;
}

FloorPoints smooth_along_arc_length(const FloorPoints& points, double sigma) {
  if (sigma <= 0.0) return points;
  const bool closed = is_closed(points);
  const double step = std::max(sigma / 5.0, path_length(points) / static_cast<double>(kMaxPathPoints));

  // Samples of every segment, at most `step` apart, placed on the chords of the thinned path.
  const std::vector<size_t> kept = thinned_indices(points, sigma);
  std::vector<ArcSample> samples;
  double length = 0.0;  // of the thinned path
  for (size_t j = 0; j + 1 < kept.size(); ++j) {
    const Eigen::Vector2d& from = points[kept[j]];
    const double chord = (points[kept[j + 1]] - from).norm();
    const Eigen::Vector2d along = (points[kept[j + 1]] - from) / chord;
    for (size_t i = kept[j]; i < kept[j + 1]; ++i) {
      const Eigen::Vector2d segment = points[i + 1] - points[i];
      const int pieces = std::max(1, static_cast<int>(std::ceil(segment.norm() / step)));
      for (int k = 0; k < pieces; ++k) {
        const Eigen::Vector2d point = points[i] + (static_cast<double>(k) / pieces) * segment;
        samples.push_back({length + std::clamp((point - from).dot(along), 0.0, chord), point, segment.norm() / pieces});
      }
    }
    length += chord;
  }
  if (!closed) samples.push_back({length, points.back(), 0.0});

  // Beyond the ends: the samples reflected through the end point, or those of the other end
  // of a loop.
  const double reach = 4.0 * sigma;
  for (size_t i = 0, count = samples.size(); i < count; ++i) {
    const ArcSample sample = samples[i];
    if (closed) {
      if (sample.at >= length - reach) samples.push_back({sample.at - length, sample.point, sample.weight});
      if (sample.at <= reach) samples.push_back({sample.at + length, sample.point, sample.weight});
    } else {
      if (sample.at <= reach) samples.push_back({-sample.at, 2.0 * points.front() - sample.point, sample.weight});
      if (sample.at >= length - reach)
        samples.push_back({2.0 * length - sample.at, 2.0 * points.back() - sample.point, sample.weight});
    }
  }
  std::sort(samples.begin(), samples.end(), [](const ArcSample& a, const ArcSample& b) { return a.at < b.at; });

  // The Gaussian-weighted mean of the samples around each output point.
  const long steps = std::max(1L, std::lround(length / step));
  FloorPoints smoothed;
  smoothed.reserve(static_cast<size_t>(steps) + 1);
  size_t first = 0;
  for (long k = 0; k <= steps; ++k) {
    const double at = length * static_cast<double>(k) / static_cast<double>(steps);
    while (samples[first].at < at - reach) ++first;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double total = 0.0;
    for (size_t i = first; i < samples.size() && samples[i].at <= at + reach; ++i) {
      const double distance = (samples[i].at - at) / sigma;
      const double weight = samples[i].weight * std::exp(-0.5 * distance * distance);
      sum += weight * samples[i].point;
      total += weight;
    }
    // Samples lie at most `step` apart along the thinned path, so the window holds some.
    smoothed.push_back(total > 0.0 ? Eigen::Vector2d(sum / total) : smoothed.empty() ? points.front() : smoothed.back());
  }
  if (closed) {
    smoothed.back() = smoothed.front();
  } else {  // where the reflection keeps them, without the rounding of the sums
    smoothed.front() = points.front();
    smoothed.back() = points.back();
  }
  return smoothed;
}

std::vector<double> tangent_headings(const FloorPoints& points) {
  const long count = static_cast<long>(points.size());
  const bool closed = is_closed(points);
  const long unique = closed ? count - 1 : count;
  std::vector<double> yaw(points.size());
  for (long i = 0; i < count; ++i) {
    long before = i - 1, after = i + 1;
    if (closed) {
      before = (i - 1 + unique) % unique;
      after = (i + 1) % unique;
    }
    before = std::max(before, 0L);
    after = std::min(after, count - 1);
    const size_t at = static_cast<size_t>(i);
    Eigen::Vector2d tangent = points[static_cast<size_t>(after)] - points[static_cast<size_t>(before)];
    // A cusp (the path turns back on itself): the step ahead, else the one behind.
    if (tangent.norm() < kCoincidentDistance && i + 1 < count) tangent = points[at + 1] - points[at];
    if (tangent.norm() < kCoincidentDistance && i > 0) tangent = points[at] - points[at - 1];
    yaw[at] = wrap_angle(std::atan2(tangent.x(), tangent.y()));
  }
  return yaw;
}

CleanedPath clean_path(const FloorPoints& stroke, const PathCleaning& options) {
  if (!(options.spacing > 0.0) || !std::isfinite(options.spacing))
    throw InputError("path spacing must be a positive number of metres, not " + format_number(options.spacing));
  if (!(options.smooth_sigma >= 0.0) || !std::isfinite(options.smooth_sigma))
    throw InputError("path smoothing must be 0 or a positive number of metres, not " +
                     format_number(options.smooth_sigma));
  for (size_t i = 0; i < stroke.size(); ++i)
    if (!stroke[i].allFinite())
      throw InputError("point " + std::to_string(i + 1) + " of the path is (" + format_number(stroke[i].x()) +
                       ", " + format_number(stroke[i].y()) + "), not finite");
  if (stroke.empty()) throw InputError("the path has no points");
  if (stroke.size() == 1) throw InputError("the path has one point only; it needs two or more");

  CleanedPath path;
  const FloorPoints distinct = remove_coincident_points(stroke);
  path.distinct_points = static_cast<long>(distinct.size());
  if (distinct.size() < 2)
    throw InputError("the path has zero length: all " + std::to_string(stroke.size()) + " points are at (" +
                     format_number(stroke[0].x()) + ", " + format_number(stroke[0].y()) + ")");
  const double raw_length = path_length(distinct);
  if (raw_length / options.spacing > static_cast<double>(kMaxPathPoints))
    throw InputError("the path is " + format_number(raw_length) + " m long: at a spacing of " +
                     format_number(options.spacing) + " m that is more than " + std::to_string(kMaxPathPoints) +
                     " points; check the scale of the input");

  const FloorPoints smoothed = remove_coincident_points(smooth_along_arc_length(distinct, options.smooth_sigma));
  if (smoothed.size() < 2)
    throw InputError("the path shrinks to a point when smoothed over " + format_number(options.smooth_sigma) +
                     " m; smooth less");
  path.length = path_length(smoothed);
  path.points = resample_by_arc_length(smoothed, options.spacing, &path.spacing);
  path.closed = is_closed(path.points);
  path.yaw = tangent_headings(path.points);
  return path;
}

}  // namespace svr
