#include "formats/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <iterator>
#include <map>
#include <ostream>
#include <set>
#include <string>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {

namespace {

constexpr const char* kChannelNames[] = {"Xposition", "Yposition", "Zposition",
                                         "Xrotation", "Yrotation", "Zrotation"};
constexpr const char* kAcceptedChannels =
    "Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation";
constexpr int kMaxQuotedChars = 40;

int axis_of(BvhChannel channel) { return static_cast<int>(channel) % 3; }
bool is_rotation(BvhChannel channel) { return static_cast<int>(channel) >= 3; }

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
inline bool is_space(char c) { return c == '\n' || is_blank(c); }

// What the reader can take back from the rest of a ROOT / JOINT line, trimmed, without a
// trailing "{" token.
constexpr const char* kValidName =
    "a name is not empty, has no control characters but tabs, does not start or end with "
    "a space or tab and does not end in a separate '{'";
bool is_valid_name(std::string_view name) {
  const bool control = std::any_of(name.begin(), name.end(), [](char c) {
    return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f;
  });
  return !name.empty() && !control && !is_blank(name.front()) && !is_blank(name.back()) &&
         !(name.back() == '{' && (name.size() == 1 || is_blank(name[name.size() - 2])));
}

// A token for an error message, cut when it is long (a binary file may have no spaces).
std::string quoted(std::string_view token) {
  if (token.size() > kMaxQuotedChars)
    return "'" + std::string(token.substr(0, kMaxQuotedChars)) + "...'";
  return "'" + std::string(token) + "'";
}

std::string joined(const std::vector<std::string_view>& tokens) {
  std::string text;
  for (const std::string_view token : tokens) {
    if (!text.empty()) text += ' ';
    text += token;
  }
  return text;
}

// The whole token must be a number; a leading '+' is accepted as strtod does.
bool parse_double(std::string_view token, double& value) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+' && last - first > 1 && first[1] != '-') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range && ptr == last) {
    value =
        std::strtod(std::string(first, last).c_str(), nullptr);  // +-HUGE_VAL, or 0 on underflow
    return true;
  }
  return ec == std::errc() && ptr == last;
}

bool parse_int(std::string_view token, int& value) {
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, value);
  return ec == std::errc() && ptr == last;
}

struct Line {
  int number = 0;
  std::vector<std::string_view> tokens;
  std::string_view text;  // without the line end, untrimmed
};

