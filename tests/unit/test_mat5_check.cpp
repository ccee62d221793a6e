// The MAT-file structure check (framework/io/src/mat5_check.cpp) on files written here byte by byte from the
// level-5 format: well-formed files pass with exact counts and libmatio then reads them back; files whose
// declarations are not backed by their bytes, or exceed the limits, are refused with the offending field.
#include <zlib.h>

#include <attitude/core/error.hpp>
#include <attitude/io/mat5_check.hpp>
#include <attitude/io/mat_file.hpp>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "support.hpp"

using namespace attitude;

namespace {

using Bytes = std::vector<unsigned char>;

// A level-5 file written in either byte order.
struct Writer {
  bool big = false;

  void u32(Bytes &b, std::uint32_t v) const {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(v >> (big ? 24 - 8 * i : 8 * i)));
  }
  void f64(Bytes &b, double d) const {
    std::uint64_t v;
    std::memcpy(&v, &d, 8);
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<unsigned char>(v >> (big ? 56 - 8 * i : 8 * i)));
  }
  static void pad(Bytes &b) {
    while (b.size() % 8) b.push_back(0);
  }
  // A data element: tag (type, byte count) then the payload padded to 8 bytes.
  Bytes element(std::uint32_t type, const Bytes &payload, std::uint32_t declared = UINT32_MAX) const {
    Bytes b;
    u32(b, type);
    u32(b, declared == UINT32_MAX ? static_cast<std::uint32_t>(payload.size()) : declared);
    b.insert(b.end(), payload.begin(), payload.end());
    pad(b);
    return b;
  }
  Bytes header(std::uint16_t version = 0x0100) const {
    Bytes b(128, ' ');
    const char text[] = "MATLAB 5.0 MAT-file, written by test_mat5_check";
    std::memcpy(b.data(), text, sizeof text - 1);
    std::fill(b.begin() + 116, b.begin() + 124, 0);
    b[124] = static_cast<unsigned char>(big ? version >> 8 : version & 0xff);
    b[125] = static_cast<unsigned char>(big ? version & 0xff : version >> 8);
    b[126] = big ? 'M' : 'I';
    b[127] = big ? 'I' : 'M';
    return b;
  }
  // miMATRIX content: array flags, dimensions, name, then `rest`.
  Bytes matrix(std::uint32_t cls, const std::vector<std::int32_t> &dims, const std::string &name,
               const Bytes &rest) const {
    Bytes flags, d, c;
    u32(flags, cls);
    u32(flags, 0);
    for (std::int32_t x : dims) u32(d, static_cast<std::uint32_t>(x));
    Bytes content = element(6, flags);
    const Bytes de = element(5, d), ne = element(1, Bytes(name.begin(), name.end()));
    content.insert(content.end(), de.begin(), de.end());
    content.insert(content.end(), ne.begin(), ne.end());
    content.insert(content.end(), rest.begin(), rest.end());
    return element(14, content);
  }
  Bytes doubles(const std::string &name, std::int32_t rows, std::int32_t cols, const std::vector<double> &v) const {
    Bytes data;
    for (double x : v) f64(data, x);
    return matrix(6, {rows, cols}, name, element(9, data));
  }
  Bytes cell(const std::string &name, std::int32_t rows, std::int32_t cols, const std::vector<Bytes> &items) const {
    Bytes rest;
    for (const Bytes &i : items) rest.insert(rest.end(), i.begin(), i.end());
    return matrix(1, {rows, cols}, name, rest);
  }
  // A 1x1 struct with fields `names` (slots of 32 bytes) holding `values`.
  Bytes structure(const std::string &name, const std::vector<std::string> &names, const std::vector<Bytes> &values,
                  std::int32_t elements = 1) const {
    Bytes rest, len, fields;
    u32(len, 32);
    // Field name length: a small data element (type in the low 16 bits, byte count 4 in the high ones).
    u32(rest, (4u << 16) | 5u);
    rest.insert(rest.end(), len.begin(), len.end());
    for (const std::string &n : names) {
      Bytes slot(32, 0);
      std::memcpy(slot.data(), n.data(), n.size());
      fields.insert(fields.end(), slot.begin(), slot.end());
    }
    const Bytes fe = element(1, fields);
    rest.insert(rest.end(), fe.begin(), fe.end());
    for (const Bytes &v : values) rest.insert(rest.end(), v.begin(), v.end());
    return matrix(2, {1, elements}, name, rest);
  }
  Bytes compressed(const Bytes &matrix_element) const {
    uLongf n = compressBound(matrix_element.size());
    Bytes z(n);
    REQUIRE(compress2(z.data(), &n, matrix_element.data(), matrix_element.size(), 9) == Z_OK);
    z.resize(n);
    Bytes b;
    u32(b, 15);
    u32(b, static_cast<std::uint32_t>(n));
    b.insert(b.end(), z.begin(), z.end());
    return b;
  }
};

