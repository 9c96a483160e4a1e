// synthetic-bvh FOLDER: writes the synthetic labelled data set of formats/synthetic_bvh.h,
// for end-to-end tests that must run without ../shared/data.
#include <cstdio>
#include <exception>

#include "formats/synthetic_bvh.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: synthetic-bvh FOLDER\n");
    return 2;
  }
  try {
    std::printf("%d\n", svr::write_synthetic_dataset(argv[1]));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "synthetic-bvh: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
