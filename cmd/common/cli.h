// The command-line layer shared by every tool: the common options (declared once, here),
// the exit codes, error reporting and logging. A tool's main declares its own options on
// the CLI::App, then hands its body to run():
//
//   int main(int argc, char** argv) {
//     svr::cli::Tool tool("bvh-import", "Import BVH motion capture as a motion stream");
//     ... tool.app.add_option(...) ...
//     return tool.run(argc, argv, [&] { ... });
//   }
//
// Exit codes (man/stylevr.7): 0 success (also when a reader closes the output pipe early),
// 1 bad input or a failure while running, 2 usage error. Errors are one line on stderr:
// "TOOL: error: WHAT (WHERE)".
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/motion.h"
#include "formats/default_files.h"
#include "formats/joint_map.h"
#include "formats/model_file.h"
#include "kinematics/contacts.h"
#include "formats/motion_stream.h"
#include "kinematics/speed_dictionary.h"
#include "synthesis/label_strengths.h"

namespace svr::cli {

enum ExitCode : int { kSuccess = 0, kFailure = 1, kUsage = 2 };

struct CommonOptions {
  std::string input = "-";
  std::string output = "-";
  std::string format;  // json, npz, npy; empty: from the output's extension, else json
  bool quiet = false;
  std::uint64_t seed = 0;
  std::string model;   // empty: $STYLEVR_MODEL, else the default model (see find_model)
  std::string joint_map;  // a built-in map's name or a JSON file; empty: detect
};

// Which of the common options a tool takes (-h, --version and -q always).
struct Takes {
  bool input = true;
  bool output = true;
  bool format = true;
  bool seed = false;
  bool model = false;
  bool joint_map = false;
};

// --speeds: the speed dictionary (found as formats/default_files.h says).
void add_speeds_option(CLI::App& app, std::string& speeds);
// The dictionary of find_speeds(option), read and checked; `path`, when given, gets its file.
SpeedDictionary load_speeds(const std::string& option, std::string* path = nullptr);

// Option checks with messages that quote the value and say the accepted form.
CLI::Validator positive_number(double upper);  // 0 < value <= upper
CLI::Validator number_in(double lower, double upper);  // lower <= value <= upper
CLI::Validator seed_value();  // a decimal whole number that fits 64 bits, not wrapped or clamped

// --latent-correlation: an AR(1) of consecutive latents instead of the model's latent process.
void add_latent_correlation_option(CLI::App& app, std::optional<float>& correlation, const std::string& prefix = {});

// --style-strength and --content-strength: how strongly generation is told its labels
// (synthesis/label_strengths.h, LabelStrengths); the content's as C, NAME=C or both.
void add_label_strength_options(CLI::App& app, LabelStrengths& strength, const std::string& prefix = {});
// --smooth: the cutoff of the low-pass filter on generated poses (synthesis/synthesis.h).
void add_smoothing_option(CLI::App& app, double& cutoff_hz, const std::string& prefix = {});
// --out-of-step: each take's gait clock starts at a phase of its own (synthesis/synthesis.h).
void add_out_of_step_option(CLI::App& app, bool& out_of_step, const std::string& prefix = {});

// --contact-speed and --contact-height, the thresholds of foot contact detection.
void add_contact_options(CLI::App& app, ContactOptions& contacts);

class Tool {
 public:
  Tool(std::string name, const std::string& description, Takes takes = {});

  // Parses argv and runs body, turning every error into its message and exit code.
  int run(int argc, char** argv, const std::function<void()>& body);

  // A line on stderr unless --quiet: "TOOL: message".
  void log(const std::string& message) const;

  // The motion stream from --input (or stdin), and the input's name for messages.
  Motion read_motion() const;
  std::string input_name() const;
  // Writes the motion atomically to `path` (default --output), in the encoding of --format
  // or else of the path's extension.
  void write_motion(const Motion& motion, const std::string& path = {}) const;
  stream::Encoding output_encoding(const std::string& path = {}) const;
  // The model of find_model(--model), loaded and checked.
  LoadedModel load_model() const;
  // The map of --joint-map (built-in or read from its file), or null when not given.
  const JointMap* joint_map();

  const std::string& name() const { return name_; }

  CLI::App app;
  CommonOptions options;

 private:
  std::string name_;
  std::optional<JointMap> joint_map_;
};

}  // namespace svr::cli
