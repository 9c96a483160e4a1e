#include "formats/path_input.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {

namespace {

using Json = nlohmann::json;

// ---- shared text helpers --------------------------------------------------------------

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view without_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

std::string in_quotes(std::string_view text) {
  constexpr size_t kLongest = 40;
  return "'" + std::string(text.substr(0, kLongest)) + (text.size() > kLongest ? "...'" : "'");
}

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

// The whole token must be a number (a leading '+' is accepted, as strtod does); out of
// double range gives +-HUGE_VAL, which the caller refuses as not finite.
bool parse_number(std::string_view token, double& value) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+' && last - first > 1 && first[1] != '-') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range && ptr == last) {
    value = std::strtod(std::string(first, last).c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == last;
}

// Line numbers (from 1) of byte offsets.
class LineIndex {
 public:
  explicit LineIndex(std::string_view text) {
    for (size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }
  int line_of(size_t offset) const {
    return static_cast<int>(std::lower_bound(newlines_.begin(), newlines_.end(), offset) - newlines_.begin()) + 1;
  }

 private:
  std::vector<size_t> newlines_;
};

std::string at_line(const std::string& where, int line) { return where + ":" + std::to_string(line); }

// Calls visit(line number from 1, the line trimmed) for each line of `text`.
template <typename Visit>
void for_each_line(std::string_view text, Visit visit) {
  int line_number = 0;
  for (size_t start = 0; start <= text.size();) {
    const size_t end = std::min(text.find('\n', start), text.size());
    visit(++line_number, trimmed(text.substr(start, end - start)));
    start = end + 1;
  }
}

// Times never decrease: `last` is the time before (-infinity at first), updated.
void check_time(double time, double& last, const std::string& place) {
  if (time < last)
    throw InputError("time goes back: " + format_number(time) + " s after " + format_number(last) +
                         " s (times must not decrease)",
                     place);
  last = time;
}

// ---- delimited text (CSV points, VR logs in CSV) --------------------------------------

struct TextRow {
  int line = 0;
  std::vector<double> values;
};

struct TextTable {
  std::vector<std::string> header;  // lower case; empty when the file has none
  int header_line = 0;
  std::vector<TextRow> rows;
};

// Values separated by commas when the line has one, else by spaces and tabs.
std::vector<std::string_view> split_values(std::string_view line) {
  std::vector<std::string_view> tokens;
  if (line.find(',') != std::string_view::npos) {
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      tokens.push_back(trimmed(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return tokens;
  }
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

// `form` names the expected columns for messages, e.g. "2 (x,z) or 3 (t,x,z)".
TextTable read_table(std::string_view text, const std::string& where, const std::string& form) {
  TextTable table;
  size_t expected = 0;
  for_each_line(text, [&](int line_number, std::string_view line) {
    if (line.empty() || line.front() == '#') return;
    const std::vector<std::string_view> tokens = split_values(line);
    const std::string place = at_line(where, line_number);
    if (table.rows.empty() && table.header.empty()) {
      double ignored;
      const bool any_number = std::any_of(tokens.begin(), tokens.end(),
                                          [&](std::string_view token) { return parse_number(token, ignored); });
      if (!any_number) {
        for (std::string_view token : tokens) {
          std::string name(token);
          std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
          if (std::find(table.header.begin(), table.header.end(), name) != table.header.end())
            throw InputError("column " + in_quotes(token) + " appears twice in the header", place);
          table.header.push_back(name);
        }
        table.header_line = line_number;
        expected = tokens.size();
        return;
      }
    }
    if (expected == 0) expected = tokens.size();
    if (tokens.size() != expected)
      throw InputError("line has " + std::to_string(tokens.size()) + " values, expected " +
                           (table.header.empty() && table.rows.empty() ? form : std::to_string(expected)),
                       place);
    TextRow row;
    row.line = line_number;
    for (size_t k = 0; k < tokens.size(); ++k) {
      double value;
      if (tokens[k].empty()) throw InputError("value " + std::to_string(k + 1) + " is empty", place);
      if (!parse_number(tokens[k], value)) throw InputError("value " + in_quotes(tokens[k]) + " is not a number", place);
      if (!std::isfinite(value))
        throw InputError("value " + in_quotes(tokens[k]) + " is NaN or Inf (expected a finite number)", place);
      row.values.push_back(value);
    }
    table.rows.push_back(std::move(row));
  });
  return table;
}

// Column index of each name, from the header or else from the default order that has the
// table's width.
std::map<std::string, size_t> column_indices(const TextTable& table, const std::string& where,
                                             const std::vector<std::string>& required,
                                             const std::vector<std::string>& optional,
                                             const std::vector<std::vector<std::string>>& default_orders,
                                             const std::string& names_text) {
  std::map<std::string, size_t> index;
  if (!table.header.empty()) {
    const std::string place = at_line(where, table.header_line);
    for (size_t k = 0; k < table.header.size(); ++k) {
      const std::string& name = table.header[k];
      if (std::find(required.begin(), required.end(), name) == required.end() &&
          std::find(optional.begin(), optional.end(), name) == optional.end())
        throw InputError("unknown column " + in_quotes(name) + " in the header; the columns are " + names_text, place);
      index[name] = k;
    }
    for (const std::string& name : required)
      if (!index.count(name))
        throw InputError("the header has no column " + in_quotes(name) + "; the columns are " + names_text, place);
    return index;
  }
  if (table.rows.empty()) return index;
  for (const std::vector<std::string>& order : default_orders)
    if (order.size() == table.rows[0].values.size()) {
      for (size_t k = 0; k < order.size(); ++k) index[order[k]] = k;
      return index;
    }
  throw InputError("line has " + std::to_string(table.rows[0].values.size()) + " values, expected " + names_text,
                   at_line(where, table.rows[0].line));
}

DrawnStroke read_csv_points(std::string_view text, const std::string& where, double scale) {
  const std::string form = "2 (x,z) or 3 (t,x,z)";
  const TextTable table = read_table(text, where, form);
  const auto index = column_indices(table, where, {"x", "z"}, {"t"}, {{"x", "z"}, {"t", "x", "z"}},
                                    table.header.empty() ? form : "x, z and optionally t");
  DrawnStroke stroke;
  const bool timed = index.count("t") > 0;
  double last_time = -INFINITY;
  for (const TextRow& row : table.rows) {
    if (timed) {
      const double time = row.values[index.at("t")];
      check_time(time, last_time, at_line(where, row.line));
      stroke.times.push_back(time);
    }
    stroke.points.emplace_back(scale * row.values[index.at("x")], scale * row.values[index.at("z")]);
  }
  return stroke;
}

// ---- VR controller logs -----------------------------------------------------------------

struct Ray {
  double time;
  Eigen::Vector3d origin, direction;
};

// `last_time`: the time of the sample before, for check_time.
void add_ray(const Ray& ray, const std::string& place, const PathInputOptions& options, double& last_time,
             DrawnStroke& stroke) {
  ++stroke.samples;
  if (ray.direction.norm() == 0.0) throw InputError("the ray direction is [0, 0, 0]", place);
  if (ray.origin.y() < 0.0)
    throw InputError("the controller is below the floor (origin y = " + format_number(ray.origin.y()) +
                         "); the log must be y up, the floor at y = 0",
                     place);
  check_time(ray.time, last_time, place);
  if (!(ray.direction.y() < 0.0)) {
    ++stroke.rays_missing_floor;
    return;
  }
  const double along = -ray.origin.y() / ray.direction.y();
  const Eigen::Vector3d hit = ray.origin + along * ray.direction;
  const double reach = stroke.scale * std::hypot(hit.x() - ray.origin.x(), hit.z() - ray.origin.z());
  if (!(reach <= options.max_reach)) {
    ++stroke.rays_beyond_reach;
    return;
  }
  stroke.times.push_back(ray.time);
  stroke.points.emplace_back(stroke.scale * hit.x(), stroke.scale * hit.z());
}

void read_csv_rays(std::string_view text, const std::string& where, const PathInputOptions& options,
                   DrawnStroke& stroke) {
  const std::vector<std::string> names = {"t", "ox", "oy", "oz", "dx", "dy", "dz"};
  const std::string form = "7 (t,ox,oy,oz,dx,dy,dz)";
  const TextTable table = read_table(text, where, form);
  const auto index =
      column_indices(table, where, names, {}, {names}, table.header.empty() ? form : "t, ox, oy, oz, dx, dy, dz");
  double last_time = -INFINITY;
  for (const TextRow& row : table.rows) {
    auto value = [&](const char* name) { return row.values[index.at(name)]; };
    add_ray({value("t"), {value("ox"), value("oy"), value("oz")}, {value("dx"), value("dy"), value("dz")}},
            at_line(where, row.line), options, last_time, stroke);
  }
}

std::string json_error_text(const Json::exception& e) {
  std::string what = e.what();
  if (const size_t at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
  return what;
}

void read_json_rays(std::string_view text, const std::string& where, const PathInputOptions& options,
                    DrawnStroke& stroke) {
  const std::string form = "{\"t\": T, \"origin\": [x, y, z], \"direction\": [x, y, z]}";
  double last_time = -INFINITY;
  for_each_line(text, [&](int line_number, std::string_view line) {
    if (line.empty()) return;
    const std::string place = at_line(where, line_number);
    Json sample;
    try {
      sample = Json::parse(line);
    } catch (const Json::exception& e) {
      throw InputError("malformed JSON: " + json_error_text(e) + "; each line of a VR log is " + form, place);
    }
    if (!sample.is_object()) throw InputError("a VR log sample is " + form + ", not " + in_quotes(sample.dump()), place);
    for (const auto& [key, value] : sample.items())
      if (key != "t" && key != "origin" && key != "direction")
        throw InputError("unknown key " + in_quotes(key) + " in a VR log sample; a sample is " + form, place);
    if (!sample.contains("t") || !sample["t"].is_number())
      throw InputError("a VR log sample needs a number \"t\" (seconds); a sample is " + form, place);
    Ray ray{sample["t"].get<double>(), {}, {}};
    for (const char* key : {"origin", "direction"}) {
      const Json& vector = sample.contains(key) ? sample[key] : Json();
      if (!vector.is_array() || vector.size() != 3 ||
          !std::all_of(vector.begin(), vector.end(), [](const Json& v) { return v.is_number(); }))
        throw InputError(std::string("\"") + key + "\" must be [x, y, z], three numbers, not " +
                             in_quotes(vector.is_null() ? "nothing" : vector.dump()),
                         place);
      Eigen::Vector3d& out = key[0] == 'o' ? ray.origin : ray.direction;
      out << vector[0].get<double>(), vector[1].get<double>(), vector[2].get<double>();
    }
    add_ray(ray, place, options, last_time, stroke);
  });
}

// ---- JSON points ------------------------------------------------------------------------

// Line of the start of each element of the top-level JSON array.
std::vector<int> top_level_element_lines(std::string_view text) {
  std::vector<int> lines;
  int line = 1, depth = 0;
  bool in_string = false, escaped = false, expecting = false;
  for (const char c : text) {
    if (c == '\n') ++line;
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (depth == 1 && expecting && !is_space(c) && c != ']') {
      lines.push_back(line);
      expecting = false;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth == 1) expecting = true;
    } else if (c == ']' || c == '}') --depth;
    else if (c == ',' && depth == 1) expecting = true;
  }
  return lines;
}

DrawnStroke read_json_points(std::string_view text, const std::string& where, double scale) {
  Json document;
  try {
    document = Json::parse(text);
  } catch (const Json::parse_error& e) {
    const LineIndex lines(text);
    throw InputError("malformed JSON: " + json_error_text(e),
                     at_line(where, lines.line_of(e.byte > 0 ? e.byte - 1 : 0)));
  } catch (const Json::exception& e) {  // numbers out of range
    throw InputError("malformed JSON: " + json_error_text(e), where);
  }
  if (!document.is_array()) throw InputError("JSON points must be an array of points", where);
  const std::vector<int> lines = top_level_element_lines(text);
  const std::string form = "[x, z], [t, x, z] or {\"x\": X, \"z\": Z, \"t\": T}";
  DrawnStroke stroke;
  double last_time = -INFINITY;
  for (size_t i = 0; i < document.size(); ++i) {
    const Json& point = document[i];
    const std::string place = i < lines.size() ? at_line(where, lines[i]) : where;
    const std::string label = "point " + std::to_string(i + 1);
    auto number = [&](const Json& value) { return value.is_number(); };
    double x = 0, z = 0, time = 0;
    bool timed = false;
    if (point.is_array() && (point.size() == 2 || point.size() == 3) && std::all_of(point.begin(), point.end(), number)) {
      timed = point.size() == 3;
      x = point[timed ? 1 : 0].get<double>();
      z = point[timed ? 2 : 1].get<double>();
      if (timed) time = point[0].get<double>();
    } else if (point.is_object()) {
      for (const auto& [key, value] : point.items()) {
        if (key != "x" && key != "z" && key != "t")
          throw InputError(label + " has the unknown key " + in_quotes(key) + "; a point is " + form, place);
        if (!value.is_number())
          throw InputError(label + ": \"" + key + "\" is " + in_quotes(value.dump()) + ", not a number", place);
      }
      if (!point.contains("x") || !point.contains("z"))
        throw InputError(label + " needs both \"x\" and \"z\"; a point is " + form, place);
      x = point["x"].get<double>();
      z = point["z"].get<double>();
      timed = point.contains("t");
      if (timed) time = point["t"].get<double>();
    } else {
      throw InputError(label + " is " + in_quotes(point.dump()) + "; a point is " + form, place);
    }
    if (i > 0 && timed != !stroke.times.empty())
      throw InputError(label + (timed ? " has a time but point 1 has none" : " has no time but point 1 has one") +
                           "; give times on every point or on none",
                       place);
    if (timed) {
      check_time(time, last_time, place);
      stroke.times.push_back(time);
    }
    stroke.points.emplace_back(scale * x, scale * z);
  }
  return stroke;
}

// ---- SVG ---------------------------------------------------------------------------------

// An SVG transform, matrix(a b c d e f): x' = a x + c y + e, y' = b x + d y + f.
struct Affine {
  double a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;

  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    return {a * p.x() + c * p.y() + e, b * p.x() + d * p.y() + f};
  }
  // This after `inner`: (*this)(inner(p)).
  Affine operator*(const Affine& inner) const {
    return {a * inner.a + c * inner.b, b * inner.a + d * inner.b, a * inner.c + c * inner.d,
            b * inner.c + d * inner.d, a * inner.e + c * inner.f + e, b * inner.e + d * inner.f + f};
  }
};

// An attribute value and the offset of its first character in the file.
struct Attribute {
  std::string value;
  size_t offset = 0;
};

// Numbers and flags of SVG attribute values (path data, points, transform lists).
class ValueScanner {
 public:
  ValueScanner(std::string_view text, size_t offset, const LineIndex& lines, const std::string& where)
      : text_(text), offset_(offset), lines_(lines), where_(where) {}

  // Skips white space and at most one comma.
  void skip_separators() {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == ',') {
      ++pos_;
      skip_space();
    }
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void advance() { ++pos_; }
  bool at_number() const {
    const char c = peek();
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
  }

  // A number of the SVG grammar: sign? (digits (. digits?)? | . digits) exponent?.
  // `what` says what is being read, for the message.
  double number(const std::string& what) {
    skip_separators();
    const size_t start = pos_;
    if (peek() == '+' || peek() == '-') ++pos_;
    const size_t digits = pos_;
    while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
    bool any = pos_ > digits;
    if (peek() == '.') {
      ++pos_;
      const size_t fraction = pos_;
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
      any = any || pos_ > fraction;
    }
    if (any && (peek() == 'e' || peek() == 'E')) {
      size_t exponent = pos_ + 1;
      if (exponent < text_.size() && (text_[exponent] == '+' || text_[exponent] == '-')) ++exponent;
      if (exponent < text_.size() && std::isdigit(static_cast<unsigned char>(text_[exponent]))) {
        pos_ = exponent;
        while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
      }
    }
    if (!any) {
      pos_ = start;
      fail(at_end() ? what + ": the value ends too early" : what + ": expected a number, found " + found());
    }
    double value = 0.0;
    if (!parse_number(text_.substr(start, pos_ - start), value) || !std::isfinite(value))
      fail(what + ": value " + in_quotes(text_.substr(start, pos_ - start)) + " is not a finite number", start);
    return value;
  }

  // An arc flag: the single character 0 or 1.
  bool flag(const std::string& what) {
    skip_separators();
    const char c = peek();
    if (c != '0' && c != '1') fail(what + ": expected a flag, 0 or 1, found " + (at_end() ? "the end" : found()));
    ++pos_;
    return c == '1';
  }

  std::string found() const {
    size_t end = pos_;
    while (end < text_.size() && !is_space(text_[end]) && end - pos_ < 12) ++end;
    return in_quotes(text_.substr(pos_, std::max<size_t>(end - pos_, 1)));
  }
  size_t position() const { return pos_; }
  std::string place(size_t at) const { return at_line(where_, lines_.line_of(offset_ + at)); }
  [[noreturn]] void fail(const std::string& what) const { fail(what, pos_); }
  [[noreturn]] void fail(const std::string& what, size_t at) const { throw InputError(what, place(at)); }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t offset_;
  const LineIndex& lines_;
  const std::string& where_;
};

// Flattens shapes, given in user units, through the current transform into floor points.
class StrokeBuilder {
 public:
  explicit StrokeBuilder(DrawnStroke& stroke) : stroke_(stroke) {}

  void set_transform(const Affine& transform) { transform_ = transform; }
  void move_to(const Eigen::Vector2d& p) {
    ++stroke_.pieces;
    stroke_.points.push_back(transform_(p));
  }
  void line_to(const Eigen::Vector2d& p) { stroke_.points.push_back(transform_(p)); }
  // Uniform steps in the curve parameter, as many as keep the chords within the tolerance:
  // the chord of a step h deviates at most |B''| h^2 / 8 from the curve.
  void quadratic_to(const Eigen::Vector2d& c1, const Eigen::Vector2d& p) {
    const Eigen::Vector2d p0 = stroke_.points.back(), q1 = transform_(c1), p2 = transform_(p);
    const double second = (p0 - 2 * q1 + p2).norm();  // |B''| = 2 second
    const int steps = step_count(std::sqrt(second / (4 * kFlatteningTolerance)));
    for (int i = 1; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps, u = 1 - t;
      stroke_.points.push_back(u * u * p0 + 2 * u * t * q1 + t * t * p2);
    }
  }
  void cubic_to(const Eigen::Vector2d& c1, const Eigen::Vector2d& c2, const Eigen::Vector2d& p) {
    cubic_floor(transform_(c1), transform_(c2), transform_(p));
  }
  // An elliptical arc from `from` (the current point, user units), SVG 1.1 implementation
  // notes F.6.5 and F.6.6, as cubics of at most 45 degrees each.
  void arc_to(const Eigen::Vector2d& from, double rx, double ry, double rotation_degrees, bool large_arc, bool sweep,
              const Eigen::Vector2d& to) {
    if ((to - from).norm() == 0.0) return;
    rx = std::abs(rx);
    ry = std::abs(ry);
    if (rx == 0.0 || ry == 0.0) return line_to(to);
    const double phi = rotation_degrees * kPi / 180.0, cos_phi = std::cos(phi), sin_phi = std::sin(phi);
    const Eigen::Vector2d half = 0.5 * (from - to);
    const double x1 = cos_phi * half.x() + sin_phi * half.y(), y1 = -sin_phi * half.x() + cos_phi * half.y();
    const double lambda = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry);
    if (lambda > 1.0) {
      rx *= std::sqrt(lambda);
      ry *= std::sqrt(lambda);
    }
    const double numerator = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
    const double denominator = rx * rx * y1 * y1 + ry * ry * x1 * x1;
    const double root = (large_arc == sweep ? -1.0 : 1.0) * std::sqrt(std::max(0.0, numerator / denominator));
    const double cx1 = root * rx * y1 / ry, cy1 = -root * ry * x1 / rx;
    const Eigen::Vector2d centre(cos_phi * cx1 - sin_phi * cy1 + 0.5 * (from.x() + to.x()),
                                 sin_phi * cx1 + cos_phi * cy1 + 0.5 * (from.y() + to.y()));
    const Eigen::Vector2d u((x1 - cx1) / rx, (y1 - cy1) / ry), v((-x1 - cx1) / rx, (-y1 - cy1) / ry);
    const double start = std::atan2(u.y(), u.x());
    double sweep_angle = std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
    if (!sweep && sweep_angle > 0) sweep_angle -= 2 * kPi;
    if (sweep && sweep_angle < 0) sweep_angle += 2 * kPi;
    auto on_ellipse = [&](double angle) {
      const double ex = rx * std::cos(angle), ey = ry * std::sin(angle);
      return Eigen::Vector2d(centre.x() + cos_phi * ex - sin_phi * ey, centre.y() + sin_phi * ex + cos_phi * ey);
    };
    auto derivative = [&](double angle) {
      const double ex = -rx * std::sin(angle), ey = ry * std::cos(angle);
      return Eigen::Vector2d(cos_phi * ex - sin_phi * ey, sin_phi * ex + cos_phi * ey);
    };
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(sweep_angle) / (kPi / 4) - 1e-9)));
    const double delta = sweep_angle / pieces;
    const double handle = 4.0 / 3.0 * std::tan(delta / 4);  // of the unit circle's cubic
    for (int k = 0; k < pieces; ++k) {
      const double a0 = start + k * delta, a1 = a0 + delta;
      const Eigen::Vector2d end = k + 1 == pieces ? to : on_ellipse(a1);
      cubic_floor(transform_(on_ellipse(a0) + handle * derivative(a0)),
                  transform_(on_ellipse(a1) - handle * derivative(a1)), transform_(end));
    }
  }

