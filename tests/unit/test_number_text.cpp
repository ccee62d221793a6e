// Numbers as text and the edit distance of "did you mean": the one formatter, parser and distance
// (attitude/core/number_text.hpp, attitude/core/edit_distance.hpp).
#include <attitude/core/edit_distance.hpp>
#include <attitude/core/number_text.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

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
