// Shared helpers of the NPY and NPZ tests: the committed fixture files
// (tests/fixtures/make_npz_fixtures.py) and the InputError a malformed file must raise.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "core/error.h"

namespace svr::test {

// The bytes of fixture `name`, or "" (a failure) when it is missing.
inline std::string npz_fixture(const std::string& name) {
  std::ifstream in(std::string(SVR_TEST_FIXTURES_DIR) + "/npz/" + name, std::ios::binary);
  EXPECT_TRUE(in) << "missing fixture " << name << ": run tests/fixtures/make_npz_fixtures.py";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The InputError's message, failing the test when `action` does not throw one.
inline std::string input_error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

inline void expect_input_error(const std::function<void()>& action, const std::string& expected_part) {
  const std::string message = input_error_of(action);
  EXPECT_NE(message.find(expected_part), std::string::npos) << "message: " << message;
}

}  // namespace svr::test