 private:
  static int step_count(double estimate) {
    return static_cast<int>(std::clamp(std::ceil(estimate), 1.0, 100000.0));
  }
  void cubic_floor(const Eigen::Vector2d& q1, const Eigen::Vector2d& q2, const Eigen::Vector2d& p3) {
    const Eigen::Vector2d p0 = stroke_.points.back();
    const double second = std::max((p0 - 2 * q1 + q2).norm(), (q1 - 2 * q2 + p3).norm());  // |B''| <= 6 second
    const int steps = step_count(std::sqrt(0.75 * second / kFlatteningTolerance));
    for (int i = 1; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps, u = 1 - t;
      stroke_.points.push_back(u * u * u * p0 + 3 * u * u * t * q1 + 3 * u * t * t * q2 + t * t * t * p3);
    }
  }

  DrawnStroke& stroke_;
  Affine transform_;
};

// Path data (the d attribute) into the stroke.
void read_path_data(ValueScanner& in, StrokeBuilder& out) {
  static const std::string_view kCommands = "MmLlHhVvCcSsQqTtAaZz";
  Eigen::Vector2d current = Eigen::Vector2d::Zero(), start = current;
  Eigen::Vector2d last_control = current;  // the previous C/S or Q/T control point
  char previous = '\0';
  in.skip_space();
  if (in.at_end()) return;  // an empty d draws nothing
  if (in.peek() != 'M' && in.peek() != 'm')
    in.fail("path data must start with a move, M or m, not " + in.found());
  while (true) {
    in.skip_separators();
    if (in.at_end()) break;
    char command = in.peek();
    if (std::isalpha(static_cast<unsigned char>(command))) {
      if (kCommands.find(command) == std::string_view::npos)
        in.fail("unsupported path command " + in_quotes(std::string(1, command)) +
                " (SVG path data has M L H V C S Q T A Z, in upper or lower case)");
      in.advance();
    } else if (in.at_number() && previous != '\0' && previous != 'Z' && previous != 'z') {
      // Repeated arguments repeat the command; those after a move are lines.
      command = previous == 'M' ? 'L' : previous == 'm' ? 'l' : previous;
    } else {
      in.fail("expected a path command, found " + in.found());
    }
    const bool relative = std::islower(static_cast<unsigned char>(command));
    const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(command)));
    const std::string what = "path command '" + std::string(1, command) + "'";
    const Eigen::Vector2d base = relative ? current : Eigen::Vector2d::Zero();
    auto point = [&] {
      const double x = in.number(what);
      const double y = in.number(what);
      return Eigen::Vector2d(base.x() + x, base.y() + y);
    };
    Eigen::Vector2d control = current;
    switch (upper) {
      case 'M':
        current = start = point();
        out.move_to(current);
        break;
      case 'L':
        current = point();
        out.line_to(current);
        break;
      case 'H':
        current.x() = base.x() + in.number(what);
        out.line_to(current);
        break;
      case 'V':
        current.y() = base.y() + in.number(what);
        out.line_to(current);
        break;
      case 'C':
      case 'S': {
        const char p = static_cast<char>(std::toupper(static_cast<unsigned char>(previous)));
        const Eigen::Vector2d first =
            upper == 'C' ? point() : (p == 'C' || p == 'S') ? 2.0 * current - last_control : current;
        control = point();
        current = point();
        out.cubic_to(first, control, current);
        break;
      }
      case 'Q':
      case 'T': {
        const char p = static_cast<char>(std::toupper(static_cast<unsigned char>(previous)));
        control = upper == 'Q' ? point() : (p == 'Q' || p == 'T') ? 2.0 * current - last_control : current;
        current = point();
        out.quadratic_to(control, current);
        break;
      }
      case 'A': {
        const double rx = in.number(what), ry = in.number(what), rotation = in.number(what);
        const bool large_arc = in.flag(what), sweep = in.flag(what);
        const Eigen::Vector2d from = current;
        current = point();
        out.arc_to(from, rx, ry, rotation, large_arc, sweep, current);
        break;
      }
      default:  // Z
        current = start;
        out.line_to(current);
        break;
    }
    last_control = control;
    previous = command;
  }
}

