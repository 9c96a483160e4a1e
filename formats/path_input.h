// Drawn paths: the four inputs of traj-draw-import, read into the raw stroke of floor points
// (x, z) that kinematics/path.h cleans. Specified here and in traj-draw-import(1), section
// INPUT FORMATS. Lengths are input units times `scale` (metres); axes: core/conventions.h.
//
// Detection by content, after white space and a UTF-8 byte order mark:
//   '<'   SVG           '['   JSON points           '{'   VR controller log, JSON lines
//   else  CSV: a VR controller log when the header names ox (or the first line has 7
//         values), else CSV points.
//
// CSV points   One point a line, "x,z" or "t,x,z": values separated by commas, or by spaces
//              and tabs. An optional header line names the columns (x, z and optionally t,
//              in any order). Lines starting with '#', and blank lines, are skipped.
// JSON points  [[x, z], ...], [[t, x, z], ...] or [{"x": X, "z": Z, "t": T}, ...], with "t"
//              on every point or on none.
// SVG          Every <path d>, <polyline points>, <polygon points>, <line>, <rect>, <circle>
//              and <ellipse> (not inside <defs>, <symbol>, <clipPath>, <mask>, <marker> or
//              <pattern>), in document order, joined into one stroke: a jump to the next
//              subpath or element is a straight line. Path data: every command of SVG 1.1
//              (M L H V C S Q T A Z, absolute and relative). The transform attributes of the
//              element and its ancestors apply. Curves and arcs are flattened to within
//              0.1 mm. Page (x, y), in user units, is the floor (x, z) = (-scale x, -scale y):
//              seen from above with +z (heading 0) up the page, the path looks as on the page,
//              not mirrored; +x, a character's left, is the page's left. viewBox, width and
//              height are ignored: `scale` is metres per user unit.
// VR log       One controller sample a line: {"t": T, "origin": [x, y, z], "direction":
//              [x, y, z]}, or CSV "t,ox,oy,oz,dx,dy,dz" (header optional). y up, the origin
//              at or above the floor. The point is where the ray meets the floor y = 0; a ray
//              not pointing down (up, or parallel to the floor) or meeting the floor farther
//              than max_reach metres from the controller (horizontally) is skipped and counted.
// Times are in seconds and never decrease.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/motion.h"
#include "kinematics/path.h"

namespace svr {

enum class PathFormat { csv, json, svg, vr };

// "csv", "json", "svg", "vr"; and back (std::nullopt for another name).
std::string_view path_format_name(PathFormat format);
std::optional<PathFormat> path_format_from_name(std::string_view name);

inline constexpr double kSvgMetresPerUnit = 0.01;  // 1 SVG user unit = 1 cm
inline constexpr double kDefaultMaxReach = 20.0;   // metres, VR logs
inline constexpr double kFlatteningTolerance = 1e-4;  // metres: curves flattened to 0.1 mm

// The smoothing (PathCleaning::smooth_sigma, metres) that a stroke of the format needs by
// default. A VR ray's tremor grows with the distance it reaches: 0.1 degree of tremor moves
// the point of a ray from 1.2 m high by 4 cm along it on the floor 5 m away, more than the
// 1 to 2 cm between samples, so VR logs are smoothed over 0.2 m, drawn points over 0.05 m.
double default_smoothing(PathFormat format);

struct PathInputOptions {
  std::optional<PathFormat> format;  // empty: detect_path_format
  double scale = 0.0;  // metres per input unit; 0: kSvgMetresPerUnit for SVG, 1 otherwise
  double max_reach = kDefaultMaxReach;
};

// The stroke as drawn, before cleaning.
struct DrawnStroke {
  PathFormat format = PathFormat::csv;
  double scale = 1.0;         // metres per input unit, as used
  FloorPoints points;         // floor (x, z), metres
  std::vector<double> times;  // seconds, one per point; empty when the input has none
  long samples = 0;           // VR: samples read, skipped ones included
  long rays_missing_floor = 0;  // VR: rays pointing up or parallel to the floor
  long rays_beyond_reach = 0;   // VR: rays meeting the floor beyond max_reach
  long pieces = 0;              // SVG: subpaths and elements joined into the stroke

  long skipped_rays() const { return rays_missing_floor + rays_beyond_reach; }
};

// The format of the input by its content; throws InputError for an empty input or a motion
// stream.
PathFormat detect_path_format(std::string_view text, const std::string& where);

// Reads a drawn path. Throws InputError, at "where:line" when there is a line, for text
// that is not the format, a value that is not a finite number, a time that goes back, an
// SVG without a path or with an unsupported command, and an input with fewer than two
// points.
DrawnStroke read_drawn_path(std::string_view text, const std::string& where, const PathInputOptions& options = {});

// The path stream of a cleaned path (formats/motion_stream.h, stylevr-motion(5)): root rows
// (x, z, yaw) at its evenly spaced points and nothing else, no fps (the path is not timed).
Motion to_path_stream(const CleanedPath& path);

}  // namespace svr
