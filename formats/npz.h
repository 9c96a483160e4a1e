// numpy's .npz format: a ZIP archive of .npy files (formats/npy.h), one per array.
// Reads what np.savez and np.savez_compressed write: entries stored or deflated, ZIP64
// records and extra fields, each entry's CRC-32 checked. Not supported: encryption,
// multi-disk archives, other compression methods, entries not named "*.npy".
// Writes stored entries with a fixed date, so the same arrays give the same bytes.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "formats/npy.h"

namespace svr::npz {

// Name without ".npy", in file order.
using Entries = std::vector<std::pair<std::string, npy::Array>>;

// The ZIP bytes, entries "<name>.npy" stored uncompressed. Throws InputError on a
// repeated name or an array npy::encode refuses.
std::string encode(const Entries& entries);
// Parses .npz bytes; `where` names the source in errors. Throws InputError on anything
// truncated, corrupt or outside the supported subset.
Entries decode(std::string_view bytes, const std::string& where);

// The array of that name, or nullptr.
const npy::Array* find(const Entries& entries, std::string_view name);

// Readers of the project's own archives (model, classifier files). `file` names the kind
// of archive in errors ("model file"), `where` the source. Each throws InputError naming
// the array when it is absent or not as expected.
const npy::Array& need(const Entries& entries, const std::string& name, const std::string& file,
                       const std::string& where);
// A float array of exactly this shape, its values in C order.
std::vector<float> floats(const Entries& entries, const std::string& name, const std::vector<std::size_t>& shape,
                          const std::string& file, const std::string& where);
// An array holding one string, or one integer.
std::string one_string(const Entries& entries, const std::string& name, const std::string& file,
                       const std::string& where);
int one_int(const Entries& entries, const std::string& name, const std::string& file, const std::string& where);

}  // namespace svr::npz