// Numbers of a points attribute (polyline, polygon), in pairs.
void read_points(ValueScanner& in, StrokeBuilder& out, bool close, const std::string& element) {
  std::vector<Eigen::Vector2d> points;
  in.skip_space();
  while (!in.at_end()) {
    const double x = in.number("points of <" + element + ">");
    in.skip_separators();
    if (in.at_end()) in.fail("points of <" + element + "> has an odd count of numbers; it takes x,y pairs");
    points.emplace_back(x, in.number("points of <" + element + ">"));
    in.skip_separators();
  }
  for (size_t i = 0; i < points.size(); ++i) i == 0 ? out.move_to(points[i]) : out.line_to(points[i]);
  if (close && !points.empty()) out.line_to(points.front());
}

// transform="translate(10 20) rotate(45) ...": the product, left to right.
Affine read_transform(ValueScanner& in) {
  Affine total;
  in.skip_space();
  while (!in.at_end()) {
    const size_t name_at = in.position();
    std::string name;
    while (std::isalpha(static_cast<unsigned char>(in.peek()))) {
      name += in.peek();
      in.advance();
    }
    in.skip_space();
    if (name.empty() || in.peek() != '(')
      in.fail("bad transform: expected matrix, translate, scale, rotate, skewX or skewY (...), found " + in.found(),
              name_at);
    in.advance();
    std::vector<double> values;
    while (true) {
      in.skip_separators();
      if (in.peek() == ')') break;
      if (in.at_end()) in.fail("bad transform: " + name + "( is not closed");
      values.push_back(in.number("transform " + name));
    }
    in.advance();
    const size_t n = values.size();
    auto arguments = [&](std::initializer_list<size_t> allowed) {
      if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
        in.fail("bad transform: " + name + " takes " +
                    (allowed.size() == 1 ? std::to_string(*allowed.begin())
                                         : std::to_string(*allowed.begin()) + " or " + std::to_string(*(allowed.end() - 1))) +
                    " numbers, not " + std::to_string(n),
                name_at);
    };
    const double radians = n ? values[0] * kPi / 180.0 : 0.0;
    Affine step;
    if (name == "matrix") {
      arguments({6});
      step = {values[0], values[1], values[2], values[3], values[4], values[5]};
    } else if (name == "translate") {
      arguments({1, 2});
      step.e = values[0];
      step.f = n == 2 ? values[1] : 0.0;
    } else if (name == "scale") {
      arguments({1, 2});
      step.a = values[0];
      step.d = n == 2 ? values[1] : values[0];
    } else if (name == "rotate") {
      arguments({1, 3});
      const Affine turn{std::cos(radians), std::sin(radians), -std::sin(radians), std::cos(radians), 0, 0};
      if (n == 3) step = Affine{1, 0, 0, 1, values[1], values[2]} * turn * Affine{1, 0, 0, 1, -values[1], -values[2]};
      else step = turn;
    } else if (name == "skewX") {
      arguments({1});
      step.c = std::tan(radians);
    } else if (name == "skewY") {
      arguments({1});
      step.b = std::tan(radians);
    } else {
      in.fail("unsupported transform " + in_quotes(name) + " (SVG has matrix, translate, scale, rotate, skewX, skewY)",
              name_at);
    }
    total = total * step;
    in.skip_separators();
  }
  return total;
}

