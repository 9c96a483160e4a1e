#include "cmd/common/cli.h"

#include <charconv>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <new>

#include "cmd/common/output.h"
#include "core/error.h"
#include "core/text.h"
#include "formats/speed_dictionary_file.h"

namespace svr::cli {

namespace {

CLI::Validator bounded(double lower, bool lower_open, double upper) {
  const std::string form = (lower_open ? "a number above " : "a number from ") + CLI::detail::to_string(lower) +
                           (lower_open ? ", at most " : " to ") + CLI::detail::to_string(upper);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number; expected " + form;
        if (!(lower_open ? value > lower : value >= lower) || !(value <= upper))
          return "'" + text + "' is out of range; expected " + form;
        return {};
      },
      form);
}

}  // namespace

CLI::Validator seed_value() {
  static const std::string form = "a whole number from 0 to " + std::to_string(std::numeric_limits<std::uint64_t>::max());
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, error] = std::from_chars(text.data(), end, value);
        if (text.empty() || error != std::errc() || stop != end) return "'" + text + "' is not " + form;
        return {};
      },
      form);
}

void add_speeds_option(CLI::App& app, std::string& speeds) {
  app.add_option("--speeds", speeds, "Speed dictionary; default $STYLEVR_SPEEDS, else the default dictionary");
}

void add_latent_correlation_option(CLI::App& app, std::optional<float>& correlation, const std::string& prefix) {
  std::string text = "correlation of consecutive frames' latents (0: independent draws) instead of the model's "
                     "latent process";
  if (prefix.empty()) text[0] = 'C';
  app.add_option_function<float>("--latent-correlation", [&correlation](float value) { correlation = value; },
                                 prefix + text)
      ->type_name("RHO")
      ->check(number_in(0, 0.999));
}

void add_label_strength_options(CLI::App& app, LabelStrengths& strength, const std::string& prefix) {
  const std::string tail = " one-hot in the model's condition (1: as trained; above 1: more of the label)";
  std::string style = "value of the style" + tail,
              content = "value of each content's" + tail + ": C for every content, NAME=C for one, or both, "
                        "comma-separated; unnamed contents at 1 unless a C says";
  if (prefix.empty()) style[0] = content[0] = 'V';
  app.add_option("--style-strength", strength.style, prefix + style)
      ->type_name("S")->capture_default_str()->check(positive_number(kMaxLabelStrength));
  app.add_option_function<std::string>("--content-strength",
                                       [&strength](const std::string& text) { parse_content_strengths(text, &strength); },
                                       prefix + content)
      ->type_name("C|NAME=C,...")
      ->default_str(content_strengths_text(LabelStrengths{}))
      ->check(CLI::Validator([](std::string& text) { return parse_content_strengths(text, nullptr); }, ""));
}

void add_smoothing_option(CLI::App& app, double& cutoff_hz, const std::string& prefix) {
  std::string text = "cutoff of the low-pass filter on the generated poses, Hz (0: none)";
  if (prefix.empty()) text[0] = 'C';
  app.add_option("--smooth", cutoff_hz, prefix + text)->type_name("HZ")->capture_default_str()->check(number_in(0, 14));
}

void add_out_of_step_option(CLI::App& app, bool& out_of_step, const std::string& prefix) {
  std::string text = "each take starts its step cycle at a phase of its own, drawn from its seed, so that takes "
                     "step apart";
  if (prefix.empty()) text[0] = 'E';
  app.add_flag("--out-of-step", out_of_step, prefix + text);
}

SpeedDictionary load_speeds(const std::string& option, std::string* path) {
  const std::string file = find_speeds(option);
  if (path) *path = file;
  return speed_dictionary_file::decode(read_input(file), file);
}

CLI::Validator positive_number(double upper) { return bounded(0.0, true, upper); }
CLI::Validator number_in(double lower, double upper) { return bounded(lower, false, upper); }