std::string write(const std::string &name, const std::vector<Bytes> &parts) {
  const std::string path = attitude::test::temp_dir("mat5") + "/" + name + ".mat";
  std::ofstream f(path, std::ios::binary);
  for (const Bytes &p : parts)
    f.write(reinterpret_cast<const char *>(p.data()), static_cast<std::streamsize>(p.size()));
  return path;
}

std::string refusal(const std::string &path, const Mat5Limits &limits = {}) {
  try {
    check_mat5_file(path, limits);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("mat5 check: well-formed files pass with exact counts and libmatio reads them", "[mat5]") {
  const std::vector<double> v = {1.5, -2.0, 3.25, 4.0, 1e-3, 6.0};
  for (const bool big : {false, true}) {
    for (const bool zip : {false, true}) {
      INFO("big-endian " << big << ", compressed " << zip);
      const Writer w{big};
      const Bytes a = w.doubles("acc", 2, 3, v);
      const Bytes s = w.structure(
          "qtm", {"Frames", "Names"},
          {w.doubles("", 1, 1, {7.0}), w.cell("", 1, 2, {w.doubles("", 1, 1, {1.0}), w.matrix(6, {0, 0}, "", {})})});
      // Compressed variables are whole zlib streams; the byte order of their content is the file's.
      const std::string path = write(std::string("ok") + (big ? "-be" : "-le") + (zip ? "-z" : ""),
                                     {w.header(), zip ? w.compressed(a) : a, zip ? w.compressed(s) : s});
      const Mat5Summary sum = check_mat5_file(path);
      CHECK(sum.variables == 2);
      CHECK(sum.matrices == 6);                         // acc; qtm, Frames, Names, two cells
      CHECK(sum.depth == 3);                            // qtm > Names > cell
      CHECK(sum.data_bytes == 6 * 8 + 2 * 64 + 8 + 8);  // acc, two field slots, Frames, the cell's 1.0
      const MatFile mat(path);
      const MatMatrix m = mat.matrix("acc", 3);
      REQUIRE(m.rows == 2);
      CHECK(m.data == v);
    }
  }
}

TEST_CASE("mat5 check: declarations not backed by the file's bytes are refused", "[mat5]") {
  const Writer w;
  SECTION("a compressed cell array declaring a million cells and holding two") {
    const Bytes c = w.cell("c", 1000, 1000, {w.doubles("", 1, 1, {1}), w.doubles("", 1, 1, {2})});
    const std::string e = refusal(write("cells", {w.header(), w.compressed(c)}));
    CHECK_THAT(e, Catch::Contains("variable 'c'") && Catch::Contains("1000000 cells declared"));
  }
  SECTION("a double matrix declaring 2^31 - 1 rows with one value") {
    const std::string e = refusal(write("rows", {w.header(), w.doubles("big", 2147483647, 1, {1})}));
    CHECK_THAT(e, Catch::Contains("variable 'big'") && Catch::Contains("2147483647 elements declared"));
  }
  SECTION("a struct declaring a thousand elements of two fields and holding two values") {
    const Bytes s = w.structure("s", {"a", "b"}, {w.doubles("", 1, 1, {1}), w.doubles("", 1, 1, {2})}, 1000);
    CHECK_THAT(refusal(write("struct", {w.header(), s})), Catch::Contains("2000 struct fields declared"));
  }
  SECTION("a negative dimension") {
    CHECK_THAT(refusal(write("neg", {w.header(), w.doubles("n", -1, 1, {})})), Catch::Contains("dimension 1 is -1"));
  }
  SECTION("a variable longer than the file") {
    Bytes a = w.doubles("t", 1, 1, {1});
    a.resize(a.size() - 8);
    CHECK_THAT(refusal(write("short", {w.header(), a})), Catch::Contains("left in the file (truncated file?)"));
  }
  SECTION("a damaged zlib stream") {
    Bytes z = w.compressed(w.doubles("z", 1, 4, {1, 2, 3, 4}));
    for (std::size_t i = 12; i < z.size(); ++i) z[i] ^= 0x5a;
    CHECK_THAT(refusal(write("zlib", {w.header(), z})), Catch::Contains("zlib"));
  }
  SECTION("a compressed stream holding a data element other than a matrix") {
    CHECK_THAT(refusal(write("notmatrix", {w.header(), w.compressed(w.element(9, Bytes(8, 0)))})),
               Catch::Contains("expected miMATRIX"));
  }
}

TEST_CASE("mat5 check: limits on nesting, matrices and bytes", "[mat5]") {
  const Writer w;
  Bytes deep = w.doubles("", 1, 1, {1});
  for (int i = 0; i < 40; ++i) deep = w.cell(i == 39 ? "deep" : "", 1, 1, {deep});
  const std::string deep_path = write("deep", {w.header(), w.compressed(deep)});
  CHECK_THAT(refusal(deep_path), Catch::Contains("nested more than 32 deep"));
  Mat5Limits l;
  l.max_depth = 41;
  CHECK(check_mat5_file(deep_path, l).depth == 41);

  std::vector<Bytes> items(100, w.matrix(6, {0, 0}, "", {}));
  const std::string many = write("many", {w.header(), w.cell("many", 10, 10, items)});
  CHECK(check_mat5_file(many).matrices == 101);
  l = {};
  l.max_matrices = 100;
  CHECK_THAT(refusal(many, l), Catch::Contains("more than 100 matrices"));

  const std::string bytes = write("bytes", {w.header(), w.doubles("d", 4, 4, std::vector<double>(16, 1.0))});
  l = {};
  l.max_matrix_bytes = 127;
  CHECK_THAT(refusal(bytes, l), Catch::Contains("16 elements: more than the 127 bytes"));
  l.max_matrix_bytes = 128;
  CHECK(check_mat5_file(bytes, l).data_bytes == 128);
}

TEST_CASE("mat5 check: headers of other formats are refused by name", "[mat5]") {
  const Writer w;
  CHECK_THAT(refusal(write("v73", {w.header(0x0200)})), Catch::Contains("7.3 (HDF5)"));
  CHECK_THAT(refusal(write("v9", {w.header(0x0900)})), Catch::Contains("version 0x0900"));
  Bytes no_indicator = w.header();
  no_indicator[126] = 0;
  CHECK_THAT(refusal(write("v4", {no_indicator})),
             Catch::Contains("v4.mat: cannot open as a MATLAB file: not a level-5 MAT-file"));
  CHECK_THAT(refusal(write("tiny", {Bytes(40, 0)})), Catch::Contains("40 bytes, shorter than a MAT-file header"));
  CHECK_THAT(refusal(attitude::test::temp_dir("mat5") + "/absent.mat"), Catch::Contains("cannot open"));
  // The readers run the check first: BROAD's reader names the damaged declaration.
  const std::string path = write("reader", {w.header(), w.compressed(w.cell("c", 100, 100, {}))});
  CHECK_THROWS_WITH(MatFile(path), Catch::Contains("10000 cells declared"));
}