std::string decode_entities(std::string_view text, const std::string& place) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '&') {
      out += text[i];
      continue;
    }
    const size_t end = text.find(';', i);
    if (end == std::string_view::npos) throw InputError("bad XML entity in " + in_quotes(text.substr(i)), place);
    const std::string_view name = text.substr(i + 1, end - i - 1);
    if (name == "amp") out += '&';
    else if (name == "lt") out += '<';
    else if (name == "gt") out += '>';
    else if (name == "quot") out += '"';
    else if (name == "apos") out += '\'';
    else if (name.size() > 1 && name[0] == '#') {
      const bool hex = name[1] == 'x' || name[1] == 'X';
      unsigned code = 0;
      const std::string_view digits = name.substr(hex ? 2 : 1);
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
      if (ec != std::errc() || ptr != digits.data() + digits.size() || code == 0 || code > 0x7F)
        throw InputError("unsupported XML character reference &" + std::string(name) + "; in an attribute", place);
      out += static_cast<char>(code);
    } else {
      throw InputError("unknown XML entity &" + std::string(name) + "; in an attribute", place);
    }
    i = end;
  }
  return out;
}

// A length attribute of a shape (x, cx, r, width, ...): a number of user units, or "px".
double read_length(const std::map<std::string, Attribute>& attributes, const std::string& name, double fallback,
                   const std::string& element, const LineIndex& lines, const std::string& where) {
  const auto it = attributes.find(name);
  if (it == attributes.end()) return fallback;
  std::string_view text = trimmed(it->second.value);
  if (text.size() > 2 && text.substr(text.size() - 2) == "px") text.remove_suffix(2);
  double value = 0.0;
  if (!parse_number(text, value) || !std::isfinite(value))
    throw InputError(name + "=\"" + it->second.value + "\" of <" + element +
                         "> is not a length in user units (a plain number)",
                     at_line(where, lines.line_of(it->second.offset)));
  return value;
}

