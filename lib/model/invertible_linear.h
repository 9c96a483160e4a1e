// Glow's invertible 1x1 map in LU form: y = x W with W = P L U, P a fixed permutation, L
// unit lower triangular, U upper triangular with diagonal sign * exp(log_diagonal), sign
// fixed. Initialised from a seeded random rotation; log|det W| = sum(log_diagonal).
#pragma once

#include <cstdint>

#include "model/parameters.h"

namespace svr {

class InvertibleLinear {
 public:
  InvertibleLinear(ParameterSet& parameters, const std::string& prefix, int size, std::uint64_t seed);

  ad::Var forward(const ad::Var& x, ad::Var& log_det) const;  // log_det: rows x 1
  // `inverse_matrix`, when given, is W^-1 computed before (generation reuses it per frame).
  ad::Var inverse(const ad::Var& y, const ad::Matrix* inverse_matrix = nullptr) const;
  // W itself, for initialisation of what follows, and its inverse.
  ad::Matrix matrix() const;
  ad::Matrix inverse_matrix() const;

 private:
  ad::Var weight() const;
  ad::Var lower_, upper_, log_diagonal_;  // lower, upper: size x size (masked); log_diagonal: 1 x size
  ad::Matrix permutation_, sign_, lower_mask_, upper_mask_, identity_;
};

}  // namespace svr
