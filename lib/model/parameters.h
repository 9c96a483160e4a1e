// The trainable tensors of a model, by canonical name ("steps.3.coupling.input.weight"),
// in creation order: what the model file stores and the optimiser updates.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "model/autodiff.h"

namespace svr {

class ParameterSet {
 public:
  // A new parameter; UsageError when the name is taken.
  ad::Var add(const std::string& name, ad::Matrix initial);
  // nullptr when there is none of that name.
  const ad::Var* find(const std::string& name) const;
  const std::vector<std::pair<std::string, ad::Var>>& all() const { return named_; }
  std::vector<ad::Var> vars() const;
  long num_values() const;

 private:
  std::vector<std::pair<std::string, ad::Var>> named_;
};

}  // namespace svr