// The path data of a basic shape, as <path> would draw it (SVG 2, 10.1 to 10.4).
std::string shape_path(const std::string& element, const std::map<std::string, Attribute>& attributes,
                       const LineIndex& lines, const std::string& where) {
  auto length = [&](const char* name, double fallback = 0.0) {
    return read_length(attributes, name, fallback, element, lines, where);
  };
  auto text = [](std::initializer_list<double> values) {
    std::string out;
    for (double value : values) {
      char buffer[32];
      out += std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr) + " ";
    }
    return out;
  };
  if (element == "line")
    return "M " + text({length("x1"), length("y1")}) + "L " + text({length("x2"), length("y2")});
  if (element == "circle" || element == "ellipse") {
    const double cx = length("cx"), cy = length("cy");
    const double rx = element == "circle" ? length("r") : length("rx"), ry = element == "circle" ? rx : length("ry");
    if (rx <= 0 || ry <= 0) return {};  // not rendered
    return "M " + text({cx + rx, cy}) + "A " + text({rx, ry, 0, 0, 1, cx - rx, cy}) + "A " +
           text({rx, ry, 0, 0, 1, cx + rx, cy}) + "Z";
  }
  // rect
  const double x = length("x"), y = length("y"), w = length("width"), h = length("height");
  if (w <= 0 || h <= 0) return {};
  const bool has_rx = attributes.count("rx") > 0, has_ry = attributes.count("ry") > 0;
  double rx = has_rx ? length("rx") : 0.0, ry = has_ry ? length("ry") : 0.0;
  if (!has_rx) rx = ry;
  if (!has_ry) ry = rx;
  rx = std::clamp(rx, 0.0, w / 2);
  ry = std::clamp(ry, 0.0, h / 2);
  if (rx == 0 || ry == 0) return "M " + text({x, y}) + "H " + text({x + w}) + "V " + text({y + h}) + "H " + text({x}) + "Z";
  const std::string arc = "A " + text({rx, ry, 0, 0, 1});
  return "M " + text({x + rx, y}) + "H " + text({x + w - rx}) + arc + text({x + w, y + ry}) + "V " +
         text({y + h - ry}) + arc + text({x + w - rx, y + h}) + "H " + text({x + rx}) + arc + text({x, y + h - ry}) +
         "V " + text({y + ry}) + arc + text({x + rx, y}) + "Z";
}

