#include "formats/npy.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

#include "core/error.h"

namespace svr::npy {
namespace {

constexpr std::string_view kMagic = "\x93NUMPY";
constexpr std::size_t kAlignment = 64;
// np.save pads the header with this many digits' room to grow the first axis in place.
constexpr std::size_t kGrowthAxisMaxDigits = 21;
constexpr std::size_t kMaxDimensions = 64;
constexpr std::size_t kMaxQuoted = 160;
constexpr const char* kAcceptedDtypes = "<f4 <f8 <i4 <i8 |u1 |b1 <U<n> (or big-endian '>')";
constexpr const char* kHeaderExample =
    "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }";

template <typename T>
T load_little_endian(const unsigned char* bytes) {
  unsigned char ordered[sizeof(T)];
  std::memcpy(ordered, bytes, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(ordered, ordered + sizeof(T));
  T value;
  std::memcpy(&value, ordered, sizeof(T));
  return value;
}

template <typename T>
void store_little_endian(T value, unsigned char* bytes) {
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
}

// `text` between `delimiter`s, non-printable bytes escaped, cut after kMaxQuoted bytes.
std::string quoted(std::string_view text, char delimiter = '\'') {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(1, delimiter);
  for (std::size_t i = 0; i < text.size() && i < kMaxQuoted; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  if (text.size() > kMaxQuoted) out += "...";
  out += delimiter;
  return out;
}

std::optional<std::size_t> multiply_checked(std::size_t a, std::size_t b) {
  if (b != 0 && a > std::numeric_limits<std::size_t>::max() / b) return std::nullopt;
  return a * b;
}

std::optional<std::size_t> element_size(DType dtype, std::size_t string_width) {
  switch (dtype) {
    case DType::float32:
    case DType::int32:
      return 4;
    case DType::float64:
    case DType::int64:
      return 8;
    case DType::uint8:
    case DType::bool8:
      return 1;
    case DType::unicode:
      return multiply_checked(string_width, 4);
  }
  return std::nullopt;
}

std::optional<std::size_t> byte_count(const std::vector<std::size_t>& shape, DType dtype,
                                      std::size_t string_width) {
  std::optional<std::size_t> count = element_size(dtype, string_width);
  for (std::size_t dimension : shape) {
    if (!count) break;
    count = multiply_checked(*count, dimension);
  }
  return count;
}

std::string descr_of(DType dtype, std::size_t string_width) {
  switch (dtype) {
    case DType::float32:
      return "<f4";
    case DType::float64:
      return "<f8";
    case DType::int32:
      return "<i4";
    case DType::int64:
      return "<i8";
    case DType::uint8:
      return "|u1";
    case DType::bool8:
      return "|b1";
    case DType::unicode:
      return "<U" + std::to_string(string_width);
  }
  return "?";
}

const char* name_of(DType dtype) {
  switch (dtype) {
    case DType::float32:
      return "float32";
    case DType::float64:
      return "float64";
    case DType::int32:
      return "int32";
    case DType::int64:
      return "int64";
    case DType::uint8:
      return "uint8";
    case DType::bool8:
      return "bool";
    case DType::unicode:
      return "unicode";
  }
  return "?";
}

void check_data_size(const Array& array, const std::string& where) {
  const std::optional<std::size_t> needed =
      byte_count(array.shape, array.dtype, array.string_width);
  if (!needed || *needed != array.data.size()) {
    throw InputError("array data has " + std::to_string(array.data.size()) + " bytes, shape " +
                         shape_text(array.shape) + " of " +
                         quoted(descr_of(array.dtype, array.string_width)) + " needs " +
                         (needed ? std::to_string(*needed) : std::string("more than exist")),
                     where);
  }
}

template <typename T>
std::string number_text(T value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "True" : "False";
  } else {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
  }
}

// Calls convert(index, value) with each element as its C++ type, collecting the results.
template <typename Out, typename Convert>
std::vector<Out> convert_numbers(const Array& array, const std::string& where, const char* target,
                                 Convert convert) {
  if (array.dtype == DType::unicode) {
    throw InputError("a string array (" + quoted(descr_of(array.dtype, array.string_width)) +
                         ") cannot be read as " + target,
                     where);
  }
  check_data_size(array, where);
  const std::size_t count = array.num_elements();
  const unsigned char* bytes = array.data.data();
  std::vector<Out> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    switch (array.dtype) {
      case DType::float32:
        out.push_back(convert(i, load_little_endian<float>(bytes + 4 * i)));
        break;
      case DType::float64:
        out.push_back(convert(i, load_little_endian<double>(bytes + 8 * i)));
        break;
      case DType::int32:
        out.push_back(convert(i, load_little_endian<std::int32_t>(bytes + 4 * i)));
        break;
      case DType::int64:
        out.push_back(convert(i, load_little_endian<std::int64_t>(bytes + 8 * i)));
        break;
      case DType::uint8:
        out.push_back(convert(i, bytes[i]));
        break;
      case DType::bool8:
        out.push_back(convert(i, bytes[i] != 0));
        break;
      case DType::unicode:
        break;
    }
  }
  return out;
}

// Appends the UTF-32 code points of `text`; false when it is not valid UTF-8.
bool append_utf32(std::string_view text, std::u32string& out) {
  for (std::size_t i = 0; i < text.size();) {
    const auto lead = static_cast<unsigned char>(text[i]);
    std::size_t length = 1;
    char32_t code_point = lead;
    char32_t minimum = 0;
    if (lead >= 0x80) {
      if ((lead & 0xe0) == 0xc0) {
        length = 2, code_point = lead & 0x1f, minimum = 0x80;
      } else if ((lead & 0xf0) == 0xe0) {
        length = 3, code_point = lead & 0x0f, minimum = 0x800;
      } else if ((lead & 0xf8) == 0xf0) {
        length = 4, code_point = lead & 0x07, minimum = 0x10000;
      } else {
        return false;
      }
      if (length > text.size() - i) return false;
      for (std::size_t k = 1; k < length; ++k) {
        const auto next = static_cast<unsigned char>(text[i + k]);
        if ((next & 0xc0) != 0x80) return false;
        code_point = (code_point << 6) | (next & 0x3f);
      }
      if (code_point < minimum || code_point > 0x10ffff ||
          (code_point >= 0xd800 && code_point <= 0xdfff)) {
        return false;
      }
    }
    out += code_point;
    i += length;
  }
  return true;
}

bool append_utf8(char32_t code_point, std::string& out) {
  if (code_point > 0x10ffff || (code_point >= 0xd800 && code_point <= 0xdfff)) return false;
  if (code_point < 0x80) {
    out += static_cast<char>(code_point);
  } else if (code_point < 0x800) {
    out += static_cast<char>(0xc0 | (code_point >> 6));
    out += static_cast<char>(0x80 | (code_point & 0x3f));
  } else if (code_point < 0x10000) {
    out += static_cast<char>(0xe0 | (code_point >> 12));
    out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (code_point & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (code_point >> 18));
    out += static_cast<char>(0x80 | ((code_point >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((code_point >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (code_point & 0x3f));
  }
  return true;
}

std::u32string utf32_of(const std::string& utf8, std::size_t index) {
  std::u32string code_points;
  if (!append_utf32(utf8, code_points)) {
    throw InputError("string " + std::to_string(index) +
                     " is not valid UTF-8: " + quoted(utf8, '"'));
  }
  return code_points;
}

Array unicode_array(const std::vector<std::u32string>& values, std::vector<std::size_t> shape) {
  Array array;
  array.dtype = DType::unicode;
  array.shape = std::move(shape);
  array.string_width = 1;
  for (const std::u32string& value : values)
    array.string_width = std::max(array.string_width, value.size());
  array.data.assign(values.size() * array.string_width * 4, 0);
  for (std::size_t i = 0; i < values.size(); ++i) {
    unsigned char* element = array.data.data() + i * array.string_width * 4;
    for (std::size_t k = 0; k < values[i].size(); ++k) {
      store_little_endian(static_cast<std::uint32_t>(values[i][k]), element + 4 * k);
    }
  }
  return array;
}

template <typename T>
Array numeric_array(DType dtype, const T* values, std::vector<std::size_t> shape) {
  Array array;
  array.dtype = dtype;
  array.shape = std::move(shape);
  const std::size_t count = array.num_elements();
  array.data.resize(count * sizeof(T));
  for (std::size_t i = 0; i < count; ++i)
    store_little_endian(values[i], array.data.data() + i * sizeof(T));
  return array;
}

struct Header {
  DType dtype = DType::float32;
  std::size_t string_width = 0;
  bool big_endian = false;
  bool fortran_order = false;
  std::vector<std::size_t> shape;
};

// The header is a Python dict literal; this reads the subset np.save writes (in any key
// order, with either quote style, Python 2's "3L" integers) and nothing more.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& where) : text_(text), where_(where) {}

  Header parse() {
    Header header;
    std::string descr;
    bool seen_descr = false, seen_fortran_order = false, seen_shape = false;
    skip_space();
    expect('{');
    skip_space();
    while (!at('}')) {
      const std::string key = parse_string();
      skip_space();
      expect(':');
      skip_space();
      if (key == "descr") {
        if (seen_descr) fail("key 'descr' appears twice");
        seen_descr = true;
        if (at('[')) {
          throw InputError("structured dtypes (a list as 'descr') are not supported; accepted: " +
                               std::string(kAcceptedDtypes),
                           where_);
        }
        descr = parse_string();
      } else if (key == "fortran_order") {
        if (seen_fortran_order) fail("key 'fortran_order' appears twice");
        seen_fortran_order = true;
        header.fortran_order = parse_bool();
      } else if (key == "shape") {
        if (seen_shape) fail("key 'shape' appears twice");
        seen_shape = true;
        header.shape = parse_shape();
      } else {
        fail("unexpected key " + quoted(key));
      }
      skip_space();
      if (at(',')) {
        ++position_;
        skip_space();
      } else if (!at('}')) {
        fail("expected ',' or '}'");
      }
    }
    ++position_;
    skip_space();
    if (position_ != text_.size()) fail("unexpected text after the dict");
    if (!seen_descr) fail("missing key 'descr'");
    if (!seen_fortran_order) fail("missing key 'fortran_order'");
    if (!seen_shape) fail("missing key 'shape'");
    parse_descr(descr, header);
    return header;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    const std::size_t end = text_.find_last_not_of(" \t\r\n");
    const std::string_view trimmed = text_.substr(0, end == std::string_view::npos ? 0 : end + 1);
    throw InputError("malformed .npy header: " + problem + " at character " +
                         std::to_string(position_) + " of " + quoted(trimmed, '"') +
                         "; expected a dict like " + kHeaderExample,
                     where_);
  }

  bool at(char c) const { return position_ < text_.size() && text_[position_] == c; }

  void skip_space() {
    while (position_ < text_.size() && (text_[position_] == ' ' || text_[position_] == '\t' ||
                                        text_[position_] == '\n' || text_[position_] == '\r')) {
      ++position_;
    }
  }

  void expect(char c) {
    if (!at(c)) fail(std::string("expected '") + c + "'");
    ++position_;
  }

  bool consume_word(std::string_view word) {
    if (text_.substr(position_, word.size()) != word) return false;
    position_ += word.size();
    return true;
  }

  std::string parse_string() {
    if (!at('\'') && !at('"')) fail("expected a quoted string");
    const char delimiter = text_[position_++];
    const std::size_t start = position_;
    while (position_ < text_.size() && text_[position_] != delimiter) {
      if (text_[position_] == '\\') fail("escapes in strings are not supported");
      ++position_;
    }
    if (position_ == text_.size()) fail("unterminated string");
    return std::string(text_.substr(start, position_++ - start));
  }

  bool parse_bool() {
    if (consume_word("True")) return true;
    if (consume_word("False")) return false;
    fail("expected True or False");
  }

  std::size_t parse_dimension() {
    if (at('-')) fail("negative dimension");
    const char* begin = text_.data() + position_;
    const char* end = text_.data() + text_.size();
    std::size_t value = 0;
    const auto result = std::from_chars(begin, end, value);
    if (result.ec == std::errc::result_out_of_range) fail("dimension too large");
    if (result.ec != std::errc()) fail("expected an integer");
    position_ += static_cast<std::size_t>(result.ptr - begin);
    if (at('L') || at('l')) ++position_;
    return value;
  }

  std::vector<std::size_t> parse_shape() {
    const char* expected_form = "shape must be a tuple of integers like () or (3,) or (3, 4)";
    if (!at('(')) fail(expected_form);
    ++position_;
    skip_space();
    std::vector<std::size_t> shape;
    bool trailing_comma = false;
    while (!at(')')) {
      if (shape.size() == kMaxDimensions)
        fail("more than " + std::to_string(kMaxDimensions) + " dimensions");
      shape.push_back(parse_dimension());
      skip_space();
      trailing_comma = at(',');
      if (trailing_comma) {
        ++position_;
        skip_space();
      } else if (!at(')')) {
        fail("expected ',' or ')' in the shape");
      }
    }
    ++position_;
    if (shape.size() == 1 && !trailing_comma) fail(expected_form);  // "(3)" is 3, not a tuple
    return shape;
  }

  void parse_descr(const std::string& descr, Header& header) const {
    const auto unsupported = [&]() {
      return InputError("unsupported dtype " + quoted(descr) + "; accepted: " + kAcceptedDtypes,
                        where_);
    };
    if (descr.size() < 2 || std::string_view("<>=|").find(descr[0]) == std::string_view::npos) {
      throw unsupported();
    }
    const char order = descr[0];
    const std::string_view code = std::string_view(descr).substr(1);
    const bool multibyte_order = order != '|';
    header.big_endian = order == '>';
    if (code == "O") {
      throw InputError(
          "object arrays (dtype " + quoted(descr) +
              ") are not supported: store numbers or strings; accepted: " + kAcceptedDtypes,
          where_);
    }
    if (code == "u1") {
      header.dtype = DType::uint8;
    } else if (code == "b1") {
      header.dtype = DType::bool8;
    } else if (code == "f4" && multibyte_order) {
      header.dtype = DType::float32;
    } else if (code == "f8" && multibyte_order) {
      header.dtype = DType::float64;
    } else if (code == "i4" && multibyte_order) {
      header.dtype = DType::int32;
    } else if (code == "i8" && multibyte_order) {
      header.dtype = DType::int64;
    } else if (code.size() >= 2 && code[0] == 'U' && multibyte_order &&
               std::all_of(code.begin() + 1, code.end(),
                           [](char c) { return c >= '0' && c <= '9'; })) {
      const auto result =
          std::from_chars(code.data() + 1, code.data() + code.size(), header.string_width);
      if (result.ec != std::errc() || !element_size(DType::unicode, header.string_width))
        throw unsupported();
      header.dtype = DType::unicode;
    } else {
      throw unsupported();
    }
  }

  std::string_view text_;
  const std::string& where_;
  std::size_t position_ = 0;
};

}  // namespace

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

std::size_t Array::num_elements() const {
  std::size_t count = 1;
  for (std::size_t dimension : shape) count *= dimension;
  return count;
}

Array Array::from_float32(const float* values, std::vector<std::size_t> shape) {
  return numeric_array(DType::float32, values, std::move(shape));
}

Array Array::from_float64(const double* values, std::vector<std::size_t> shape) {
  return numeric_array(DType::float64, values, std::move(shape));
}

Array Array::from_int32(const std::int32_t* values, std::vector<std::size_t> shape) {
  return numeric_array(DType::int32, values, std::move(shape));
}

Array Array::from_uint8(const std::uint8_t* values, std::vector<std::size_t> shape) {
  return numeric_array(DType::uint8, values, std::move(shape));
}

Array Array::from_strings(const std::vector<std::string>& utf8_values) {
  std::vector<std::u32string> values;
  values.reserve(utf8_values.size());
  for (std::size_t i = 0; i < utf8_values.size(); ++i)
    values.push_back(utf32_of(utf8_values[i], i));
  return unicode_array(values, {utf8_values.size()});
}

Array Array::from_string(const std::string& utf8) { return unicode_array({utf32_of(utf8, 0)}, {}); }

std::vector<float> Array::to_float32(const std::string& where) const {
  return convert_numbers<float>(*this, where, "float32", [&](std::size_t index, auto value) {
    if constexpr (std::is_same_v<decltype(value), double>) {
      if (std::isfinite(value) && std::abs(value) > std::numeric_limits<float>::max()) {
        throw InputError("element " + std::to_string(index) + " of the float64 array is " +
                             number_text(value) + ", outside the float32 range",
                         where);
      }
    }
    return static_cast<float>(value);
  });
}

std::vector<double> Array::to_float64(const std::string& where) const {
  return convert_numbers<double>(*this, where, "float64",
                                 [](std::size_t, auto value) { return static_cast<double>(value); });
}

std::vector<std::int32_t> Array::to_int32(const std::string& where) const {
  return convert_numbers<std::int32_t>(*this, where, "int32", [&](std::size_t index, auto value) {
    using T = decltype(value);
    const auto fail = [&](const char* problem) {
      return InputError("element " + std::to_string(index) + " of the " + name_of(dtype) +
                            " array is " + number_text(value) + ", " + problem,
                        where);
    };
    if constexpr (std::is_floating_point_v<T>) {
      if (std::trunc(value) != value) throw fail("not an integer: cannot read it as int32");
      if (value < -2147483648.0 || value > 2147483647.0) throw fail("outside the int32 range");
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
      if (value < std::numeric_limits<std::int32_t>::min() ||
          value > std::numeric_limits<std::int32_t>::max()) {
        throw fail("outside the int32 range");
      }
    }
    return static_cast<std::int32_t>(value);
  });
}

std::vector<std::string> Array::to_strings(const std::string& where) const {
  if (dtype != DType::unicode) {
    throw InputError(
        "a numeric array (" + quoted(descr_of(dtype, string_width)) + ") cannot be read as strings",
        where);
  }
  check_data_size(*this, where);
  const std::size_t count = num_elements();
  std::vector<std::string> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* element = data.data() + i * string_width * 4;
    std::size_t length = string_width;
    while (length > 0 && load_little_endian<std::uint32_t>(element + 4 * (length - 1)) == 0)
      --length;
    for (std::size_t k = 0; k < length; ++k) {
      const std::uint32_t code_point = load_little_endian<std::uint32_t>(element + 4 * k);
      if (!append_utf8(code_point, out[i])) {
        char hex[16];
        const auto result = std::to_chars(hex, hex + sizeof hex, code_point, 16);
        throw InputError("element " + std::to_string(i) + " holds 0x" +
                             std::string(hex, result.ptr) + ", which is not a Unicode character",
                         where);
      }
    }
  }
  return out;
}

std::string encode(const Array& array) {
  check_data_size(array, {});
  std::string dict = "{'descr': '" + descr_of(array.dtype, array.string_width) +
                     "', 'fortran_order': False, 'shape': " + shape_text(array.shape) + ", }";
  if (!array.shape.empty()) {
    const std::size_t digits = std::to_string(array.shape[0]).size();
    dict.append(kGrowthAxisMaxDigits - std::min(digits, kGrowthAxisMaxDigits), ' ');
  }
  // Like numpy: 1..64 spaces then '\n' so that the data starts on a 64-byte boundary.
  const auto padding_for = [&](std::size_t length_field_size) {
    return kAlignment - (kMagic.size() + 2 + length_field_size + dict.size() + 1) % kAlignment;
  };
  std::size_t length_field_size = 2;
  if (dict.size() + 1 + padding_for(2) > 0xffff) length_field_size = 4;
  const std::size_t padding = padding_for(length_field_size);
  const std::size_t header_length = dict.size() + padding + 1;
  if (header_length > 0xffffffffu) throw InputError("the .npy header would exceed 4 GiB");

  std::string out(kMagic);
  out += static_cast<char>(length_field_size == 2 ? 1 : 2);
  out += '\0';
  for (std::size_t i = 0; i < length_field_size; ++i)
    out += static_cast<char>((header_length >> (8 * i)) & 0xff);
  out += dict;
  out.append(padding, ' ');
  out += '\n';
  out.append(reinterpret_cast<const char*>(array.data.data()), array.data.size());
  return out;
}

Array decode(std::string_view bytes, const std::string& where) {
  const std::size_t size = bytes.size();
  const std::string_view start = bytes.substr(0, kMagic.size());
  if (start != kMagic.substr(0, start.size())) {
    throw InputError("not a .npy file: it starts with " + quoted(start) +
                         " instead of the magic string '\\x93NUMPY'",
                     where);
  }
  const auto truncated = [&](std::size_t needed) {
    return InputError("truncated .npy file: " + std::to_string(size) +
                          " bytes, the header needs at least " + std::to_string(needed),
                      where);
  };
  if (size < kMagic.size() + 2) throw truncated(kMagic.size() + 2);
  const auto major = static_cast<unsigned char>(bytes[6]);
  const auto minor = static_cast<unsigned char>(bytes[7]);
  if (minor != 0 || major < 1 || major > 3) {
    throw InputError("unsupported .npy format version " + std::to_string(major) + "." +
                         std::to_string(minor) + "; accepted: 1.0, 2.0, 3.0",
                     where);
  }
  const std::size_t length_field_size = major == 1 ? 2 : 4;
  const std::size_t header_start = kMagic.size() + 2 + length_field_size;
  if (size < header_start) throw truncated(header_start);
  std::size_t header_length = 0;
  for (std::size_t i = 0; i < length_field_size; ++i) {
    header_length |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  }
  if (header_length > size - header_start) {
    throw InputError("truncated .npy header: it says " + std::to_string(header_length) +
                         " bytes, only " + std::to_string(size - header_start) + " follow",
                     where);
  }
  const Header header = HeaderParser(bytes.substr(header_start, header_length), where).parse();
  const std::string descr = quoted(descr_of(header.dtype, header.string_width));

  // With at most one dimension above 1, Fortran and C order lay out the same bytes.
  const auto long_dimensions = std::count_if(header.shape.begin(), header.shape.end(),
                                             [](std::size_t dimension) { return dimension > 1; });
  if (header.fortran_order && long_dimensions > 1) {
    throw InputError("Fortran-order arrays are not supported (shape " + shape_text(header.shape) +
                         "): save it with np.ascontiguousarray(array)",
                     where);
  }
  const std::optional<std::size_t> needed =
      byte_count(header.shape, header.dtype, header.string_width);
  if (!needed)
    throw InputError("shape " + shape_text(header.shape) + " of " + descr + " is too large", where);
  const std::size_t data_start = header_start + header_length;
  const std::size_t available = size - data_start;
  if (available < *needed) {
    throw InputError("truncated: " + std::to_string(available) + " bytes of data, shape " +
                         shape_text(header.shape) + " of " + descr + " needs " +
                         std::to_string(*needed),
                     where);
  }
  if (available > *needed) {
    throw InputError(std::to_string(available - *needed) + " extra bytes after the data: shape " +
                         shape_text(header.shape) + " of " + descr + " needs " +
                         std::to_string(*needed) + ", the file has " + std::to_string(available),
                     where);
  }

  Array array;
  array.dtype = header.dtype;
  array.shape = header.shape;
  array.string_width = header.dtype == DType::unicode ? header.string_width : 0;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data() + data_start);
  array.data.assign(data, data + *needed);
  const std::size_t swap_size = header.dtype == DType::unicode ? 4 : *element_size(header.dtype, 0);
  if (header.big_endian && swap_size > 1) {
    for (std::size_t i = 0; i + swap_size <= array.data.size(); i += swap_size) {
      std::reverse(array.data.begin() + static_cast<std::ptrdiff_t>(i),
                   array.data.begin() + static_cast<std::ptrdiff_t>(i + swap_size));
    }
  }
  return array;
}

}  // namespace svr::npy
