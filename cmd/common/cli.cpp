#include "cmd/common/cli.h"

#include <csignal>
#include <iostream>
#include <new>

#include "cmd/common/output.h"
#include "core/error.h"

namespace svr::cli {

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
  if (takes.seed) app.add_option("--seed", options.seed, "Seed of the random choices")->capture_default_str();
  app.add_flag("-q,--quiet", options.quiet, "No log lines on standard error");
}

int Tool::run(int argc, char** argv, const std::function<void()>& body) {
  std::signal(SIGPIPE, SIG_IGN);  // a closed pipe shows up as EPIPE: see write_output()
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? kSuccess : kUsage;  // --help, --version
    std::cerr << name_ << ": error: " << e.what() << " (see '" << name_ << " --help')\n";
    return kUsage;
  }
  try {
    body();
    return kSuccess;
  } catch (const InputError& e) {
    std::cerr << name_ << ": error: " << e.message() << "\n";
  } catch (const UsageError& e) {
    std::cerr << name_ << ": error: " << e.what() << " (see '" << name_ << " --help')\n";
    return kUsage;
  } catch (const ClosedPipe&) {
    return kSuccess;
  } catch (const std::bad_alloc&) {
    std::cerr << name_ << ": error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error: " << e.what() << "\n";
  }
  return kFailure;
}

void Tool::log(const std::string& message) const {
  if (!options.quiet) std::cerr << name_ << ": " << message << "\n";
}

Motion Tool::read_motion() const {
  const std::string where = options.input == "-" ? "stdin" : options.input;
  return stream::decode(read_input(options.input), where);
}

stream::Encoding Tool::output_encoding() const {
  std::string format = options.format;
  if (format.empty()) {
    const std::string& out = options.output;
    auto ends_with = [&](const char* suffix) {
      const std::string s(suffix);
      return out.size() >= s.size() && out.compare(out.size() - s.size(), s.size(), s) == 0;
    };
    format = ends_with(".npz") ? "npz" : ends_with(".npy") ? "npy" : "json";
  }
  return format == "npz" ? stream::Encoding::npz : format == "npy" ? stream::Encoding::npy
                                                                   : stream::Encoding::json;
}

void Tool::write_motion(const Motion& motion) const {
  const stream::Encoding encoding = output_encoding();
  write_output(options.output, stream::encode(motion, encoding), encoding != stream::Encoding::json);
}

}  // namespace svr::cli