bool is_name_char(char c) { return !is_space(c) && c != '/' && c != '>' && c != '=' && c != '<'; }

DrawnStroke read_svg(std::string_view text, const std::string& where, double scale) {
  const LineIndex lines(text);
  auto place = [&](size_t offset) { return at_line(where, lines.line_of(offset)); };
  DrawnStroke stroke;
  StrokeBuilder builder(stroke);
  struct Open {
    std::string name;
    size_t offset;
    Affine transform;  // user units of this element's children -> floor
    bool hidden;
  };
  // Page (x, y) -> floor (x, z) = (-scale x, -scale y): see path_input.h.
  std::vector<Open> stack;
  const Affine page_to_floor{-scale, 0, 0, -scale, 0, 0};
  bool seen_root = false, seen_shape = false;
  size_t pos = 0;
  while ((pos = text.find('<', pos)) != std::string_view::npos) {
    const size_t tag = pos;
    auto skip_past = [&](std::string_view end, const char* what) {
      const size_t found = text.find(end, pos);
      if (found == std::string_view::npos) throw InputError(std::string("unterminated ") + what, place(tag));
      pos = found + end.size();
    };
    const std::string_view rest = text.substr(pos);
    if (rest.starts_with("<!--")) {
      skip_past("-->", "XML comment");
      continue;
    }
    if (rest.starts_with("<![CDATA[")) {
      skip_past("]]>", "CDATA section");
      continue;
    }
    if (rest.starts_with("<?")) {
      skip_past("?>", "XML processing instruction");
      continue;
    }
    if (rest.starts_with("<!")) {  // DOCTYPE, with an internal subset in brackets
      int depth = 0;
      for (++pos; pos < text.size(); ++pos) {
        if (text[pos] == '[') ++depth;
        else if (text[pos] == ']') --depth;
        else if (text[pos] == '>' && depth <= 0) break;
      }
      if (pos >= text.size()) throw InputError("unterminated <!DOCTYPE", place(tag));
      ++pos;
      continue;
    }
    const bool closing = rest.starts_with("</");
    pos += closing ? 2 : 1;
    const size_t name_start = pos;
    while (pos < text.size() && is_name_char(text[pos])) ++pos;
    std::string name(text.substr(name_start, pos - name_start));
    if (name.empty()) throw InputError("malformed XML: '<' not followed by an element name", place(tag));
    const std::string local = name.starts_with("svg:") ? name.substr(4) : name;
    if (closing) {
      while (pos < text.size() && is_space(text[pos])) ++pos;
      if (pos >= text.size() || text[pos] != '>') throw InputError("malformed XML: end tag </" + name + " is not closed", place(tag));
      ++pos;
      if (stack.empty() || stack.back().name != name)
        throw InputError("malformed XML: end tag </" + name + "> " +
                             (stack.empty() ? std::string("closes nothing")
                                            : "does not match <" + stack.back().name + "> of line " +
                                                  std::to_string(lines.line_of(stack.back().offset))),
                         place(tag));
      stack.pop_back();
      continue;
    }
    std::map<std::string, Attribute> attributes;
    bool self_closing = false;
    while (true) {
      while (pos < text.size() && is_space(text[pos])) ++pos;
      if (pos >= text.size()) throw InputError("malformed XML: <" + name + " is not closed", place(tag));
      if (text[pos] == '>') {
        ++pos;
        break;
      }
      if (text.substr(pos, 2) == "/>") {
        pos += 2;
        self_closing = true;
        break;
      }
      const size_t attribute_start = pos;
      while (pos < text.size() && is_name_char(text[pos])) ++pos;
      const std::string attribute(text.substr(attribute_start, pos - attribute_start));
      while (pos < text.size() && is_space(text[pos])) ++pos;
      if (attribute.empty() || pos >= text.size() || text[pos] != '=')
        throw InputError("malformed XML: expected name=\"value\" in <" + name + ">", place(attribute_start));
      ++pos;
      while (pos < text.size() && is_space(text[pos])) ++pos;
      const char quote = pos < text.size() ? text[pos] : '\0';
      if (quote != '"' && quote != '\'')
        throw InputError("malformed XML: the value of " + attribute + " in <" + name + "> is not quoted", place(pos));
      const size_t value_end = text.find(quote, pos + 1);
      if (value_end == std::string_view::npos)
        throw InputError("malformed XML: the value of " + attribute + " in <" + name + "> is not closed", place(pos));
      const std::string_view raw = text.substr(pos + 1, value_end - pos - 1);
      attributes[attribute] = {raw.find('&') == std::string_view::npos ? std::string(raw) : decode_entities(raw, place(pos)),
                               pos + 1};
      pos = value_end + 1;
    }
    if (!seen_root) {
      if (local != "svg") throw InputError("not an SVG document: the root element is <" + name + ">, not <svg>", place(tag));
      seen_root = true;
    } else if (stack.empty()) {
      continue;  // after the root element
    }
    static const std::vector<std::string> kNotRendered = {"defs", "symbol", "clipPath", "mask", "marker", "pattern"};
    Open element{name, tag, stack.empty() ? page_to_floor : stack.back().transform,
                 (!stack.empty() && stack.back().hidden) ||
                     std::find(kNotRendered.begin(), kNotRendered.end(), local) != kNotRendered.end()};
    if (const auto it = attributes.find("transform"); it != attributes.end()) {
      ValueScanner in(it->second.value, it->second.offset, lines, where);
      element.transform = element.transform * read_transform(in);
    }
    static const std::vector<std::string> kShapes = {"path", "polyline", "polygon", "line", "rect", "circle", "ellipse"};
    if (!element.hidden && std::find(kShapes.begin(), kShapes.end(), local) != kShapes.end()) {
      seen_shape = true;
      builder.set_transform(element.transform);
      if (local == "path" || local == "polyline" || local == "polygon") {
        const std::string key = local == "path" ? "d" : "points";
        const auto it = attributes.find(key);
        if (it != attributes.end()) {
          ValueScanner in(it->second.value, it->second.offset, lines, where);
          if (local == "path") read_path_data(in, builder);
          else read_points(in, builder, local == "polygon", local);
        }
      } else {
        const std::string data = shape_path(local, attributes, lines, where);
        ValueScanner in(data, tag, lines, where);
        read_path_data(in, builder);
      }
    }
    if (!self_closing) stack.push_back(std::move(element));
  }
  if (!seen_root) throw InputError("not an SVG document: no <svg> element", where);
  if (!stack.empty())
    throw InputError("malformed XML: <" + stack.back().name + "> is never closed", place(stack.back().offset));
  if (!seen_shape)
    throw InputError("the SVG has no path: no <path>, <polyline>, <polygon>, <line>, <rect>, <circle> or <ellipse> "
                     "outside <defs>",
                     where);
  return stroke;
}

}  // namespace