// Splits the text into lines of whitespace-separated tokens, skipping blank lines.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  bool next(Line& line) {
    while (pos_ < text_.size()) {
      const size_t newline = text_.find('\n', pos_);
      const size_t stop = newline == std::string_view::npos ? text_.size() : newline;
      line.text = text_.substr(pos_, stop - pos_);
      line.number = ++line_number_;
      pos_ = newline == std::string_view::npos ? text_.size() : newline + 1;
      line.tokens.clear();
      size_t i = 0;
      while (i < line.text.size()) {
        while (i < line.text.size() && is_blank(line.text[i])) ++i;
        const size_t start = i;
        while (i < line.text.size() && !is_blank(line.text[i])) ++i;
        if (i > start) line.tokens.push_back(line.text.substr(start, i - start));
      }
      if (!line.tokens.empty()) return true;
    }
    return false;
  }
  size_t position() const { return pos_; }
  int line_number() const { return line_number_; }  // of the last line returned

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int line_number_ = 0;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& source_name)
      : text_(text), source_(source_name), reader_(text) {}

  BvhFile parse() {
    parse_hierarchy();
    parse_motion();
    return std::move(bvh_);
  }

 private:
  struct Block {
    int joint;  // the joint whose block it is (for an End Site: its joint)
    bool end_site;
    int line;  // where the block's header is
    bool has_offset = false;
    bool has_channels = false;
    bool has_children = false;
  };

  [[noreturn]] void fail(const std::string& what, int line) const {
    throw InputError(what, source_ + ":" + std::to_string(line));
  }

  std::string block_name(const Block& block) const {
    const std::string& name = bvh_.joints[static_cast<size_t>(block.joint)].name;
    return block.end_site ? "the End Site of '" + name + "'"
                          : std::string(block.joint == 0 ? "ROOT" : "JOINT") + " '" + name + "'";
  }

  // The name after ROOT / JOINT: the rest of the line, without a trailing "{".
  std::string joint_name(const Line& line, bool& opens) const {
    opens = line.tokens.size() > 1 && line.tokens.back() == "{";
    if (line.tokens.size() < (opens ? 3u : 2u))
      fail(std::string(line.tokens[0]) + " without a name (expected '" +
               std::string(line.tokens[0]) + " <name>')",
           line.number);
    const std::string_view last = line.tokens[line.tokens.size() - (opens ? 2 : 1)];
    const size_t begin = static_cast<size_t>(line.tokens[1].data() - line.text.data());
    const size_t end = static_cast<size_t>(last.data() - line.text.data()) + last.size();
    const std::string_view name = line.text.substr(begin, end - begin);
    if (!is_valid_name(name))
      fail("bad joint name " + quoted(name) + " (" + kValidName + ")", line.number);
    return std::string(name);
  }

  void add_joint(const Line& line, int parent, bool& pending_open) {
    BvhJoint joint;
    bool opens = false;
    joint.name = joint_name(line, opens);
    pending_open = !opens;
    const auto [it, inserted] = first_line_of_name_.emplace(joint.name, line.number);
    if (!inserted)
      fail("duplicate joint name " + quoted(joint.name) + " (first at line " +
               std::to_string(it->second) + "); joint names must be unique",
           line.number);
    joint.parent = parent;
    bvh_.joints.push_back(std::move(joint));
    header_line_ = line.number;
    if (opens) open_block(static_cast<int>(bvh_.joints.size()) - 1, false, line.number);
  }

  void open_block(int joint, bool end_site, int line) {
    stack_.push_back(Block{joint, end_site, line});
  }

  void parse_offset(const Line& line, Block& block, Eigen::Vector3d& offset) {
    if (block.has_offset) fail("second OFFSET in " + block_name(block), line.number);
    if (line.tokens.size() != 4)
      fail("OFFSET needs three numbers, found " + std::to_string(line.tokens.size() - 1) + ": " +
               quoted(joined(line.tokens)) + " (expected 'OFFSET x y z')",
           line.number);
    for (int k = 0; k < 3; ++k) {
      const std::string_view token = line.tokens[static_cast<size_t>(k) + 1];
      if (!parse_double(token, offset[k]) || !std::isfinite(offset[k]))
        fail("bad OFFSET value " + quoted(token) + " (expected 'OFFSET x y z', finite numbers)",
             line.number);
    }
    block.has_offset = true;
  }

  void parse_channels(const Line& line, Block& block) {
    BvhJoint& joint = bvh_.joints[static_cast<size_t>(block.joint)];
    if (block.has_channels) fail("second CHANNELS in " + block_name(block), line.number);
    if (block.has_children)
      fail("CHANNELS of " + block_name(block) +
               " after its first child; OFFSET and CHANNELS must come before JOINT",
           line.number);
    int count = -1;
    if (line.tokens.size() < 2 || !parse_int(line.tokens[1], count) || count < 0 || count > 6)
      fail("bad channel count " + quoted(line.tokens.size() < 2 ? "" : line.tokens[1]) +
               " (expected 'CHANNELS n name...' with n from 0 to 6)",
           line.number);
    for (size_t i = 2; i < line.tokens.size(); ++i) {
      const auto* name =
          std::find(std::begin(kChannelNames), std::end(kChannelNames), line.tokens[i]);
      if (name == std::end(kChannelNames))
        fail("unknown channel " + quoted(line.tokens[i]) + " (expected " + kAcceptedChannels + ")",
             line.number);
      const auto channel = static_cast<BvhChannel>(name - std::begin(kChannelNames));
      if (std::find(joint.channels.begin(), joint.channels.end(), channel) != joint.channels.end())
        fail("channel " + quoted(line.tokens[i]) + " repeats in " + block_name(block) +
                 " (each channel at most once)",
             line.number);
      joint.channels.push_back(channel);
    }
    if (static_cast<int>(joint.channels.size()) != count)
      fail("'CHANNELS " + std::to_string(count) + "' lists " +
               std::to_string(joint.channels.size()) +
               " channel names; the count must match: " + quoted(joined(line.tokens)),
           line.number);
    block.has_channels = true;
  }

  void parse_hierarchy() {
    Line line;
    if (!reader_.next(line)) fail("empty file: expected a BVH file starting with HIERARCHY", 1);
    if (line.tokens.size() != 1 || line.tokens[0] != "HIERARCHY")
      fail("missing HIERARCHY: the file starts with " + quoted(joined(line.tokens)) +
               " (expected the line 'HIERARCHY')",
           line.number);
    bool pending_open = false;  // a ROOT / JOINT / End Site line waits for its "{"
    bool pending_end_site = false;
    while (reader_.next(line)) {
      const std::string_view keyword = line.tokens[0];
      if (pending_open) {
        if (keyword != "{" || line.tokens.size() != 1)
          fail("expected '{' after the line " + std::to_string(header_line_) + ", found " +
                   quoted(joined(line.tokens)),
               line.number);
        open_block(
            pending_end_site ? stack_.back().joint : static_cast<int>(bvh_.joints.size()) - 1,
            pending_end_site, header_line_);
        pending_open = pending_end_site = false;
        continue;
      }
      if (keyword == "ROOT") {
        if (!bvh_.joints.empty())
          fail("second ROOT " + quoted(joined(line.tokens)) +
                   ": a file has exactly one ROOT (children are 'JOINT name' inside its braces)",
               line.number);
        add_joint(line, -1, pending_open);
        continue;
      }
      if (stack_.empty()) {
        if (bvh_.joints.empty())
          fail("expected 'ROOT <name>' after HIERARCHY, found " + quoted(joined(line.tokens)),
               line.number);
        if (keyword == "MOTION" && line.tokens.size() == 1) return;
        if (keyword == "}")
          fail("unbalanced braces: '}' without an open '{' (the ROOT block is already closed)",
               line.number);
        fail("unknown keyword " + quoted(keyword) + " after the ROOT block (expected MOTION)",
             line.number);
      }
      Block& block = stack_.back();
      if (keyword == "OFFSET") {
        BvhJoint& joint = bvh_.joints[static_cast<size_t>(block.joint)];
        if (block.end_site) {
          Eigen::Vector3d offset;
          parse_offset(line, block, offset);
          joint.end_site = offset;
        } else {
          parse_offset(line, block, joint.offset);
        }
      } else if (keyword == "}") {
        if (line.tokens.size() != 1)
          fail("unknown keyword " + quoted(joined(line.tokens)) +
                   " (expected '}' alone on its line)",
               line.number);
        if (!block.has_offset)
          fail(block_name(block) + " (line " + std::to_string(block.line) +
                   ") has no OFFSET (expected 'OFFSET x y z')",
               line.number);
        stack_.pop_back();
      } else if (block.end_site) {
        fail("unknown keyword " + quoted(keyword) + " in an End Site (expected OFFSET or })",
             line.number);
      } else if (keyword == "CHANNELS") {
        parse_channels(line, block);
      } else if (keyword == "JOINT") {
        block.has_children = true;
        add_joint(line, block.joint, pending_open);
      } else if (keyword == "End" && line.tokens.size() >= 2 && line.tokens[1] == "Site" &&
                 line.tokens.size() <= 3 && (line.tokens.size() == 2 || line.tokens[2] == "{")) {
        BvhJoint& joint = bvh_.joints[static_cast<size_t>(block.joint)];
        if (joint.end_site || pending_end_site)
          fail("second End Site in " + block_name(block) + " (at most one per joint)", line.number);
        joint.end_site = Eigen::Vector3d::Zero();  // marks it; its OFFSET fills it
        header_line_ = line.number;
        if (line.tokens.size() == 3) {
          open_block(block.joint, true, line.number);
        } else {
          pending_open = pending_end_site = true;
        }
      } else if (keyword == "{") {
        fail("unbalanced braces: '{' without a ROOT, JOINT or End Site line before it",
             line.number);
      } else if (keyword == "MOTION") {
        fail("unbalanced braces: " + block_name(block) + " opened at line " +
                 std::to_string(block.line) + " is not closed before MOTION",
             line.number);
      } else {
        fail("unknown keyword " + quoted(keyword) + " in " + block_name(block) +
                 " (expected OFFSET, CHANNELS, JOINT, End Site or })",
             line.number);
      }
    }
    const int end_line = reader_.line_number() + 1;
    if (bvh_.joints.empty()) fail("no ROOT: the file ends after HIERARCHY", end_line);
    if (pending_open)
      fail("the file ends before the '{' of the line " + std::to_string(header_line_), end_line);
    if (!stack_.empty())
      fail("unbalanced braces: " + block_name(stack_.back()) + " opened at line " +
               std::to_string(stack_.back().line) + " is not closed at the end of the file",
           end_line);
    fail(
        "missing MOTION section after the hierarchy (expected 'MOTION', 'Frames: n', "
        "'Frame Time: seconds' and the frames)",
        end_line);
  }

  void parse_motion() {
    const int motion_line = reader_.line_number();
    Line line;
    if (!reader_.next(line))
      fail("missing 'Frames:' line after MOTION (expected 'Frames: <count>')", motion_line + 1);
    if (line.tokens[0] != "Frames:")
      fail("missing 'Frames:' after MOTION, found " + quoted(joined(line.tokens)) +
               " (expected 'Frames: <count>')",
           line.number);
    int declared_frames = -1;
    if (line.tokens.size() != 2 || !parse_int(line.tokens[1], declared_frames) ||
        declared_frames < 0)
      fail("bad frame count " + quoted(joined(line.tokens)) +
               " (expected 'Frames: <count>', a positive integer)",
           line.number);
    if (declared_frames == 0)
      fail("zero frames: 'Frames: 0' (a BVH file needs at least one frame)", line.number);
    const int frames_line = line.number;

    if (!reader_.next(line))
      fail("missing 'Frame Time:' line (expected 'Frame Time: <seconds>')", frames_line + 1);
    if (line.tokens.size() < 2 || line.tokens[0] != "Frame" || line.tokens[1] != "Time:")
      fail("missing 'Frame Time:' after 'Frames:', found " + quoted(joined(line.tokens)) +
               " (expected 'Frame Time: <seconds>')",
           line.number);
    if (line.tokens.size() != 3 || !parse_double(line.tokens[2], bvh_.frame_time) ||
        !std::isfinite(bvh_.frame_time))
      fail("bad frame time " + quoted(joined(line.tokens)) +
               " (expected 'Frame Time: <seconds>', a positive number)",
           line.number);
    if (bvh_.frame_time <= 0)
      fail("frame time must be positive, found " + quoted(line.tokens[2]) +
               " (expected 'Frame Time: <seconds>')",
           line.number);

    const int channels = bvh_.num_channels();
    if (channels == 0)
      fail("the hierarchy has no channels, so frames cannot hold values", motion_line);
    parse_frames(declared_frames, channels, frames_line);
  }

  // The values after "Frame Time:". A frame ends at the end of a line once it holds
  // `channels` values; fewer values continue it on the next line.
  void parse_frames(int declared_frames, int channels, int frames_line) {
    const char* p = text_.data() + reader_.position();
    const char* const end = text_.data() + text_.size();
    int line = reader_.line_number() + 1;
    // Every value takes a character and a separator: a lying "Frames:" cannot make this
    // allocate more than a few times the file size.
    const long long fit = (static_cast<long long>(end - p) + 1) / (2LL * channels) + 1;
    Eigen::Index rows = static_cast<Eigen::Index>(std::min<long long>(declared_frames, fit));
    BvhFrames frames(rows, channels);

    int frame = 0;
    int in_frame = 0;          // values of the current frame so far
    int before_this_line = 0;  // of those, on earlier lines
    int frame_line = line;
    const auto frame_label = [&] {
      return "frame " + std::to_string(frame + 1) + " of " + std::to_string(declared_frames);
    };
    while (true) {
      while (p != end && is_space(*p)) {
        if (*p == '\n') {
          ++line;
          if (in_frame == channels) {
            ++frame;
            in_frame = 0;
          }
          before_this_line = in_frame;
        }
        ++p;
      }
      if (p == end) break;
      const char* token_end = p;
      while (token_end != end && !is_space(*token_end)) ++token_end;
      const std::string_view token(p, static_cast<size_t>(token_end - p));
      if (in_frame == 0) {
        if (frame == declared_frames)
          fail("more frame values than 'Frames: " + std::to_string(declared_frames) +
                   "' declares (line " + std::to_string(frames_line) +
                   "): expected the file to end after frame " + std::to_string(declared_frames),
               line);
        if (frame == rows) {
          rows = std::min<Eigen::Index>(2 * rows, declared_frames);
          frames.conservativeResize(rows, Eigen::NoChange);
        }
        frame_line = line;
      }
      if (in_frame == channels) {
        // Too many values: count the rest of this line for the message.
        int on_line = in_frame - before_this_line;
        for (const char* q = p; q != end && *q != '\n';) {
          while (q != end && is_blank(*q)) ++q;
          if (q == end || *q == '\n') break;
          ++on_line;
          while (q != end && !is_space(*q)) ++q;
        }
        const int count = before_this_line > 0 ? before_this_line : on_line;
        fail(frame_label() + " has " + std::to_string(count) + " values, expected " +
                 std::to_string(channels),
             frame_line);
      }
      double value;
      if (!parse_double(token, value))
        fail(frame_label() + ": value " + quoted(token) + " is not a number", frame_line);
      if (!std::isfinite(value))
        fail(frame_label() + ": value " + quoted(token) +
                 " is NaN or Inf (expected a finite number)",
             frame_line);
      frames(frame, in_frame++) = value;
      p = token_end;
    }
    if (in_frame == channels) {
      ++frame;
      in_frame = 0;
    }
    if (in_frame > 0)
      fail(frame_label() + " has " + std::to_string(in_frame) + " values, expected " +
               std::to_string(channels),
           frame_line);
    if (frame < declared_frames)
      fail("fewer frames than declared: 'Frames: " + std::to_string(declared_frames) +
               "' but the file ends after " + std::to_string(frame) + " frames",
           frames_line);
    bvh_.frames = std::move(frames);
  }

  std::string_view text_;
  const std::string& source_;
  LineReader reader_;
  BvhFile bvh_;
  std::vector<Block> stack_;
  std::map<std::string, int> first_line_of_name_;
  int header_line_ = 0;  // of the last ROOT / JOINT / End Site line
};

