// footfix: feet pinned to the floor while they stand, hand jitter filtered, on a
// retargeted stream or on joint positions. See footfix(1).
#include "character/footfix.h"
#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "core/text.h"
#include "formats/rig_file.h"

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("footfix", "Remove foot sliding and hand jitter from a motion.", cli::Takes{.joint_map = true});
  FootfixOptions fix;
  CLI::App& app = tool.app;
  app.add_option("motion", tool.options.input, "Motion stream; - is standard input")
      ->excludes(app.get_option("--input"));
  app.add_flag("--detect", fix.detect, "Detect the contacts even when the stream has them");
  cli::add_contact_options(app, fix.contacts);
  app.add_option("--blend", fix.blend_frames, "Frames over which a pinned foot eases in and out")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  app.add_option("--soft-reach", fix.soft_reach,
                 "Metres short of a leg's full reach from which a pinned ankle is eased toward the hip (0: exact)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--floor-height", fix.floor_height,
                 "Metres above its standing height within which a foot next to a stance is on the floor and stands "
                 "(0: off)")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--knee-smoothing", fix.knee_smoothing_hz,
                 "Cutoff of the low-pass filter on the knees' moves, Hz (0: none)")
      ->type_name("HZ")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--hand-window", fix.hand_window, "Frames of the hands' filter window (odd; 1 = off)")
      ->capture_default_str()->check(CLI::Range(1, 99) & CLI::Validator([](std::string& value) {
        return std::stoi(value) % 2 ? std::string() : "the window must be odd, not " + value;
      }, "ODD"));

  return tool.run(argc, argv, [&] {
    const Motion input = tool.read_motion();
    FootfixReport report;
    Motion output;
    try {
      const bool rotations = input.rotations.rows() > 0;
      if (!rotations && !tool.options.joint_map.empty())
        throw UsageError("--joint-map is for a retargeted stream; this one has no rotations");
      std::optional<Rig> rig;
      if (rotations) {
        if (!input.skeleton) throw InputError("a stream with rotations needs its skeleton", "skeleton");
        rig = rig_of_skeleton(*input.skeleton, tool.joint_map(), "skeleton");
      }
      output = footfix(input, rig ? &*rig : nullptr, fix, report);
    } catch (const InputError& error) {
      throw error.located(tool.input_name());
    }
    output.metadata["footfix"] = {{"sliding_before_m_per_s", report.sliding_before},
                                  {"sliding_after_m_per_s", report.sliding_after},
                                  {"contact_runs", report.contact_runs},
                                  {"contacts", report.detected ? "detected" : "the stream's"}};
    tool.write_motion(output);
    tool.log("foot sliding " + shortest(100.0 * report.sliding_before) + " -> " +
             shortest(100.0 * report.sliding_after) + " cm/s over " + std::to_string(report.contact_runs) +
             " contact runs (" + (report.detected ? "detected" : "the stream's contacts") + ")" +
             (report.unreachable_frames ? "; " + std::to_string(report.unreachable_frames) +
                                              " frames with a foot out of the leg's reach (by up to " +
                                              shortest(100.0 * report.largest_miss) + " cm)"
                                        : ""));
  });
}
