#include "core/error.h"

namespace svr {

InputError::InputError(const std::string& what, std::string where)
    : std::runtime_error(what), where_(std::move(where)) {}

std::string InputError::message() const {
  return where_.empty() ? std::string(what()) : std::string(what()) + " (" + where_ + ")";
}

InputError InputError::located(const std::string& where) const {
  if (where_.empty()) return InputError(what(), where);
  return InputError(what(), where + ": " + where_);
}

}  // namespace svr
