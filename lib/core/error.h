// The typed errors of the toolkit. Readers and tools throw them; numeric kernels validate
// their arguments once, at the boundary, and do not throw afterwards. One catch per
// process (cmd/common/cli.h) turns them into "TOOL: error: WHAT (WHERE)" on stderr and the
// exit code of the table in man/stylevr.7.
#pragma once

#include <stdexcept>
#include <string>

namespace svr {

// Bad input data or a failure while running (exit code 1). `where` names the place:
// a file, "file:line", a frame, a field ("positions[12]"), or is empty.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what, std::string where = {});
  const std::string& where() const { return where_; }
  // "what (where)", or "what" when there is no place.
  std::string message() const;
  // The same error with a place, for a caller that knows the file the callee did not.
  InputError located(const std::string& where) const;

 private:
  std::string where_;
};

// Options that contradict each other or cannot be honoured (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace svr
