// Velocity-design plans (kinematics/velocity_design.h): the gait states along a path, as
// a command-line string or a JSON file. Both are documented in velocity-design(1).
//
// String form:  SEGMENT[,SEGMENT...]   with   SEGMENT = STATE[@STYLE][:AMOUNT]
//   STATE   idle, walk or run
//   STYLE   a style of the speed dictionary; default: velocity-design --style
//   AMOUNT  a distance along the path in metres (4m, 2.5m), a duration in seconds (3s),
//           or rest (the rest of the path; the same as no amount)
//   e.g. "walk:4m,run@proud:6m,walk:rest,idle:1s". White space around the parts is allowed.
//
// JSON form:
//   {"segments": [{"state": "walk", "style": "old", "distance": 4},
//                 {"state": "run", "duration": 2.5},
//                 {"state": "walk"},                        no distance nor duration: rest
//                 {"state": "idle", "duration": 1}]}
//   "style" is optional; a segment has at most one of "distance" (m) and "duration" (s);
//   a key not listed here is an error.
//
// Both readers check the plan's structure with plan_problem() as well.
#pragma once

#include <string>
#include <string_view>

#include "kinematics/velocity_design.h"

namespace svr::plan {

// The string form. Throws UsageError (it is an option's value) quoting the plan and the
// offending segment and showing the expected form.
VelocityPlan parse(std::string_view text);

// The JSON form. Throws InputError naming the place, such as "plan.json: segments[1].state".
VelocityPlan parse_json(std::string_view text, const std::string& where);

// The string form of a plan, with 'rest' written out: parse(format(p)) == p.
std::string format(const VelocityPlan& plan);

}  // namespace svr::plan
