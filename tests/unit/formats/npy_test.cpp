#include "formats/npy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/error.h"
#include "unit/formats/npy_test_util.h"

namespace svr::npy {
namespace {

using test::expect_input_error;
using test::input_error_of;

// A .npy file with `dict` as its header, padded like numpy to `alignment` bytes.
std::string npy_with_header(const std::string& dict, std::string_view data, int major = 1,
                            std::size_t alignment = 64) {
  const std::size_t length_size = major == 1 ? 2 : 4;
  std::string header = dict;
  while ((8 + length_size + header.size() + 1) % alignment != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  for (std::size_t i = 0; i < length_size; ++i)
    out += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  return out + header + std::string(data);
}

template <typename T>
Array raw_array(DType dtype, const std::vector<T>& values, std::vector<std::size_t> shape) {
  Array array;
  array.dtype = dtype;
  array.shape = std::move(shape);
  array.data.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(array.data.data(), values.data(), array.data.size());
  return array;
}

void expect_same(const Array& actual, const Array& expected) {
  EXPECT_EQ(actual.dtype, expected.dtype);
  EXPECT_EQ(actual.shape, expected.shape);
  EXPECT_EQ(actual.string_width, expected.string_width);
  EXPECT_EQ(actual.data, expected.data);
}

std::vector<std::vector<std::size_t>> test_shapes() {
  return {{}, {1}, {7}, {2, 3, 4}, {0}, {3, 0, 2}};
}

std::size_t product(const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t dimension : shape) count *= dimension;
  return count;
}

std::vector<Array> one_of_each_dtype(const std::vector<std::size_t>& shape) {
  const std::size_t count = product(shape);
  std::vector<float> f4(count);
  std::vector<double> f8(count);
  std::vector<std::int32_t> i4(count);
  std::vector<std::int64_t> i8(count);
  std::vector<std::uint8_t> u1(count), b1(count);
  std::vector<std::string> strings(count);
  for (std::size_t i = 0; i < count; ++i) {
    f4[i] = static_cast<float>(i) * 0.25f - 1.0f;
    f8[i] = static_cast<double>(i) / 3.0;
    i4[i] = static_cast<std::int32_t>(i) * -1000003;
    i8[i] = static_cast<std::int64_t>(i) << 40;
    u1[i] = static_cast<std::uint8_t>(i * 37);
    b1[i] = i % 2;
    strings[i] = std::string(i % 4, 'x') + "é";
  }
  Array unicode = Array::from_strings(strings);
  unicode.shape = shape;
  return {Array::from_float32(f4.data(), shape),
          raw_array(DType::float64, f8, shape),
          Array::from_int32(i4.data(), shape),
          raw_array(DType::int64, i8, shape),
          Array::from_uint8(u1.data(), shape),
          raw_array(DType::bool8, b1, shape),
          unicode};
}

TEST(Npy, RoundTripsEveryDtypeAndShape) {
  for (const auto& shape : test_shapes()) {
    for (const Array& array : one_of_each_dtype(shape)) {
      SCOPED_TRACE("dtype " + std::to_string(static_cast<int>(array.dtype)) + ", " +
                   std::to_string(shape.size()) + " dimensions");
      const std::string bytes = encode(array);
      EXPECT_EQ((bytes.size() - array.data.size()) % 64, 0u);
      expect_same(decode(bytes, "test.npy"), array);
    }
  }
}

TEST(Npy, WritesTheHeaderAsNumpyDoes) {
  const std::vector<float> values(3 * 21 * 3, 0.5f);
  const std::string bytes = encode(Array::from_float32(values.data(), {3, 21, 3}));
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 21, 3), }";
  const std::string header = dict + std::string(20, ' ');  // numpy's room to grow the first axis
  ASSERT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header_length =
      static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  EXPECT_EQ((10 + header_length) % 64, 0u);
  ASSERT_EQ(bytes.size(), 10 + header_length + values.size() * 4);
  const std::string written = bytes.substr(10, header_length);
  EXPECT_EQ(written.substr(0, header.size()), header);
  EXPECT_EQ(written.find_first_not_of(' ', header.size()), header_length - 1);
  EXPECT_EQ(written.back(), '\n');

