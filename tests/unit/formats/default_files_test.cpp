#include "formats/default_files.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.h"

namespace svr {
namespace {

const DefaultFile kModel{"model", "--model", "SVR_TEST_DEFAULT_MODEL", "default.npz"};

TEST(DefaultFiles, TheOptionThenTheEnvironmentThenTheRepositorysFile) {
  ::unsetenv("SVR_TEST_DEFAULT_MODEL");
  EXPECT_EQ(find_default_file("mine.npz", kModel), "mine.npz");
  ::setenv("SVR_TEST_DEFAULT_MODEL", "env.npz", 1);
  EXPECT_EQ(find_default_file("mine.npz", kModel), "mine.npz");
  EXPECT_EQ(find_default_file("", kModel), "env.npz");
  ::setenv("SVR_TEST_DEFAULT_MODEL", "", 1);  // empty counts as unset
  // The test binary is not installed: the build tree's examples/models has the file.
  const std::filesystem::path found = find_default_file("", kModel);
  EXPECT_TRUE(std::filesystem::equivalent(found, std::filesystem::path(SVR_SOURCE_DIR) / "examples/models/default.npz"));
  EXPECT_TRUE(std::filesystem::equivalent(find_speeds(""), std::filesystem::path(SVR_SOURCE_DIR) /
                                                               "examples/models/default.speeds.json"));
  ::unsetenv("SVR_TEST_DEFAULT_MODEL");
}

TEST(DefaultFiles, NoneFoundSaysWhatToGiveAndWhereItLooked) {
  ::unsetenv("SVR_TEST_NONE");
  try {
    find_default_file("", {"thing", "--thing", "SVR_TEST_NONE", "no-such-file.npz"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("no thing: give --thing or set SVR_TEST_NONE"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("examples/models/no-such-file.npz"), std::string::npos) << e.message();
  }
}

}  // namespace
}  // namespace svr
