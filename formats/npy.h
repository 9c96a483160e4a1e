// numpy's .npy format (numpy.lib.format), the subset that holds plain numeric and text
// arrays: C-order arrays of float32, float64, int32, int64, uint8, bool and fixed-width
// unicode ('<U<n>'). Reads format versions 1.0, 2.0 and 3.0, little- or big-endian
// (big-endian is byte-swapped to little-endian); writes version 1.0 (2.0 when the header
// needs it) byte for byte as np.save does. Not supported: Fortran order, object arrays,
// structured dtypes, other element types.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace svr::npy {

// unicode = numpy '<U<n>': fixed width, UTF-32, NUL-padded.
enum class DType { float32, float64, int32, int64, uint8, bool8, unicode };

struct Array {
  DType dtype = DType::float32;
  std::vector<std::size_t> shape;   // C order; empty shape = a 0-d scalar
  std::size_t string_width = 0;     // characters per element, for DType::unicode only
  std::vector<unsigned char> data;  // little-endian, C order, the raw element bytes

  std::size_t num_elements() const;

  // Builders: `values` holds the product of `shape` elements.
  static Array from_float32(const float* values, std::vector<std::size_t> shape);
  static Array from_float64(const double* values, std::vector<std::size_t> shape);
  static Array from_int32(const std::int32_t* values, std::vector<std::size_t> shape);
  static Array from_uint8(const std::uint8_t* values, std::vector<std::size_t> shape);
  // A 1-d '<U<w>' array, w the longest value in characters (at least 1). Throws
  // InputError on invalid UTF-8.
  static Array from_strings(const std::vector<std::string>& utf8_values);
  // A 0-d '<U<n>' scalar, what np.array("...") gives.
  static Array from_string(const std::string& utf8);

  // Readers: convert any numeric dtype to the asked type. Throw InputError(what, where)
  // for a string array or a value that does not fit (a non-integral or out-of-range
  // value asked as int32, a finite value beyond float32's range).
  std::vector<float> to_float32(const std::string& where) const;
  std::vector<double> to_float64(const std::string& where) const;
  std::vector<std::int32_t> to_int32(const std::string& where) const;
  // Unicode arrays only: UTF-32 to UTF-8, trailing NULs stripped.
  std::vector<std::string> to_strings(const std::string& where) const;
};

// The .npy bytes of `array`. Throws InputError when its data size does not match its
// shape and dtype.
std::string encode(const Array& array);
// Parses .npy bytes; `where` names the source in errors. Throws InputError on anything
// malformed, truncated, followed by extra bytes, or outside the supported subset.
Array decode(std::string_view bytes, const std::string& where);

// A shape as Python writes it, for messages: "()", "(3,)", "(3, 21, 3)".
std::string shape_text(const std::vector<std::size_t>& shape);

}  // namespace svr::npy