// The frame's values are the joints' channels, joint after joint in file order.
void local_transforms_unchecked(const BvhFile& bvh, int frame, JointTransforms& out) {
  out.resize(bvh.num_joints());
  const double* values = bvh.frames.row(frame).data();
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    Eigen::Vector3d translation = joint.offset;
    for (const BvhChannel channel : joint.channels) {
      const double value = *values++;
      if (is_rotation(channel)) {
        const double half = value * (kPi / 360.0);  // degrees to radians, halved
        Eigen::Quaterniond axis_rotation(std::cos(half), 0, 0, 0);
        axis_rotation.coeffs()[axis_of(channel)] = std::sin(half);
        rotation = rotation * axis_rotation;
      } else {
        translation[axis_of(channel)] = value;
      }
    }
    out.rotations[j] = rotation;
    out.translations[j] = translation;
  }
}

void check_frames(const BvhFile& bvh) {
  if (bvh.frames.cols() != bvh.num_channels())
    throw InputError("the frames have " + std::to_string(bvh.frames.cols()) +
                         " columns but the joints have " + std::to_string(bvh.num_channels()) +
                         " channels",
                     "frames");
}

void check_writable(const BvhFile& bvh) {
  if (bvh.joints.empty()) throw InputError("a BVH file needs a ROOT joint", "joints");
  std::vector<int> chain;  // ancestors of the previous joint, and itself
  std::set<std::string> names;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    const std::string where = "joints[" + std::to_string(j) + "]";
    if (j == 0 ? joint.parent != -1 : joint.parent < 0)
      throw InputError("joint '" + joint.name + "' has parent " + std::to_string(joint.parent) +
                           "; the first joint is the only root (parent -1)",
                       where);
    while (!chain.empty() && chain.back() != joint.parent) chain.pop_back();
    if (j > 0 && chain.empty())
      throw InputError("joint '" + joint.name + "' has parent " + std::to_string(joint.parent) +
                           ", which is not the previous joint or one of its ancestors "
                           "(joints must be in depth-first file order)",
                       where);
    chain.push_back(static_cast<int>(j));
    const std::string& name = joint.name;
    if (!is_valid_name(name))
      throw InputError("joint name " + quoted(name) + " cannot be written (" + kValidName + ")",
                       where);
    if (!names.insert(name).second) throw InputError("duplicate joint name " + quoted(name), where);
    if (joint.channels.size() > 6)
      throw InputError("joint '" + name + "' has " + std::to_string(joint.channels.size()) +
                           " channels; at most 6",
                       where);
    for (size_t c = 0; c < joint.channels.size(); ++c)
      if (std::find(joint.channels.begin(), joint.channels.begin() + static_cast<long>(c),
                    joint.channels[c]) != joint.channels.begin() + static_cast<long>(c))
        throw InputError(
            "joint '" + name + "' repeats channel " + bvh_channel_name(joint.channels[c]), where);
    if (!joint.offset.allFinite() || (joint.end_site && !joint.end_site->allFinite()))
      throw InputError("joint '" + name + "' has an offset that is not finite", where);
  }
  check_frames(bvh);
  if (bvh.num_channels() == 0) throw InputError("the joints have no channels", "joints");
  if (bvh.frames.rows() == 0) throw InputError("a BVH file needs at least one frame", "frames");
  if (!bvh.frames.allFinite()) throw InputError("a frame value is NaN or Inf", "frames");
  if (!std::isfinite(bvh.frame_time) || bvh.frame_time <= 0)
    throw InputError("frame time " + std::to_string(bvh.frame_time) + " is not positive",
                     "frame_time");
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_offset(std::string& out, int depth, const Eigen::Vector3d& offset) {
  out.append(static_cast<size_t>(depth), '\t');
  out += "OFFSET";
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    append_number(out, offset[k]);
  }
  out += '\n';
}

}  // namespace

