// How strongly the tools tell generation its labels, by name (flow-sample and motion-eval's
// --style-strength and --content-strength), resolved to a model's content indices
// (model/generation.h, LabelStrength).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "kinematics/velocity_design.h"
#include "model/generation.h"

namespace svr {

// How strongly generation is told its labels (model/generation.h, LabelStrength), as the
// tools take it: the style's value, and the content's, for every content or by name. The
// default tells the style at 1.5 and the runs at 2, every other content at 1: along the Xia
// test controls the styles are recognised more often than at 1, and the runs stay runs
// (at 1 the model's runs fall back to walks; examples/models/README.md).
//
// A content faster than the style's walk (a run; its and the walk's speeds are the model's
// cadence, kinematics/gait_clock.h) is told its strength where the frame goes at its pace,
// at least kRunPaceShare of the way from the walk's speed to its own
// (kinematics/velocity_design.h), and less below, down to 1 at the walk's speed: a run
// slowed to a walk's pace (for a corner of a drawn path) is not pushed further from the
// data than the walk would be. A model without a cadence, or without a walk, tells every
// frame its content's strength.
inline constexpr float kMaxLabelStrength = 5.0f;  // the largest strength the tools take
struct LabelStrengths {
  float style = 1.5f;
  float content = 1.0f;  // every content not named
  // Contents told at a strength of their own: the runs at 2.
  std::vector<std::pair<std::string, float>> named = {{std::string(gait_content(Gait::run)), 2.0f}};
  // A named content the model does not have is an error (the user named it), else skipped
  // (the default's run, for a model without runs).
  bool names_required = false;
};

// Sets the content strengths from the text of --content-strength: items C or NAME=C,
// comma-separated, at most one C and each NAME once ("1.2,run=2": runs at 2, the rest at
// 1.2; with no bare C the contents not named are at 1), each C above 0 and at most
// kMaxLabelStrength. Returns what is wrong with `text`, or "" (and then sets `strengths`,
// when given, with its names required).
std::string parse_content_strengths(const std::string& text, LabelStrengths* strengths);
// The same form, of `strengths`' content strengths ("run=2" for the default).
std::string content_strengths_text(const LabelStrengths& strengths);

// The strengths of a model whose contents are `content_names`. Throws InputError for a
// required name the model lacks, listing the model's contents.
LabelStrength resolve(const LabelStrengths& strengths, const std::vector<std::string>& content_names);
// Each of the model's contents with the strength generation tells it (before the fade),
// as the tools' metadata record it: {"jump": 1, ..., "run": 2, ...}.
nlohmann::ordered_json content_strengths_json(const LabelStrengths& strengths,
                                              const std::vector<std::string>& content_names);

}  // namespace svr
