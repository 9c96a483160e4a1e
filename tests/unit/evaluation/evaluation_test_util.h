// Shared data of the evaluation tests: the synthetic labelled clips (formats/synthetic_bvh.h)
// as a dataset, and the tiny model fixture trained on them.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

#include "formats/bvh_import.h"
#include "formats/model_file.h"
#include "formats/synthetic_bvh.h"

namespace svr::test {

// The 18 synthetic clips (3 styles, walk and run), 30% of each style's clips for test (two
// of six), so that the silhouette and the real pairs of one style and content exist.
inline const Dataset& synthetic_dataset() {
  static const Dataset dataset = [] {
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("svr-evaluation-test-" + std::to_string(::getpid()));
    write_synthetic_dataset(folder.string());
    std::string split;
    DatasetOptions options;
    options.test_fraction = 0.3;
    const Dataset built = build_dataset(import_folder(folder.string(), ImportOptions{}, "", options, split), options);
    std::filesystem::remove_all(folder);
    return built;
  }();
  return dataset;
}

inline LoadedModel tiny_model() {
  const std::string path = std::string(SVR_TEST_FIXTURES_DIR) + "/model/tiny.npz";
  std::ifstream in(path, std::ios::binary);
  return model_file::decode(std::string(std::istreambuf_iterator<char>(in), {}), path);
}

}  // namespace svr::test
