// velocity-design: a path stream (traj-draw-import) -> the control stream that flow-sample
// reads: the path timed by gait states, with speeds measured from motion capture; or, with
// --build-dictionary, a dataset -> its speed dictionary. See velocity-design(1).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "formats/dataset_file.h"
#include "formats/plan.h"
#include "formats/speed_dictionary_file.h"
#include "kinematics/velocity_design.h"

namespace {

// The plan of --plan (a string, or @FILE for the JSON form), else of --gait.
svr::VelocityPlan read_plan(const std::string& text, const std::string& gait) {
  using namespace svr;
  if (text.empty()) return {PlanSegment{*gait_from_name(gait), "", PlanSegment::Extent::rest, 0.0}};
  if (text.starts_with('@')) return plan::parse_json(cli::read_input(text.substr(1)), text.substr(1));
  return plan::parse(text);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("velocity-design",
                 "Time a drawn path by gait states (idle, walk, run) at speeds measured from motion capture, "
                 "as the control stream of flow-sample; or measure a dataset's speed dictionary.",
                 cli::Takes{.seed = true});
  VelocityOptions design;
  std::string gait = "walk", plan_text, speeds, dataset;
  CLI::App& app = tool.app;
  app.add_option("path", tool.options.input, "Path stream (traj-draw-import); - is standard input")
      ->excludes(app.get_option("--input"));
  CLI::Option* gait_option = app.add_option("--gait", gait, "State along the whole path: walk or run")
                                 ->capture_default_str()
                                 ->check(CLI::IsMember({"walk", "run"}));
  app.add_option("--plan", plan_text,
                 "States along the path, as STATE[@STYLE][:AMOUNT],... (e.g. 'walk:4m,run@proud:6m,idle:1s'), "
                 "or @FILE for a JSON plan")
      ->excludes(gait_option);
  app.add_option("--style", design.style, "Style of the segments that name none")->capture_default_str();
  cli::add_speeds_option(app, speeds);
  app.add_option("--speed-scale", design.speed_scale, "Factor on every segment's speed")
      ->capture_default_str()
      ->check(cli::positive_number(10));
  app.add_option("--speed-variation", design.speed_variation,
                 "Draw each segment's speed around the typical one, this many measured spreads wide "
                 "(seeded by --seed); 0: the typical speed")
      ->capture_default_str()
      ->check(cli::number_in(0, 3));
  CLI::Option* build = app.add_option("--build-dictionary", dataset,
                                      "Measure the speed dictionary of DATASET (bvh-import --dataset) and "
                                      "write it to --output");
  for (const char* name : {"path", "--input", "--gait", "--plan", "--style", "--speeds", "--speed-scale",
                           "--speed-variation", "--seed", "--format"})
    build->excludes(app.get_option(name));

  return tool.run(argc, argv, [&] {
    if (!dataset.empty()) {
      const Dataset data = dataset_file::decode(cli::read_input(dataset), dataset);
      SpeedDictionary dictionary;
      try {
        dictionary = measure_speed_dictionary(data);
        dictionary.validate();  // a dictionary that cannot time a path is not written
      } catch (const InputError& e) {
        throw e.located(dataset);
      }
      dictionary.source = std::filesystem::path(dataset).filename().string();
      cli::write_output(tool.options.output, speed_dictionary_file::encode(dictionary), false);
      tool.log("measured " + std::to_string(dictionary.entries.size()) + " (style, content) pairs of " + dataset +
               ":\n" + summarize(dictionary));
      return;
    }
    const VelocityPlan plan = read_plan(plan_text, gait);
    std::string speeds_path;
    const SpeedDictionary dictionary = cli::load_speeds(speeds, &speeds_path);
    try {
      check_plan_styles(plan, dictionary, design);
    } catch (const InputError& e) {
      throw e.located(speeds_path);
    }
    const Motion path = tool.read_motion();
    design.seed = tool.options.seed;
    VelocityDesign timed;
    try {
      timed = design_velocity(path_from_stream(path), plan, dictionary, design);
    } catch (const InputError& e) {
      throw e.located(tool.input_name());
    }
    nlohmann::ordered_json report = {{"speeds", speeds_path},
                                     {"plan", plan::format(plan)},
                                     {"style", design.style},
                                     {"speed_scale", design.speed_scale},
                                     {"speed_variation", design.speed_variation},
                                     {"seed", design.seed}};
    report.update(describe(timed));
    nlohmann::ordered_json metadata = path.metadata;
    metadata["velocity-design"] = report;
    tool.write_motion(to_control_stream(timed, metadata));
    // Once the stream is written, so that a failure is the one line on standard error.
    auto rounded = [](double v) { return nlohmann::json(std::round(v * 100) / 100).dump(); };
    if (timed.extended) {
      const auto last = std::find_if(timed.segments.rbegin(), timed.segments.rend(),
                                     [](const TimedSegment& s) { return s.plan.gait != Gait::idle; });
      tool.log("the last moving segment, '" + plan::format({last->plan}) + "', goes on to the path's end (" +
               rounded(last->end) + " m, " + rounded(last->end_time - last->start_time) + " s)");
    }
    // What each moving segment averages against its speed: bends, starts and stops slow it;
    // and how much of a run goes at a run's pace.
    for (const TimedSegment& s : timed.segments) {
      const double metres = s.end - s.start, seconds = s.end_time - s.start_time;
      if (s.plan.gait == Gait::idle || !(seconds > 0)) continue;
      const double pace = run_pace_share(timed, s, dictionary);
      tool.log("'" + plan::format({s.plan}) + "' (" + s.style + "): " + rounded(metres) + " m in " +
               rounded(seconds) + " s, " + rounded(metres / seconds) + " m/s on average, its speed " +
               rounded(s.speed) + " m/s" +
               (std::isnan(pace) ? "" : ", at a run's pace " + std::to_string(int(std::lround(100 * pace))) +
                                            "% of its time"));
    }
  });
}