  const std::uint8_t one = 1;
  EXPECT_NE(encode(Array::from_uint8(&one, {1}))
                .find("'descr': '|u1', 'fortran_order': False, 'shape': (1,), }"),
            std::string::npos);
  EXPECT_NE(encode(Array::from_string("x"))
                .find("'descr': '<U1', 'fortran_order': False, 'shape': (), } "),
            std::string::npos);
}

TEST(Npy, MatchesNumpyByteForByte) {
  const std::string file = test::npz_fixture("array_f4.npy");
  const Array array = decode(file, "array_f4.npy");
  EXPECT_EQ(array.shape, (std::vector<std::size_t>{2, 5, 3}));
  EXPECT_EQ(encode(array), file);
}

TEST(Npy, ReadsNumpyVersion2AndBigEndianFixtures) {
  const Array version2 = decode(test::npz_fixture("array_f8_v2.npy"), "array_f8_v2.npy");
  EXPECT_EQ(version2.dtype, DType::float64);
  EXPECT_EQ(version2.shape, (std::vector<std::size_t>{2, 2}));
  EXPECT_EQ(version2.to_float32("v2").size(), 4u);

  const Array big_endian = decode(test::npz_fixture("array_i4_big_endian.npy"), "array_i4_big_endian.npy");
  EXPECT_EQ(big_endian.dtype, DType::int32);
  EXPECT_EQ(big_endian.to_int32("big"),
            (std::vector<std::int32_t>{1, -2, 70000, std::numeric_limits<std::int32_t>::min()}));
}

TEST(Npy, ReadsOtherHeaderSpellings) {
  const std::string data = std::string("\x01\x00\x00\x00\x02\x00\x00\x00", 8);
  for (const std::string& dict : {
           std::string("{'shape': (2,), 'fortran_order': False, 'descr': '<i4'}"),  // any key order
           std::string("{\"descr\": \"<i4\", \"fortran_order\": False, \"shape\": (2L,)}"),
           std::string("{'descr':'=i4','fortran_order':False,'shape':(2,),}"),
           std::string("  {'descr': '<i4', 'fortran_order': False, 'shape': ( 2 , ) , }  \n"),
       }) {
    SCOPED_TRACE(dict);
    EXPECT_EQ(decode(npy_with_header(dict, data), "x").to_int32("x"),
              (std::vector<std::int32_t>{1, 2}));
  }
  const std::string dict = "{'descr': '<i4', 'fortran_order': False, 'shape': (2,), }";
  EXPECT_EQ(decode(npy_with_header(dict, data, 1, 16), "old numpy").to_int32("x").size(), 2u);
  EXPECT_EQ(decode(npy_with_header(dict, data, 2), "v2").to_int32("x").size(), 2u);
  EXPECT_EQ(decode(npy_with_header(dict, data, 3), "v3").to_int32("x").size(), 2u);
  const std::string big = std::string("\x3f\x80\x00\x00", 4);
  EXPECT_EQ(
      decode(npy_with_header("{'descr': '>f4', 'fortran_order': False, 'shape': (), }", big), "x")
          .to_float32("x"),
      std::vector<float>{1.0f});
  EXPECT_EQ(
      decode(npy_with_header("{'descr': '<u1', 'fortran_order': False, 'shape': (1,), }", "\x07"),
             "x")
          .to_int32("x"),
      std::vector<std::int32_t>{7});
  // Fortran order is the same layout when at most one dimension exceeds 1.
  EXPECT_EQ(
      decode(npy_with_header("{'descr': '<i4', 'fortran_order': True, 'shape': (1, 2), }", data),
             "x")
          .to_int32("x"),
      (std::vector<std::int32_t>{1, 2}));
}

