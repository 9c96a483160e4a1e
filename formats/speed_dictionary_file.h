// The speed dictionary file (kinematics/speed_dictionary.h): JSON, version 1. Written by
// velocity-design --build-dictionary, read by velocity-design --speeds; specified here and
// in velocity-design(1), section SPEED DICTIONARY.
//
//   {"format": "stylevr-speeds", "version": 1,        both required
//    "fps": 30,                                       the measured dataset's frame rate
//    "source": "xia-dataset.npz",                     free text: what was measured
//    "measured": {"contents": ["walk", "run"], "edge_frames": 6, "min_interior_frames": 4,
//                 "turning_percentile": 0.95, "include_test": false,
//                 "include_augmented": false},        how (SpeedDictionaryOptions)
//    "entries": [                                     required, at least one
//      {"style": "angry", "content": "walk",          required, a unique pair
//       "clips": 34, "frames": 1106,                  measured clips and interior frames
//       "speed": 1.2, "speed_spread": 0.27,           m/s: median and robust spread of the
//       "speed_min": 0.6, "speed_max": 1.9,           clips' mean speeds, their extremes
//       "acceleration": 0.7,                          m/s^2: median |dv/dt|
//       "lateral_acceleration": 1.9,                  m/s^2: percentile of v |dyaw/dt|
//       "turning_rate": 1.7,                          rad/s: percentile of |dyaw/dt|
//       "borrowed": ["turning_rate"]},                bounds taken from the content's other
//      ...]}                                          styles (written only when there are)
// In an entry, style, content, speed, acceleration, lateral_acceleration and turning_rate
// are required; speed_spread defaults to 0, speed_min and speed_max to speed, clips and
// frames to 0, borrowed to none. Every other key is optional; a key not listed here is an
// error. The writer puts one entry on a line, sorted by style and content, every number in
// the shortest form that reads back to the same double.
#pragma once

#include <string>
#include <string_view>

#include "kinematics/speed_dictionary.h"

namespace svr::speed_dictionary_file {

inline constexpr int kVersion = 1;
inline constexpr std::string_view kFormatName = "stylevr-speeds";

std::string encode(const SpeedDictionary& dictionary);
// Reads and validates (SpeedDictionary::validate); errors name the place, such as
// "speeds.json: entries[2].speed".
SpeedDictionary decode(std::string_view text, const std::string& where);

}  // namespace svr::speed_dictionary_file
