#include "model/parameters.h"

#include "core/error.h"

namespace svr {

ad::Var ParameterSet::add(const std::string& name, ad::Matrix initial) {
  if (find(name)) throw UsageError("parameter '" + name + "' is defined twice");
  named_.emplace_back(name, ad::parameter(std::move(initial)));
  return named_.back().second;
}

const ad::Var* ParameterSet::find(const std::string& name) const {
  for (const auto& [key, var] : named_)
    if (key == name) return &var;
  return nullptr;
}

std::vector<ad::Var> ParameterSet::vars() const {
  std::vector<ad::Var> out;
  for (const auto& entry : named_) out.push_back(entry.second);
  return out;
}

long ParameterSet::num_values() const {
  long total = 0;
  for (const auto& entry : named_) total += entry.second.value().size();
  return total;
}

}  // namespace svr