Tool::Tool(std::string name, const std::string& description, Takes takes)
    : app(description, name), name_(std::move(name)) {
  app.set_version_flag("--version", name_ + " (StyleVR toolkit) " SVR_VERSION);
  if (takes.input) {
    app.add_option("-i,--input", options.input, "Input file; - is standard input")
        ->capture_default_str();
  }
  if (takes.output) {
    app.add_option("-o,--output", options.output, "Output file, written atomically; - is standard output")
        ->capture_default_str();
  }
  if (takes.format) {
    app.add_option("--format", options.format,
                   "Output encoding: json, npz or npy (positions only); default from the "
                   "output's extension, else json")
        ->check(CLI::IsMember({"json", "npz", "npy"}));
  }
  if (takes.seed)
    app.add_option("--seed", options.seed, "Seed of the random choices")->capture_default_str()->check(seed_value());
  if (takes.model)
    app.add_option("-m,--model", options.model,
                   "Model file; default $STYLEVR_MODEL, else the default model");
  if (takes.joint_map)
    app.add_option("--joint-map", options.joint_map,
                   "Joint map: a built-in name (cmu, bandai-namco) or a JSON file; default: the "
                   "built-in map whose joints the skeleton has");
  app.add_flag("-q,--quiet", options.quiet, "No log lines on standard error");
}

void add_contact_options(CLI::App& app, ContactOptions& contacts) {
  app.add_option("--contact-speed", contacts.max_speed, "Foot contact: highest speed of a planted foot joint, m/s")
      ->capture_default_str()
      ->check(number_in(0, 100));
  app.add_option("--contact-height", contacts.max_height,
                 "Foot contact: highest height of a planted foot joint above its standing height "
                 "(its 5% height quantile), m")
      ->capture_default_str()
      ->check(number_in(0, 10));
  app.add_option("--contact-hold-speed", contacts.hold_speed,
                 "Foot contact: once planted, a foot joint stays in contact while slower than this, m/s "
                 "(0: no hold)")
      ->capture_default_str()
      ->check(number_in(0, 100));
}

const JointMap* Tool::joint_map() {
  if (options.joint_map.empty()) return nullptr;
  if (const JointMap* builtin = builtin_joint_map(options.joint_map)) return builtin;
  if (!joint_map_) joint_map_ = read_joint_map_file(options.joint_map);
  return &*joint_map_;
}

int Tool::run(int argc, char** argv, const std::function<void()>& body) {
  std::signal(SIGPIPE, SIG_IGN);  // a closed pipe shows up as EPIPE: see write_output()
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? kSuccess : kUsage;  // --help, --version
    std::cerr << name_ << ": error: " << printable_line(e.what()) << " (see '" << name_ << " --help')\n";
    return kUsage;
  }
  try {
    body();
    return kSuccess;
  } catch (const InputError& e) {
    std::cerr << name_ << ": error: " << printable_line(e.message()) << "\n";
  } catch (const UsageError& e) {
    std::cerr << name_ << ": error: " << printable_line(e.what()) << " (see '" << name_ << " --help')\n";
    return kUsage;
  } catch (const ClosedPipe&) {
    return kSuccess;
  } catch (const std::bad_alloc&) {
    std::cerr << name_ << ": error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error: " << printable_line(e.what()) << "\n";
  }
  return kFailure;
}

void Tool::log(const std::string& message) const {
  if (!options.quiet) std::cerr << name_ << ": " << message << "\n";
}

std::string Tool::input_name() const { return options.input == "-" ? "stdin" : options.input; }

Motion Tool::read_motion() const { return stream::decode(read_input(options.input), input_name()); }

stream::Encoding Tool::output_encoding(const std::string& path) const {
  return stream::encoding_for(options.format, path.empty() ? options.output : path);
}

LoadedModel Tool::load_model() const {
  const std::string path = find_model(options.model);
  return model_file::decode(read_input(path), path);
}

void Tool::write_motion(const Motion& motion, const std::string& path) const {
  const stream::Encoding encoding = output_encoding(path);
  write_output(path.empty() ? options.output : path, stream::encode(motion, encoding),
               encoding != stream::Encoding::json);
}

}  // namespace svr::cli
