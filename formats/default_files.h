// Where the toolkit's default data files are found: the model (flow-sample, flow-transfer,
// motion-eval), the speed dictionary (velocity-design, motion-eval's designed paths) and the
// classifiers (motion-eval). Each is the tool's option when given, else an environment
// variable, else FILE installed beside the binary (BINDIR/../share/stylevr/models/FILE) or,
// in a build tree, the repository's examples/models/FILE.
#pragma once

#include <string>

namespace svr {

struct DefaultFile {
  std::string what;         // for the message: "model"
  std::string option;       // "--model"
  std::string environment;  // "STYLEVR_MODEL"
  std::string file_name;    // "default.npz"
};

// The file to read: `option` when not empty, else $environment, else the first installed
// default that exists. Throws InputError naming where it looked when there is none.
std::string find_default_file(const std::string& option, const DefaultFile& file);

// --model, else $STYLEVR_MODEL, else default.npz.
std::string find_model(const std::string& option);
// --speeds, else $STYLEVR_SPEEDS, else default.speeds.json.
std::string find_speeds(const std::string& option);
// --classifiers, else $STYLEVR_CLASSIFIERS, else default.classifiers.npz.
std::string find_classifiers(const std::string& option);

}  // namespace svr
