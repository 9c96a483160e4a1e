// traj-draw-import: a path drawn on the floor (CSV, JSON, SVG, VR controller log) -> a path
// stream: root (x, z, yaw) at evenly spaced points, no fps. See traj-draw-import(1).
#include <cmath>
#include <sstream>

#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "formats/path_input.h"

namespace {

std::string metres(double value, int precision = 2) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(precision);
  out << value;
  return out.str();
}

double micro(double value) { return std::round(value * 1e6) / 1e6; }

}  // namespace

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("traj-draw-import",
                 "Import a path drawn on the floor (CSV or JSON points, an SVG path, a VR controller log) as a "
                 "path stream: root positions and headings evenly spaced along the path.");
  PathInputOptions input;
  PathCleaning cleaning;
  std::string format_name;
  CLI::App& app = tool.app;
  app.add_option("file", tool.options.input, "Drawn path; - is standard input")->excludes(app.get_option("--input"));
  app.add_option("--input-format", format_name, "Input format: csv, json, svg or vr; default: from the content")
      ->check(CLI::IsMember({"csv", "json", "svg", "vr"}));
  app.add_option("--scale", input.scale,
                 "Metres per input unit; default 0.01 for SVG (1 user unit = 1 cm), else 1")
      ->check(cli::positive_number(1e6));
  CLI::Option* smooth = app.add_option("--smooth", cleaning.smooth_sigma,
                                       "Gaussian smoothing along the path against hand tremor, standard deviation "
                                       "in metres; 0 = off; default 0.05, for VR logs 0.2")
                           ->check(cli::number_in(0, 100));
  app.add_option("--spacing", cleaning.spacing, "Distance between output points along the path, metres")
      ->capture_default_str()->check(cli::positive_number(100));
  app.add_option("--max-reach", input.max_reach,
                 "VR logs: skip rays that meet the floor farther than this from the controller, metres")
      ->capture_default_str()->check(cli::positive_number(1e6));

  return tool.run(argc, argv, [&] {
    const std::string where = tool.input_name();
    if (!format_name.empty()) input.format = path_format_from_name(format_name);
    const DrawnStroke stroke = read_drawn_path(cli::read_input(tool.options.input), where, input);
    if (!smooth->count()) cleaning.smooth_sigma = default_smoothing(stroke.format);
    CleanedPath path;
    try {
      path = clean_path(stroke.points, cleaning);
    } catch (const InputError& e) {
      throw e.located(where);
    }

    const bool timed = !stroke.times.empty(), vr = stroke.format == PathFormat::vr;
    const double duration = timed ? stroke.times.back() - stroke.times.front() : 0.0;
    Motion motion = to_path_stream(path);
    nlohmann::ordered_json& info = motion.metadata["traj-draw-import"];
    info = {{"source", where},
            {"input_format", path_format_name(stroke.format)},
            {"length_m", micro(path.length)},
            {"raw_points", stroke.points.size()},
            {"spacing_m", micro(path.spacing)},
            {"smooth_m", cleaning.smooth_sigma}};
    if (timed) info["duration_s"] = micro(duration);
    if (vr) info["skipped_rays"] = stroke.skipped_rays();
    tool.write_motion(motion);

    std::string line = where + " (" + std::string(path_format_name(stroke.format)) + "): " +
                       std::to_string(stroke.points.size()) + " points, stroke " +
                       metres(path_length(stroke.points)) + " m";
    if (timed) line += " in " + metres(duration) + " s";
    if (stroke.pieces > 1) line += ", " + std::to_string(stroke.pieces) + " pieces joined";
    if (vr)
      line += "; " + std::to_string(stroke.skipped_rays()) + " of " + std::to_string(stroke.samples) +
              " rays skipped (" + std::to_string(stroke.rays_missing_floor) + " not pointing down, " +
              std::to_string(stroke.rays_beyond_reach) + " beyond " + metres(input.max_reach, 1) + " m)";
    tool.log(line);
    tool.log(std::to_string(path.distinct_points) + " distinct points in, " + std::to_string(path.points.size()) +
             " out, every " + metres(path.spacing, 4) + " m along " + metres(path.length) + " m" +
             (cleaning.smooth_sigma > 0 ? " smoothed over " + metres(cleaning.smooth_sigma, 3) + " m" : "") +
             (path.closed ? ", closed" : ""));
  });
}
