// Where the tests find the shared mocap data (../shared/data next to the project, not
// committed): $STYLEVR_DATA when set, else the build's SVR_SHARED_DATA_DIR.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace svr::test {

// The data directory, or "" when it does not exist (callers then GTEST_SKIP()).
inline std::string shared_data_dir() {
  std::string dir;
  if (const char* from_env = std::getenv("STYLEVR_DATA"); from_env && *from_env) {
    dir = from_env;
  } else {
#ifdef SVR_SHARED_DATA_DIR
    dir = SVR_SHARED_DATA_DIR;
#endif
  }
  std::error_code error;
  if (dir.empty() || !std::filesystem::is_directory(dir, error)) return {};
  return dir;
}

}  // namespace svr::test