TEST(Npy, StringsRoundTripThroughUtf32) {
  const std::vector<std::string> values = {"walk", "ジャンプ", "café", "🕺", ""};
  const Array array = Array::from_strings(values);
  EXPECT_EQ(array.dtype, DType::unicode);
  EXPECT_EQ(array.shape, std::vector<std::size_t>{5});
  EXPECT_EQ(array.string_width, 4u);
  EXPECT_EQ(array.data.size(), 5u * 4 * 4);
  EXPECT_EQ(decode(encode(array), "x").to_strings("x"), values);

  const Array scalar = Array::from_string("dançe ⚡");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.string_width, 7u);
  EXPECT_EQ(decode(encode(scalar), "x").to_strings("x"), std::vector<std::string>{"dançe ⚡"});
  EXPECT_EQ(Array::from_string("").string_width, 1u);
  EXPECT_EQ(Array::from_string("").to_strings("x"), std::vector<std::string>{""});
  EXPECT_EQ(Array::from_strings({}).string_width, 1u);
  EXPECT_TRUE(Array::from_strings({}).to_strings("x").empty());

  for (const std::string& invalid :
       {std::string("\xff"), std::string("a\xc3"), std::string("\xc0\xaf"),
        std::string("\xed\xa0\x80"), std::string("\xf4\x90\x80\x80")}) {
    expect_input_error(
        [&] {
          Array::from_strings({"fine", invalid});
        },
        "string 1 is not valid UTF-8");
  }
  Array surrogate = Array::from_string("ab");
  surrogate.data[4] = 0x00, surrogate.data[5] = 0xd8;
  expect_input_error([&] { surrogate.to_strings("names"); }, "0xd800");
}

TEST(Npy, ConvertsBetweenNumericTypes) {
  const std::vector<double> doubles = {1.0, -2.0, 3.0e9 / 1e9};
  const Array f8 = raw_array(DType::float64, doubles, {3});
  EXPECT_EQ(f8.to_float32("x"), (std::vector<float>{1.0f, -2.0f, 3.0f}));
  EXPECT_EQ(f8.to_int32("x"), (std::vector<std::int32_t>{1, -2, 3}));
  const std::vector<std::uint8_t> flags = {0, 1, 2};
  EXPECT_EQ(raw_array(DType::bool8, flags, {3}).to_int32("x"),
            (std::vector<std::int32_t>{0, 1, 1}));
  EXPECT_EQ(Array::from_uint8(flags.data(), {3}).to_float32("x"), (std::vector<float>{0, 1, 2}));
  const std::vector<std::int64_t> longs = {-5, std::numeric_limits<std::int32_t>::max()};
  EXPECT_EQ(raw_array(DType::int64, longs, {2}).to_int32("x"),
            (std::vector<std::int32_t>{-5, 2147483647}));
  const std::int32_t ints[] = {7, -8};
  EXPECT_EQ(Array::from_int32(ints, {2}).to_float32("x"), (std::vector<float>{7, -8}));
  const double infinity = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(
      std::isinf(raw_array(DType::float64, std::vector<double>{infinity}, {}).to_float32("x")[0]));
}

TEST(Npy, RejectsValuesThatDoNotFit) {
  const auto f8 = [](double value) {
    return raw_array(DType::float64, std::vector<double>{0.0, value}, {2});
  };
  expect_input_error([&] { f8(2.5).to_int32("labels"); },
                     "element 1 of the float64 array is 2.5, not an integer");
  expect_input_error([&] { f8(std::nan("")).to_int32("labels"); }, "not an integer");
  expect_input_error([&] { f8(3e9).to_int32("labels"); }, "outside the int32 range");
  expect_input_error([&] { f8(std::numeric_limits<double>::infinity()).to_int32("labels"); },
                     "outside the int32 range");
  expect_input_error([&] { f8(1e300).to_float32("positions"); }, "outside the float32 range");
  const std::vector<std::int64_t> longs = {1, -3000000000};
  expect_input_error([&] { raw_array(DType::int64, longs, {2}).to_int32("x"); },
                     "-3000000000, outside the int32 range");
  const std::vector<float> floats = {0.5f};
  expect_input_error([&] { Array::from_float32(floats.data(), {1}).to_int32("x"); },
                     "not an integer");

  const Array strings = Array::from_strings({"a"});
  expect_input_error([&] { strings.to_float32("names"); }, "cannot be read as float32");
  expect_input_error([&] { strings.to_int32("names"); }, "cannot be read as int32");
  expect_input_error([&] { Array::from_float32(floats.data(), {1}).to_strings("x"); },
                     "cannot be read as strings");
  try {
    f8(2.5).to_int32("labels");
  } catch (const InputError& error) {
    EXPECT_EQ(error.where(), "labels");
  }
  Array inconsistent = Array::from_float32(floats.data(), {1});
  inconsistent.shape = {2};
  expect_input_error([&] { inconsistent.to_float32("x"); },
                     "array data has 4 bytes, shape (2,) of '<f4' needs 8");
  expect_input_error([&] { encode(inconsistent); }, "needs 8");
}

