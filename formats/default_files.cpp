#include "formats/default_files.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/error.h"

namespace svr {

std::string find_default_file(const std::string& option, const DefaultFile& file) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv(file.environment.c_str()); env && *env) return env;
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path binary = fs::read_symlink("/proc/self/exe", error);
  std::vector<fs::path> candidates;
  if (!error) candidates.push_back(binary.parent_path().parent_path() / "share/stylevr/models" / file.file_name);
  candidates.push_back(fs::path(SVR_SOURCE_DIR) / "examples/models" / file.file_name);
  std::string looked;
  for (const fs::path& candidate : candidates) {
    if (fs::is_regular_file(candidate, error)) return candidate.string();
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw InputError("no " + file.what + ": give " + file.option + " or set " + file.environment,
                   "looked for " + looked);
}

std::string find_model(const std::string& option) {
  return find_default_file(option, {"model", "--model", "STYLEVR_MODEL", "default.npz"});
}

std::string find_speeds(const std::string& option) {
  return find_default_file(option, {"speed dictionary", "--speeds", "STYLEVR_SPEEDS", "default.speeds.json"});
}

std::string find_classifiers(const std::string& option) {
  return find_default_file(option, {"classifier file", "--classifiers", "STYLEVR_CLASSIFIERS", "default.classifiers.npz"});
}

}  // namespace svr
