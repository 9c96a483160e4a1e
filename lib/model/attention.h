// Multi-head causal local self-attention over the frames of each sequence, written with the
// autodiff ops: frame t of a sequence attends frames t - window .. t of the same sequence,
// with the scores q_t . k_j / sqrt(head_width) + position_bias[h, min(t - j, last column)].
// Cost is O(rows x (window + 1) x width), not O(rows^2).
#pragma once

#include "model/autodiff.h"

namespace svr {

// q, k, v: (sequences x frames_per_sequence) x (heads x head_width), sequence-major rows.
// position_bias: heads x (number of offsets it has biases for).
ad::Var local_attention(const ad::Var& q, const ad::Var& k, const ad::Var& v, const ad::Var& position_bias,
                        int frames_per_sequence, int heads, int window);

}  // namespace svr