TEST(Npy, RejectsMalformedFiles) {
  const std::string data(8, '\0');
  const auto with = [&](const std::string& dict) { return npy_with_header(dict, data); };
  const auto rejects = [&](const std::string& bytes, const std::string& expected_part) {
    SCOPED_TRACE(expected_part);
    expect_input_error([&] { decode(bytes, "bad.npy"); }, expected_part);
  };
  rejects("PK\x03\x04 not a npy at all", "not a .npy file: it starts with 'PK\\x03\\x04 n'");
  rejects("", "truncated .npy file");
  rejects(std::string("\x93NUMPY\x04\x00\x10\x00", 10), "unsupported .npy format version 4.0");
  rejects(std::string("\x93NUMPY\x01\x00\xff\x00{}", 12),
          "truncated .npy header: it says 255 bytes, only 2 follow");
  rejects(with("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 1, 3), }"),
          "np.ascontiguousarray");
  rejects(with("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }"),
          "object arrays (dtype '|O')");
  rejects(with("{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (2,), }"),
          "structured dtypes");
  rejects(with("{'descr': '<c8', 'fortran_order': False, 'shape': (1,), }"),
          "unsupported dtype '<c8'; accepted: <f4");
  rejects(with("{'descr': '|f4', 'fortran_order': False, 'shape': (2,), }"),
          "unsupported dtype '|f4'");
  rejects(with("{'descr': '<U', 'fortran_order': False, 'shape': (2,), }"),
          "unsupported dtype '<U'");
  rejects(with("{'descr': '<f4', 'fortran_order': False}"), "missing key 'shape'");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'extra': 1}"),
          "unexpected key 'extra'");
  rejects(with("{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (2,)}"),
          "appears twice");
  rejects(with("{'descr': '<f4', 'fortran_order': false, 'shape': (2,)}"),
          "expected True or False");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (2)}"), "shape must be a tuple");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': [2]}"), "shape must be a tuple");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (-2,)}"), "negative dimension");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999999,)}"),
          "dimension too large");
  rejects(with("{'descr' '<f4', 'fortran_order': False, 'shape': (2,)}"), "expected ':'");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (2,)} x"),
          "unexpected text after the dict");
  rejects(with("{'descr': '<f4' 'fortran_order': False, 'shape': (2,)}"), "expected ',' or '}'");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (2,)"), "expected ',' or '}'");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }"),
          "truncated: 8 bytes of data, shape (3,) of '<f4' needs 12");
  rejects(with("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }"),
          "4 extra bytes after the data");
  // A lying shape must fail before anything is allocated for it.
  rejects(with("{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000,), }"),
          "truncated: 8 bytes of data, shape (1000000000000,) of '<f8' needs 8000000000000");
  rejects(with("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 16), }"),
          "is too large");
  rejects(with("{'descr': '<U99999999999999999999', 'fortran_order': False, 'shape': (), }"),
          "unsupported dtype");
  rejects(with("{'descr': '<U4611686018427387904', 'fortran_order': False, 'shape': (), }"),
          "unsupported dtype");
}

TEST(Npy, RejectsEveryTruncation) {
  const std::int32_t values[] = {1, 2, 3};
  const std::string bytes = encode(Array::from_int32(values, {3}));
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    EXPECT_THROW(decode(std::string_view(bytes).substr(0, length), "cut.npy"), InputError)
        << length;
  }
  EXPECT_THROW(decode(bytes + '\0', "long.npy"), InputError);
}

TEST(Npy, SurvivesCorruptedBytes) {
  const std::string original = encode(Array::from_strings({"ab", "ç"}));
  std::mt19937 random(12345);
  for (int trial = 0; trial < 20000; ++trial) {
    std::string bytes = original;
    const int changes = 1 + static_cast<int>(random() % 3);
    for (int k = 0; k < changes; ++k) bytes[random() % bytes.size()] = static_cast<char>(random());
    try {
      const Array array = decode(bytes, "fuzz.npy");
      if (array.dtype == DType::unicode)
        array.to_strings("fuzz");
      else
        array.to_float32("fuzz");
    } catch (const InputError&) {
    }
  }
}

}  // namespace
}  // namespace svr::npy
