#include "formats/npz.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "unit/formats/npy_test_util.h"

namespace svr::npz {
namespace {

using npy::Array;
using npy::DType;

using test::expect_input_error;
using test::input_error_of;

void put(std::string& out, std::uint64_t value, int width) {
  for (int i = 0; i < width; ++i) out += static_cast<char>((value >> (8 * i)) & 0xff);
}
std::uint64_t get(const std::string& bytes, std::size_t position, int width) {
  std::uint64_t value = 0;
  for (int i = 0; i < width; ++i)
    value |= std::uint64_t{static_cast<unsigned char>(bytes[position + i])} << (8 * i);
  return value;
}
void patch(std::string& bytes, std::size_t position, std::uint64_t value, int width) {
  std::string field;
  put(field, value, width);
  bytes.replace(position, field.size(), field);
}

// Offset of the index-th central directory header of a non-ZIP64, comment-less archive.
std::size_t central_header(const std::string& zip, int index) {
  std::size_t position = get(zip, zip.size() - 22 + 16, 4);
  for (int i = 0; i < index; ++i)
    position += 46 + get(zip, position + 28, 2) + get(zip, position + 30, 2);
  return position;
}

std::string deflate_raw(const std::string& data) {
  z_stream stream{};
  EXPECT_EQ(deflateInit2(&stream, Z_BEST_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY),
            Z_OK);
  std::string out(deflateBound(&stream, data.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  stream.avail_in = static_cast<uInt>(data.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&stream, Z_FINISH), Z_STREAM_END);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return out;
}

// A ZIP writer independent of npz::encode, for the layouts other writers produce.
struct ZipLayout {
  bool deflate = false;
  bool zip64_local = false;    // 0xffffffff sizes and a ZIP64 extra in local headers, as np.savez
  bool zip64_central = false;  // sizes and offset only in the central directory's ZIP64 extra
  bool zip64_end = false;      // ZIP64 end record and locator
  std::string comment;
};

std::string build_zip(const std::vector<std::pair<std::string, std::string>>& files,
                      const ZipLayout& layout) {
  std::string out, directory;
  for (const auto& [file_name, data] : files) {
    const std::string stored = layout.deflate ? deflate_raw(data) : data;
    const auto crc = static_cast<std::uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
    const std::uint64_t offset = out.size();
    const int method = layout.deflate ? 8 : 0;
    put(out, 0x04034b50, 4), put(out, 45, 2), put(out, 0, 2), put(out, method, 2), put(out, 0, 4);
    put(out, crc, 4);
    put(out, layout.zip64_local ? 0xffffffff : stored.size(), 4);
    put(out, layout.zip64_local ? 0xffffffff : data.size(), 4);
    put(out, file_name.size(), 2), put(out, layout.zip64_local ? 20 : 0, 2);
    out += file_name;
    if (layout.zip64_local)
      put(out, 1, 2), put(out, 16, 2), put(out, data.size(), 8), put(out, stored.size(), 8);
    out += stored;

    put(directory, 0x02014b50, 4), put(directory, 45, 2), put(directory, 45, 2),
        put(directory, 0, 2);
    put(directory, method, 2), put(directory, 0, 4), put(directory, crc, 4);
    put(directory, layout.zip64_central ? 0xffffffff : stored.size(), 4);
    put(directory, layout.zip64_central ? 0xffffffff : data.size(), 4);
    put(directory, file_name.size(), 2), put(directory, layout.zip64_central ? 28 : 0, 2);
    put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 4);
    put(directory, layout.zip64_central ? 0xffffffff : offset, 4);
    directory += file_name;
    if (layout.zip64_central) {
      put(directory, 1, 2), put(directory, 24, 2);
      put(directory, data.size(), 8), put(directory, stored.size(), 8), put(directory, offset, 8);
    }
  }
  const std::uint64_t directory_offset = out.size();
  out += directory;
  if (layout.zip64_end) {
    const std::uint64_t end_offset = out.size();
    put(out, 0x06064b50, 4), put(out, 44, 8), put(out, 45, 2), put(out, 45, 2), put(out, 0, 4),
        put(out, 0, 4);
    put(out, files.size(), 8), put(out, files.size(), 8), put(out, directory.size(), 8);
    put(out, directory_offset, 8);
    put(out, 0x07064b50, 4), put(out, 0, 4), put(out, end_offset, 8), put(out, 1, 4);
  }
  put(out, 0x06054b50, 4), put(out, 0, 4);
  put(out, layout.zip64_end ? 0xffff : files.size(), 2),
      put(out, layout.zip64_end ? 0xffff : files.size(), 2);
  put(out, layout.zip64_end ? 0xffffffff : directory.size(), 4);
  put(out, layout.zip64_end ? 0xffffffff : directory_offset, 4);
  put(out, layout.comment.size(), 2);
  return out + layout.comment;
}

Entries sample_entries() {
  const std::vector<float> positions = {0.5f, -1.25f, 3.0f, 4.0f, 5.5f, 6.0f};
  const std::vector<std::int32_t> labels = {3, -1, 2147483647};
  const std::vector<std::uint8_t> flags = {0, 1, 255};
  Array scale;
  scale.dtype = DType::float64;
  scale.shape = {2};
  const double scale_values[] = {0.1, -2.0};
  scale.data.resize(sizeof scale_values);
  std::memcpy(scale.data.data(), scale_values, sizeof scale_values);
  return {{"positions", Array::from_float32(positions.data(), {1, 2, 3})},
          {"labels", Array::from_int32(labels.data(), {3})},
          {"flags", Array::from_uint8(flags.data(), {3})},
          {"names", Array::from_strings({"walk", "ジャンプ", "café"})},
          {"title", Array::from_string("dançe 🕺")},
          {"scale", scale},
          {"empty", Array::from_float32(nullptr, {0, 3})}};
}

void expect_same(const Entries& actual, const Entries& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i) {
    SCOPED_TRACE(expected[i].first);
    EXPECT_EQ(actual[i].first, expected[i].first);
    EXPECT_EQ(actual[i].second.dtype, expected[i].second.dtype);
    EXPECT_EQ(actual[i].second.shape, expected[i].second.shape);
    EXPECT_EQ(actual[i].second.string_width, expected[i].second.string_width);
    EXPECT_EQ(actual[i].second.data, expected[i].second.data);
  }
}

std::string descr_of(const Array& array) {
  switch (array.dtype) {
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
      return "<U" + std::to_string(array.string_width);
  }
  return "?";
}

template <typename T>
std::vector<T> raw_values(const Array& array) {
  std::vector<T> values(array.data.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), array.data.data(), array.data.size());
  return values;
}

