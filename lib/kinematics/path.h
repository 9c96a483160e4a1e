// Paths on the floor: a drawn stroke of floor points (x, z), metres, turned into a path
// that a character can follow, its points evenly spaced along it and each with the heading
// of the path's tangent (axes and the yaw sign: core/conventions.h). Pure maths, no I/O.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace svr {

// Floor points (x, z), metres, in drawing order.
using FloorPoints = std::vector<Eigen::Vector2d>;

// Two points closer than this are the same point: 1 micrometre.
inline constexpr double kCoincidentDistance = 1e-6;
// The most points clean_path() makes, resampled or on its fine smoothing polyline.
inline constexpr long kMaxPathPoints = 1'000'000;

// Length of the polyline through the points, metres.
double path_length(const FloorPoints& points);

// True when the path ends where it starts (within kCoincidentDistance) and has at least
// three other points: a loop, smoothed and given headings across its start.
bool is_closed(const FloorPoints& points);

// The points without those that coincide (within `tolerance`, metres) with the point kept
// before them: repeated samples of a pen or controller that did not move.
FloorPoints remove_coincident_points(const FloorPoints& points, double tolerance = kCoincidentDistance);

// Points at equal arc-length steps along the polyline, from its first point to its last:
// n = max(1, round(length / spacing)) steps of exactly length / n (returned in
// `actual_spacing` when given), n + 1 points. Needs at least two points, no coincident
// neighbours (remove_coincident_points) and spacing > 0.
FloorPoints resample_by_arc_length(const FloorPoints& points, double spacing, double* actual_spacing = nullptr);

// The points without those closer than `distance` to the point kept before them (the
// first and last points are always kept, the last in place of a kept point too close to
// it): jitter smaller than `distance` no longer zigzags. Needs at least two points.
FloorPoints thin_points(const FloorPoints& points, double distance);

// Gaussian smoothing along arc length, against hand tremor. Arc length is measured along
// the path thinned at sigma (thin_points), so that tremor zigzags do not lengthen the path
// the Gaussian runs along: every segment is sampled at least every sigma / 5, each sample
// placed at its projection on the thinned path. The output has a point every sigma / 5
// along it (coarser only to stay within kMaxPathPoints), the Gaussian-weighted mean
// (standard deviation `sigma` metres, cut at 4 sigma) of the samples around it, each sample
// weighted by the length of polyline it stands for. An open path is extended past each end
// by point reflection through the end point, so that both ends stay where they are and
// straight lines stay straight; a closed path (is_closed) wraps around. Returns the
// smoothed polyline, or the input when sigma <= 0. Same preconditions as
// resample_by_arc_length.
FloorPoints smooth_along_arc_length(const FloorPoints& points, double sigma);

// Heading yaw of the path's tangent at each point, atan2(dx, dz) of the tangent (dx, dz),
// in (-pi, pi]: central differences inside, one-sided at the ends of an open path, across
// the start of a closed one. Needs at least two points, no coincident neighbours.
std::vector<double> tangent_headings(const FloorPoints& points);

struct PathCleaning {
  double smooth_sigma = 0.05;  // metres of arc length; 0 = no smoothing (the tools' default
                               // for drawn points; formats/path_input.h has the one of VR logs)
  double spacing = 0.05;       // metres between output points (before rounding to length / n)
};

struct CleanedPath {
  FloorPoints points;        // evenly spaced along the smoothed path, first and last kept
  std::vector<double> yaw;   // tangent heading at each point
  double length = 0.0;       // of the smoothed path, metres
  double spacing = 0.0;      // actual step between points along it: length / (points - 1)
  long distinct_points = 0;  // input points left after remove_coincident_points
  bool closed = false;
};

// The whole cleaning of a drawn stroke: remove coincident points, smooth, resample,
// headings. Validates first and throws InputError when a point is not finite, when fewer
// than two distinct points are left (zero length), when the options are not positive
// (spacing) or negative (sigma), or when the path would need more than kMaxPathPoints.
CleanedPath clean_path(const FloorPoints& stroke, const PathCleaning& options);

}  // namespace svr