std::string_view path_format_name(PathFormat format) {
  switch (format) {
    case PathFormat::csv: return "csv";
    case PathFormat::json: return "json";
    case PathFormat::svg: return "svg";
    case PathFormat::vr: return "vr";
  }
  return "csv";
}

std::optional<PathFormat> path_format_from_name(std::string_view name) {
  for (PathFormat format : {PathFormat::csv, PathFormat::json, PathFormat::svg, PathFormat::vr})
    if (name == path_format_name(format)) return format;
  return std::nullopt;
}

double default_smoothing(PathFormat format) { return format == PathFormat::vr ? 0.2 : PathCleaning{}.smooth_sigma; }

PathFormat detect_path_format(std::string_view text, const std::string& where) {
  const std::string_view content = trimmed(without_bom(text));
  if (content.empty()) throw InputError("input is empty", where);
  if (content.front() == '<') return PathFormat::svg;
  if (content.front() == '[') return PathFormat::json;
  if (content.front() == '{') {
    if (content.substr(0, 200).find("\"stylevr-motion\"") != std::string_view::npos)
      throw InputError("input is a motion stream, not a drawn path (CSV, JSON, SVG or VR controller log)", where);
    return PathFormat::vr;
  }
  const size_t end = std::min(content.find('\n'), content.size());
  std::string_view first = trimmed(content.substr(0, end));
  for (size_t start = end + 1; (first.empty() || first.front() == '#') && start < content.size();) {
    const size_t next = std::min(content.find('\n', start), content.size());
    first = trimmed(content.substr(start, next - start));
    start = next + 1;
  }
  const std::vector<std::string_view> tokens = split_values(first);
  for (std::string_view token : tokens)
    if (token.size() == 2 && std::tolower(static_cast<unsigned char>(token[0])) == 'o' &&
        std::tolower(static_cast<unsigned char>(token[1])) == 'x')
      return PathFormat::vr;
  return tokens.size() == 7 ? PathFormat::vr : PathFormat::csv;
}