// Compares one decoded array with its expected.json listing ("descr", "shape", "values").
void expect_listed(const Array& array, const nlohmann::ordered_json& listing,
                   const std::string& where) {
  SCOPED_TRACE(where);
  std::string descr = listing["descr"];
  if (descr[0] == '>')
    descr[0] = descr == ">u1" || descr == ">b1" ? '|' : '<';  // decode swaps to little-endian
  EXPECT_EQ(descr_of(array), descr);
  EXPECT_EQ(array.shape, listing["shape"].get<std::vector<std::size_t>>());
  const auto& values = listing["values"];
  if (array.dtype == DType::unicode) {
    EXPECT_EQ(array.to_strings(where), values.get<std::vector<std::string>>());
  } else if (array.dtype == DType::float64) {
    EXPECT_EQ(raw_values<double>(array), values.get<std::vector<double>>());
  } else if (array.dtype == DType::int64) {
    EXPECT_EQ(raw_values<std::int64_t>(array), values.get<std::vector<std::int64_t>>());
  } else if (array.dtype == DType::float32) {
    std::vector<float> expected;
    for (double value : values) expected.push_back(static_cast<float>(value));
    EXPECT_EQ(array.to_float32(where), expected);
  } else {
    EXPECT_EQ(array.to_int32(where), values.get<std::vector<std::int32_t>>());
  }
}

nlohmann::ordered_json expected_fixtures() {
  return nlohmann::ordered_json::parse(test::npz_fixture("expected.json"))["files"];
}

TEST(Npz, RoundTrips) {
  const Entries entries = sample_entries();
  expect_same(decode(encode(entries), "test.npz"), entries);
  EXPECT_TRUE(decode(encode({}), "empty.npz").empty());
  EXPECT_EQ(encode({}).size(), 22u);
}