const char* bvh_channel_name(BvhChannel channel) {
  return kChannelNames[static_cast<int>(channel)];
}

int BvhFile::num_channels() const {
  int count = 0;
  for (const BvhJoint& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

int BvhFile::find(const std::string& joint_name) const {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == joint_name) return static_cast<int>(j);
  return -1;
}

std::vector<int> BvhFile::parents() const {
  std::vector<int> result(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) result[j] = joints[j].parent;
  return result;
}

void BvhFile::local_transforms(int frame, JointTransforms& out) const {
  check_frames(*this);
  if (frame < 0 || frame >= num_frames())
    throw InputError("frame " + std::to_string(frame) + " is out of range (the file has " +
                         std::to_string(num_frames()) + " frames)",
                     "frames");
  local_transforms_unchecked(*this, frame, out);
}

BvhPositions BvhFile::world_positions() const {
  check_frames(*this);
  const std::vector<int> parent_of = parents();
  BvhPositions positions(num_frames(), 3 * num_joints());
  JointTransforms local, world;
  for (int frame = 0; frame < num_frames(); ++frame) {
    local_transforms_unchecked(*this, frame, local);
    forward_kinematics(parent_of, local, world);
    for (int j = 0; j < num_joints(); ++j)
      positions.block<1, 3>(frame, 3 * j) = world.translations[static_cast<size_t>(j)].transpose();
  }
  return positions;
}

BvhPositions BvhFile::world_positions(int joint, const Eigen::Vector3d& point_in_joint) const {
  check_frames(*this);
  if (joint < 0 || joint >= num_joints())
    throw InputError("joint " + std::to_string(joint) + " is out of range (the file has " +
                         std::to_string(num_joints()) + " joints)",
                     "joints");
  const std::vector<int> parent_of = parents();
  BvhPositions positions(num_frames(), 3);
  JointTransforms local, world;
  for (int frame = 0; frame < num_frames(); ++frame) {
    local_transforms_unchecked(*this, frame, local);
    forward_kinematics(parent_of, local, world);
    positions.row(frame) = world_point(world, joint, point_in_joint).transpose();
  }
  return positions;
}

bool operator==(const BvhFile& a, const BvhFile& b) {
  return a.joints == b.joints && a.frame_time == b.frame_time &&
         a.frames.rows() == b.frames.rows() && a.frames.cols() == b.frames.cols() &&
         (a.frames.array() == b.frames.array()).all();
}

BvhFile parse_bvh(std::string_view text, const std::string& source_name) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
  return Parser(text, source_name).parse();
}

