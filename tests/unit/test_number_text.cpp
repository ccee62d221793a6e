// Numbers as text and the edit distance of "did you mean": the one formatter, parser and distance
// (attitude/core/number_text.hpp, attitude/core/edit_distance.hpp).
#include <locale.h>
#include <stdlib.h>

#include <attitude/core/edit_distance.hpp>
#include <attitude/core/number_text.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace attitude;

TEST_CASE("number text: 17 digits read back to the same double; fewer for messages") {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 5e-324, std::numeric_limits<double>::max()}) {
    double back = 0;
    REQUIRE(parse_number(format_number(v), back));
    CHECK(back == v);
  }
  CHECK(format_number(0.1) == "0.10000000000000001");
  CHECK(format_number(0.1, 10) == "0.1");
  CHECK(format_number(1.0 / 3.0, 6) == "0.333333");
  CHECK(format_number(1e21, 10) == "1e+21");
  CHECK(format_number(std::nan("")) == "nan");
  CHECK(format_number(-std::numeric_limits<double>::infinity()) == "-inf");
}

TEST_CASE("number text: the whole string is one number; non-finite only when asked") {
  double v = 0;
  CHECK((parse_number("-2.5e-3", v) && v == -2.5e-3));
  CHECK((parse_number("0x10", v) && v == 16.0));
  for (const char *bad : {"", "1 ", "1,5", "abc", "1e", "--1", " "}) CHECK_FALSE(parse_number(bad, v));
  CHECK((parse_number(" 1", v) && v == 1.0));  // strtod skips leading white space
  for (const char *nonfinite : {"nan", "inf", "-inf", "1e400"}) {
    CHECK_FALSE(parse_number(nonfinite, v));
    CHECK(parse_number(nonfinite, v, NonFinite::accepted));
    CHECK_FALSE(std::isfinite(v));
  }
}

TEST_CASE("edit distance: insertions, deletions and substitutions, each counting one") {
  CHECK(edit_distance("", "") == 0);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(edit_distance("abc", "") == 3);
  CHECK(edit_distance("kitten", "sitting") == 3);  // k->s, e->i, +g
  CHECK(edit_distance("madgwik", "madgwick") == 1);
  CHECK(edit_distance("flaw", "lawn") == 2);
  CHECK(edit_distance("abc", "cba") == 2);
  CHECK(edit_distance("gian", "gain") == 2);  // no transpositions: two substitutions
}

TEST_CASE("edit distance: the names suggested for a misspelling") {
  const std::vector<std::string> keys = {"beta", "zeta", "gain", "gyro_bias"};
  CHECK(closest_name("bta", keys, 3) == "beta");
  CHECK(closest_name("xeta", keys, 3) == "beta");  // the first of two at distance 1
  CHECK(closest_name("completely", keys, 3).empty());
  CHECK(closest_name("gyro", keys, 3).empty());  // 3 edits from gain, 5 from gyro_bias
  // similar_names: within 3 edits or containing the text, closest first, ties alphabetical.
  CHECK(similar_names("xeta", keys) == std::vector<std::string>{"beta", "zeta"});
  CHECK(similar_names("gyro", keys) == std::vector<std::string>{"gain", "gyro_bias"});
  CHECK(similar_names("madgwik", {"mahony", "madgwick", "ekf"}) == std::vector<std::string>{"madgwick"});
}

namespace {

// The parser this one replaced (strtod, in the C locale), for comparison.
bool parse_by_strtod(const std::string &s, double &v, NonFinite non_finite) {
  if (s.empty()) return false;
  static const locale_t c = ::newlocale(LC_ALL_MASK, "C", static_cast<locale_t>(nullptr));
  char *end = nullptr;
  v = ::strtod_l(s.c_str(), &end, c);
  if (end != s.c_str() + s.size()) return false;
  return non_finite == NonFinite::accepted || std::isfinite(v);
}

}  // namespace

TEST_CASE("number text: from_chars accepts and reads exactly what strtod did, bit for bit") {
  std::vector<std::string> texts = {"0",
                                    "-0",
                                    "+0",
                                    "1",
                                    "+1",
                                    "-1",
                                    " 1",
                                    "\t\n 2.5",
                                    "1 ",
                                    "+-1",
                                    "-+1",
                                    "++1",
                                    "--1",
                                    ".5",
                                    "5.",
                                    "-.5e1",
                                    "1e",
                                    "1e+",
                                    "1e-",
                                    "1E5",
                                    "1e+308",
                                    "1.7976931348623157e308",
                                    "1.7976931348623159e308",
                                    "1e309",
                                    "-1e309",
                                    "1e-307",
                                    "2.2250738585072014e-308",
                                    "4.9406564584124654e-324",
                                    "5e-324",
                                    "3e-324",
                                    "2.4703282292062328e-324",
                                    "2e-324",
                                    "1e-400",
                                    "-1e-400",
                                    "0e999999",
                                    "0x10",
                                    "0X1p-2",
                                    "-0x1.8p1",
                                    "0x",
                                    "0x.8p1",
                                    "0x1p-1074",
                                    "0x1p-1080",
                                    "0x1p1024",
                                    "nan",
                                    "-nan",
                                    "NaN",
                                    "nan(123)",
                                    "inf",
                                    "-inf",
                                    "INF",
                                    "infinity",
                                    "-Infinity",
                                    "infin",
                                    "1,5",
                                    "1_000",
                                    "abc",
                                    "",
                                    " ",
                                    "0.1",
                                    "0.10000000000000001",
                                    "123456789012345678901234567890",
                                    "0.000000000000000000000000000000000001234"};
  // Random doubles in the forms the readers meet: %.17g, %.6g, %.3e, %a.
  uint64_t state = 12345;
  for (int i = 0; i < 20000; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    double d = 0;
    const uint64_t bits = state ^ (state >> 29);
    std::memcpy(&d, &bits, sizeof d);
    char buf[64];
    for (const char *f : {"%.17g", "%.6g", "%.3e", "%a"}) {
      std::snprintf(buf, sizeof buf, f, d);
      texts.emplace_back(buf);
    }
  }
  std::size_t compared = 0;
  for (const std::string &t : texts)
    for (const NonFinite nf : {NonFinite::rejected, NonFinite::accepted}) {
      double a = 1.25, b = 1.25;
      const bool ok_a = parse_number(t, a, nf), ok_b = parse_by_strtod(t, b, nf);
      INFO("'" << t << "'");
      REQUIRE(ok_a == ok_b);
      if (ok_a) {
        uint64_t ba = 0, bb = 0;
        std::memcpy(&ba, &a, sizeof a);
        std::memcpy(&bb, &b, sizeof b);
        // NaN: the same sign, any payload.
        if (std::isnan(b))
          CHECK((std::isnan(a) && std::signbit(a) == std::signbit(b)));
        else
          CHECK(ba == bb);
        ++compared;
      }
    }
  CHECK(compared > 100000);
}

TEST_CASE("number text: the formatter is printf's %.*g") {
  uint64_t state = 99;
  for (int i = 0; i < 20000; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    double d = 0;
    const uint64_t bits = state ^ (state >> 31);
    std::memcpy(&d, &bits, sizeof d);
    for (int digits : {17, 10, 6, 3, 1}) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*g", digits, d);
      REQUIRE(format_number(d, digits) == buf);
    }
  }
  for (double d : {0.0, -0.0, 1e21, 1e-5, 123456.0, 0.5, std::numeric_limits<double>::infinity()}) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    CHECK(format_number(d) == buf);
  }
}