TEST(Npz, EncodesDeterministically) {
  const std::string zip = encode(sample_entries());
  EXPECT_EQ(zip, encode(sample_entries()));
  EXPECT_EQ(get(zip, 0, 4), 0x04034b50u);
  EXPECT_EQ(get(zip, 4, 2), 20u);     // version needed
  EXPECT_EQ(get(zip, 8, 2), 0u);      // stored
  EXPECT_EQ(get(zip, 10, 2), 0u);     // 00:00
  EXPECT_EQ(get(zip, 12, 2), 0x21u);  // 1980-01-01
  EXPECT_EQ(zip.substr(30, 13), "positions.npy");
}

TEST(Npz, ReadsNumpySavezAndSavezCompressed) {
  const nlohmann::ordered_json expected = expected_fixtures();
  for (const std::string file : {"savez.npz", "savez_compressed.npz"}) {
    SCOPED_TRACE(file);
    const Entries entries = decode(test::npz_fixture(file), file);
    const auto& listing = expected[file];
    ASSERT_EQ(entries.size(), listing.size());
    std::size_t index = 0;
    for (const auto& [name, array_listing] : listing.items()) {
      EXPECT_EQ(entries[index].first, name);
      expect_listed(entries[index].second, array_listing, file + ": " + name);
      ++index;
    }
  }
}

TEST(Npz, ReadsNumpyNpyFixtures) {
  const nlohmann::ordered_json expected = expected_fixtures();
  for (const std::string file : {"array_f4.npy", "array_f8_v2.npy", "array_i4_big_endian.npy"}) {
    expect_listed(npy::decode(test::npz_fixture(file), file), expected[file], file);
  }
}

TEST(Npz, ReadsOtherZipLayouts) {
  const Entries entries = sample_entries();
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [name, array] : entries) files.emplace_back(name + ".npy", npy::encode(array));
  for (int variant = 0; variant < 32; ++variant) {
    ZipLayout layout;
    layout.deflate = variant & 1;
    layout.zip64_local = variant & 2;
    layout.zip64_central = variant & 4;
    layout.zip64_end = variant & 8;
    if (variant & 16) layout.comment = "a comment with PK\x05\x06 inside";
    SCOPED_TRACE(variant);
    expect_same(decode(build_zip(files, layout), "layout.npz"), entries);
  }
}

TEST(Npz, RejectsEveryTruncation) {
  const std::int32_t values[] = {1, 2};
  const std::string stored =
      encode({{"a", Array::from_int32(values, {2})}, {"b", Array::from_string("x")}});
  const std::string compressed = test::npz_fixture("savez_compressed.npz");
  for (const std::string* zip : {&stored, &compressed}) {
    for (std::size_t length = 0; length < zip->size(); ++length) {
      EXPECT_THROW(decode(std::string_view(*zip).substr(0, length), "cut.npz"), InputError)
          << length;
    }
  }
}

TEST(Npz, NamesTheEntryFailingItsCrc) {
  const std::int32_t values[] = {1, 2};
  std::string zip =
      encode({{"a", Array::from_int32(values, {2})}, {"b", Array::from_int32(values, {2})}});
  zip[central_header(zip, 0) - 1] ^= 0x40;  // last data byte of b.npy, just before the directory
  try {
    decode(zip, "flipped.npz");
    FAIL() << "no InputError thrown";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("entry 'b.npy' is corrupt: its CRC-32 is"),
              std::string::npos)
        << error.what();
    EXPECT_EQ(error.where(), "flipped.npz");
  }
}

TEST(Npz, SurvivesEveryFlippedByte) {
  const std::string stored = encode(sample_entries());
  const std::string compressed = test::npz_fixture("savez_compressed.npz");
  for (const std::string* original : {&stored, &compressed}) {
    for (std::size_t position = 0; position < original->size(); ++position) {
      for (const char mask : {'\x01', '\x80', '\xff'}) {
        std::string zip = *original;
        zip[position] ^= mask;
        try {
          decode(zip, "flipped.npz");
        } catch (const InputError&) {
        }
      }
    }
  }
}

