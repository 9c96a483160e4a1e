// The motion stream: the one format that every tool reads and writes. Specified here and
// in stylevr-motion(5). Version 1.
//
// Three encodings of one set of fields; a reader tells them apart by their first bytes:
//   JSON  '{' (after white space)      the default; readable with jq
//   NPZ   "PK\x03\x04"                 a numpy archive (np.load), one array per field
//   NPY   "\x93NUMPY"                  the positions array alone (frames, joints, 3), float32
//
// JSON fields (all optional but "version"; a key not listed here is an error):
//   "format": "stylevr-motion", "version": 1
//   "fps": frames per second
//   "skeleton": {"joints": [names], "parents": [index, -1 for the root],
//                "offsets": [[x, y, z] per joint, metres, from the parent]}
//   "positions": [[[x, y, z] per joint] per frame]   world, metres
//   "root": [[x, z, yaw] per frame]                 root frame on the floor
//   "displacements": [[dx, dz, dyaw] per frame]     d_0 = [0, 0, 0]
//   "labels": {"style": {"names": [...], "index": [per frame]}, "content": {...}}
//   "contacts": {"joints": [names], "flags": [[0 or 1 per joint] per frame]}
//   "rotations": [[[x, y, z, w] per joint] per frame]   local joint rotations
//   "root_translation": [[x, y, z] per frame]          metres
//   "metadata": {free form, carried through every tool}
// Units, axes and the yaw sign: core/conventions.h.
// Path streams (traj-draw-import): "root" alone, no "fps": points evenly spaced along a path,
// the tangent's heading as yaw; not timed yet (velocity-design times them).
// NPZ arrays: format (str), version (int32), fps (float64), positions (F,J,3), root (F,3),
// displacements (F,3), rotations (F,J,4), root_translation (F,3), all float32;
// skeleton_joints (str, J), skeleton_parents (int32, J), skeleton_offsets (float32, J,3);
// style_names, content_names, contact_joints (str); style, content (int32, F);
// contacts (uint8, F,K); metadata (str, the JSON object).
#pragma once

#include <string>
#include <string_view>

#include "core/motion.h"

namespace svr::stream {

inline constexpr int kVersion = 1;
inline constexpr std::string_view kFormatName = "stylevr-motion";

enum class Encoding { json, npz, npy };

// The encoding of an output: `format` ("json", "npz" or "npy") when not empty, else by the
// path's extension (.npz, .npy), else JSON.
Encoding encoding_for(const std::string& format, const std::string& path);

// By the first bytes; throws InputError when they are none of the three.
Encoding detect(std::string_view bytes, const std::string& where);

// Reads and validates (Motion::validate) a stream.
Motion decode(std::string_view bytes, const std::string& where);

// Writes a stream. NPY needs positions.
std::string encode(const Motion& motion, Encoding encoding);
// The JSON encoding on one line, with its newline: streaming tools (flow-sample --stream)
// write one such stream a frame, as JSON lines.
std::string encode_line(const Motion& motion);

// The fields a tool needs; the error names the missing field and the tool that makes it.
enum class Field { fps, skeleton, positions, root, displacements, style, content, contacts,
                   rotations };
void require(const Motion& motion, std::initializer_list<Field> fields, const std::string& where);

}  // namespace svr::stream