DrawnStroke read_drawn_path(std::string_view input, const std::string& where, const PathInputOptions& options) {
  const std::string_view text = without_bom(input);
  const PathFormat format = options.format ? *options.format : detect_path_format(text, where);
  const double scale = options.scale > 0.0 ? options.scale : format == PathFormat::svg ? kSvgMetresPerUnit : 1.0;
  DrawnStroke stroke;
  switch (format) {
    case PathFormat::csv: stroke = read_csv_points(text, where, scale); break;
    case PathFormat::json: stroke = read_json_points(text, where, scale); break;
    case PathFormat::svg: stroke = read_svg(text, where, scale); break;
    case PathFormat::vr: {
      stroke.scale = scale;
      const std::string_view content = trimmed(text);
      if (!content.empty() && content.front() == '{') read_json_rays(text, where, options, stroke);
      else read_csv_rays(text, where, options, stroke);
      break;
    }
  }
  stroke.format = format;
  stroke.scale = scale;
  if (format == PathFormat::vr && stroke.samples > 0 && stroke.points.size() < 2)
    throw InputError(std::to_string(stroke.points.size()) + " of the " + std::to_string(stroke.samples) +
                         " rays meet the floor (" + std::to_string(stroke.rays_missing_floor) +
                         " point up or along it, " + std::to_string(stroke.rays_beyond_reach) +
                         " meet it beyond the reach of " + format_number(options.max_reach) +
                         " m); a path needs two or more",
                     where);
  if (stroke.points.empty()) throw InputError("no points: the input holds no " + std::string(format == PathFormat::vr ? "sample" : "point"), where);
  if (stroke.points.size() == 1) throw InputError("one point only: a path needs two or more", where);
  return stroke;
}

Motion to_path_stream(const CleanedPath& path) {
  Motion motion;
  motion.root.resize(static_cast<Eigen::Index>(path.points.size()), 3);
  for (size_t i = 0; i < path.points.size(); ++i)
    motion.root.row(static_cast<Eigen::Index>(i)) << static_cast<float>(path.points[i].x()),
        static_cast<float>(path.points[i].y()), static_cast<float>(path.yaw[i]);
  return motion;
}

}  // namespace svr