TEST(Npz, RejectsUnsupportedEntries) {
  const std::uint8_t byte = 7;
  const std::string zip = encode({{"readme", Array::from_uint8(&byte, {1})}});
  const std::size_t central = central_header(zip, 0);

  std::string renamed = zip;
  for (std::size_t at = renamed.find("readme.npy"); at != std::string::npos;
       at = renamed.find("readme.npy", at)) {
    renamed.replace(at, 10, "readme.txt");
  }
  expect_input_error([&] { decode(renamed, "x.npz"); }, "entry 'readme.txt' is not a .npy file");

  std::string bzip2 = zip;
  patch(bzip2, central + 10, 12, 2);
  expect_input_error([&] { decode(bzip2, "x.npz"); },
                     "uses compression method 12; supported: 0 (stored), 8 (deflate)");

  std::string encrypted = zip;
  patch(encrypted, central + 8, 1, 2);
  expect_input_error([&] { decode(encrypted, "x.npz"); }, "entry 'readme.npy' is encrypted");

  std::string marked = zip;
  patch(marked, central + 20, 0xffffffff, 4);
  expect_input_error([&] { decode(marked, "x.npz"); }, "no valid ZIP64 extra field");

  expect_input_error([&] { decode("PK\x03\x04 and nothing else", "x.npz"); },
                     "no end of central directory record");
  expect_input_error([&] { decode(zip + "trailing", "x.npz"); },
                     "no end of central directory record");
}

TEST(Npz, RejectsInconsistentArchives) {
  const std::uint8_t byte = 7;
  const Array array = Array::from_uint8(&byte, {1});
  const std::string zip = encode({{"a", array}, {"b", array}});
  const std::size_t first = central_header(zip, 0), second = central_header(zip, 1);

  std::string duplicate = zip;
  duplicate.replace(duplicate.find("b.npy"), 1, "a");
  duplicate.replace(second + 46, 1, "a");
  expect_input_error([&] { decode(duplicate, "x.npz"); }, "entry 'a.npy' appears twice");

  std::string overlapping = zip;
  patch(overlapping, first + 20, get(zip, first + 20, 4) + 10, 4);
  expect_input_error([&] { decode(overlapping, "x.npz"); }, "entries 'a.npy' and 'b.npy' overlap");

  std::string misplaced = zip;
  patch(misplaced, second + 42, 1, 4);
  expect_input_error([&] { decode(misplaced, "x.npz"); }, "no local header for entry 'b.npy'");

  std::string sizes = zip;
  patch(sizes, first + 24, 2, 4);
  expect_input_error([&] { decode(sizes, "x.npz"); }, "stored entry 'a.npy' has a compressed size");

  std::string count = zip;
  patch(count, zip.size() - 22 + 8, 3, 2), patch(count, zip.size() - 22 + 10, 3, 2);
  expect_input_error([&] { decode(count, "x.npz"); }, "the end record counts 3 entries");

  const std::string npy = npy::encode(array);
  ZipLayout deflated;
  deflated.deflate = true;
  std::string longer = build_zip({{"a.npy", npy}}, deflated);
  patch(longer, central_header(longer, 0) + 24, npy.size() - 1, 4);
  expect_input_error([&] { decode(longer, "x.npz"); }, "inflates to more than the");
  std::string shorter = build_zip({{"a.npy", npy}}, deflated);
  patch(shorter, central_header(shorter, 0) + 24, npy.size() + 1, 4);
  expect_input_error([&] { decode(shorter, "x.npz"); },
                     "inflates to " + std::to_string(npy.size()) + " bytes");
  std::string bomb = build_zip({{"a.npy", npy}}, deflated);
  patch(bomb, central_header(bomb, 0) + 24, 0xfffffff0, 4);
  expect_input_error([&] { decode(bomb, "x.npz"); }, "more than deflate can produce");

  try {
    decode(build_zip({{"bad.npy", "\x93NUMPY\x01\x00"}}, {}), "x.npz");
    FAIL() << "no InputError thrown";
  } catch (const InputError& error) {
    EXPECT_EQ(error.where(), "x.npz: bad.npy");
  }
  expect_input_error(
      [&] {
        encode({{"a", array}, {"a", array}});
      },
      "the .npz entry name 'a' repeats");
}

TEST(Npz, WritesZip64EndRecordForManyEntries) {
  const std::uint8_t byte = 1;
  const Array array = Array::from_uint8(&byte, {});
  Entries entries;
  for (int i = 0; i < 0x10000; ++i) entries.emplace_back(std::to_string(i), array);
  const std::string zip = encode(entries);
  EXPECT_EQ(get(zip, zip.size() - 22 - 20, 4), 0x07064b50u);  // ZIP64 locator
  const Entries decoded = decode(zip, "many.npz");
  ASSERT_EQ(decoded.size(), entries.size());
  EXPECT_EQ(decoded.back().first, "65535");
}