BvhFile read_bvh(std::istream& in, const std::string& source_name) {
  const std::string text(std::istreambuf_iterator<char>(in), {});
  if (in.bad()) throw InputError("cannot read the BVH input", source_name);
  return parse_bvh(text, source_name);
}

BvhFile read_bvh_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the BVH file", path);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) {  // not seekable
    in.clear();
    return read_bvh(in, path);
  }
  std::string text(static_cast<size_t>(size), '\0');
  if (!in.read(text.data(), size)) throw InputError("cannot read the BVH file", path);
  return parse_bvh(text, path);
}

void write_bvh(std::ostream& out, const BvhFile& bvh) {
  check_writable(bvh);
  std::string text = "HIERARCHY\n";
  text.reserve(static_cast<size_t>(bvh.frames.size()) * 12 + bvh.joints.size() * 100);
  std::vector<int> open;  // joints whose block is open, root first
  const auto close_block = [&] {
    const BvhJoint& joint = bvh.joints[static_cast<size_t>(open.back())];
    const int depth = static_cast<int>(open.size());
    if (joint.end_site) {
      text.append(static_cast<size_t>(depth), '\t');
      text += "End Site\n";
      text.append(static_cast<size_t>(depth), '\t');
      text += "{\n";
      append_offset(text, depth + 1, *joint.end_site);
      text.append(static_cast<size_t>(depth), '\t');
      text += "}\n";
    }
    text.append(static_cast<size_t>(depth - 1), '\t');
    text += "}\n";
    open.pop_back();
  };
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    while (!open.empty() && open.back() != joint.parent) close_block();
    const size_t depth = open.size();
    text.append(depth, '\t');
    text += j == 0 ? "ROOT " : "JOINT ";
    text += joint.name;
    text += '\n';
    text.append(depth, '\t');
    text += "{\n";
    append_offset(text, static_cast<int>(depth) + 1, joint.offset);
    if (!joint.channels.empty()) {
      text.append(depth + 1, '\t');
      text += "CHANNELS " + std::to_string(joint.channels.size());
      for (const BvhChannel channel : joint.channels) {
        text += ' ';
        text += bvh_channel_name(channel);
      }
      text += '\n';
    }
    open.push_back(static_cast<int>(j));
  }
  while (!open.empty()) close_block();
  text += "MOTION\nFrames: " + std::to_string(bvh.num_frames()) + "\nFrame Time: ";
  append_number(text, bvh.frame_time);
  text += '\n';
  for (Eigen::Index frame = 0; frame < bvh.frames.rows(); ++frame) {
    for (Eigen::Index c = 0; c < bvh.frames.cols(); ++c) {
      if (c > 0) text += ' ';
      append_number(text, bvh.frames(frame, c));
    }
    text += '\n';
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw InputError("cannot write the BVH output");
}

void write_bvh_file(const std::string& path, const BvhFile& bvh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("cannot open the BVH file for writing", path);
  write_bvh(out, bvh);
  out.close();
  if (!out) throw InputError("cannot write the BVH file", path);
}

}  // namespace svr