bool numpy_available() {
  return std::filesystem::exists("/usr/bin/python3") &&
         std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
}

TEST(Npz, NumpyReadsWhatEncodeWrites) {
  if (!numpy_available()) GTEST_SKIP() << "numpy not available: skipping the numpy round trip";
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / ("svr_npz_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(directory);
  const std::filesystem::path npz_path = directory / "sample.npz";
  const std::filesystem::path npy_path = directory / "positions.npy";
  const Entries entries = sample_entries();
  std::ofstream(npz_path, std::ios::binary) << encode(entries);
  std::ofstream(npy_path, std::ios::binary) << npy::encode(entries[0].second);

  // Escapes keep the script ASCII whatever the locale; single quotes are the shell's.
  const std::string script =
      "import sys, numpy as np\n"
      "d = np.load(sys.argv[1], allow_pickle=False)\n"
      "assert list(d.keys()) == [\"positions\", \"labels\", \"flags\", \"names\", \"title\", "
      "\"scale\", \"empty\"], list(d.keys())\n"
      "p = d[\"positions\"]\n"
      "assert p.dtype == np.float32 and p.shape == (1, 2, 3), (p.dtype, p.shape)\n"
      "assert p.tolist() == [[[0.5, -1.25, 3.0], [4.0, 5.5, 6.0]]], p\n"
      "assert d[\"labels\"].dtype == np.int32 and d[\"labels\"].tolist() == [3, -1, 2147483647]\n"
      "assert d[\"flags\"].dtype == np.uint8 and d[\"flags\"].tolist() == [0, 1, 255]\n"
      "assert d[\"names\"].dtype == np.dtype(\"<U4\"), d[\"names\"].dtype\n"
      "assert d[\"names\"].tolist() == [\"walk\", \"\\u30b8\\u30e3\\u30f3\\u30d7\", \"caf\\xe9\"], "
      "d[\"names\"]\n"
      "assert d[\"title\"].shape == () and d[\"title\"][()] == \"dan\\xe7e \\U0001f57a\", "
      "d[\"title\"]\n"
      "assert d[\"scale\"].dtype == np.float64 and d[\"scale\"].tolist() == [0.1, -2.0]\n"
      "assert d[\"empty\"].shape == (0, 3)\n"
      "assert np.array_equal(np.load(sys.argv[2]), p)\n";
  const std::string command = "/usr/bin/python3 -c '" + script + "' '" + npz_path.string() + "' '" +
                              npy_path.string() + "'";
  const int status = std::system(command.c_str());
  std::filesystem::remove_all(directory);
  EXPECT_EQ(status, 0) << "numpy could not read what npz::encode wrote (its assertion is above)";
}

}  // namespace
}  // namespace svr::npz

namespace svr::npz {
namespace {

TEST(NpzReaders, NameTheArrayAndTheFileKind) {
  const float values[6] = {1, 2, 3, 4, 5, 6};
  const std::int32_t one = 7;
  const Entries entries = {{"m", Array::from_float32(values, {2, 3})},
                           {"s", Array::from_string("text")},
                           {"i", Array::from_int32(&one, {})},
                           {"two", Array::from_strings({"a", "b"})}};
  EXPECT_EQ(floats(entries, "m", {2, 3}, "test file", "t.npz"), std::vector<float>(values, values + 6));
  EXPECT_EQ(one_string(entries, "s", "test file", "t.npz"), "text");
  EXPECT_EQ(one_int(entries, "i", "test file", "t.npz"), 7);
  EXPECT_EQ(&need(entries, "s", "test file", "t.npz"), find(entries, "s"));
  EXPECT_EQ(input_error_of([&] { need(entries, "x", "test file", "t.npz"); }), "test file has no 'x'");
  EXPECT_EQ(input_error_of([&] { floats(entries, "m", {3, 2}, "test file", "t.npz"); }), "'m' is (2, 3), expected (3, 2)");
  EXPECT_EQ(input_error_of([&] { one_string(entries, "two", "test file", "t.npz"); }), "'two' must be one string");
  EXPECT_THROW(one_int(entries, "s", "test file", "t.npz"), InputError);
}

}  // namespace
}  // namespace svr::npz
