// The parameter-text codec: the same words and the same messages for a graph file, the C host API and the
// command line (attitude/hosting/param_text.hpp).
#include <attitude/hosting/param_text.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

using namespace attitude;

namespace {

const char *const kLabels[] = {"fixed", "measured", nullptr};
const double kZero[3] = {0, 0, 0};

att_param_desc desc(uint32_t type, double lo, double hi, uint32_t count = 1, const char *unit = "") {
  att_param_desc d{};
  d.key = "p";
  d.type = type;
  d.count = count;
  d.unit = unit;
  d.min_value = lo;
  d.max_value = hi;
  d.default_value = kZero;
  if (type == ATT_PARAM_ENUM) d.enum_labels = kLabels;
  return d;
}

// The value read from `text`, failing the test with the message when there is none.
double value_of(const att_param_desc &d, const std::string &text) {
  double v = -1;
  const std::string why = param_value_from_text(d, text, v);
  INFO(text << ": " << why);
  CHECK(why.empty());
  return v;
}

std::string why_of(const att_param_desc &d, const std::string &text) {
  double v = 0;
  return param_value_from_text(d, text, v);
}

}  // namespace

TEST_CASE("param text: a boolean accepts the same eight words in any case, and nothing else") {
  const att_param_desc b = desc(ATT_PARAM_BOOL, 0, 1);
  for (const char *t : {"true", "TRUE", "yes", "Yes", "on", "ON", "1"}) CHECK(value_of(b, t) == 1.0);
  for (const char *t : {"false", "False", "no", "NO", "off", "Off", "0"}) CHECK(value_of(b, t) == 0.0);
  for (const char *t : {"maybe", "2", "1.0", "t", "", " true"})
    CHECK(why_of(b, t) == "'" + std::string(t) + "': expected true or false (true, false, yes, no, on, off, 1 or 0)");
  CHECK(std::string(bool_words()) == "true, false, yes, no, on, off, 1 or 0");
}

TEST_CASE("param text: an enumeration accepts its labels exactly") {
  const att_param_desc e = desc(ATT_PARAM_ENUM, 0, 1);
  CHECK(value_of(e, "fixed") == 0.0);
  CHECK(value_of(e, "measured") == 1.0);
  CHECK(why_of(e, "Fixed") == "'Fixed' is not one of: fixed, measured");
  CHECK(why_of(e, "1") == "'1' is not one of: fixed, measured");
}

TEST_CASE("param text: numbers are whole, finite, integral for integers, and within the range") {
  const att_param_desc r = desc(ATT_PARAM_F64, -1, 10, 1, "rad/s");
  CHECK(value_of(r, "0.1") == 0.1);
  CHECK(value_of(r, "-1") == -1.0);
  CHECK(value_of(r, "1e1") == 10.0);
  CHECK(value_of(r, "0x1p-2") == 0.25);
  CHECK(why_of(r, "fast") == "'fast': expected a finite number");
  CHECK(why_of(r, "0.5x") == "'0.5x': expected a finite number");
  CHECK(why_of(r, "nan") == "'nan': expected a finite number");
  CHECK(why_of(r, "1e999") == "'1e999': expected a finite number");
  CHECK(why_of(r, "") == "'': expected a finite number");
  CHECK(why_of(r, "30") == "30 is outside [-1, 10] rad/s");
  // The refused value is shown exactly: 17 digits where 12 do not read back as it.
  CHECK(why_of(r, "10.000000000000002") == "10.000000000000002 is outside [-1, 10] rad/s");
  const att_param_desc i = desc(ATT_PARAM_I64, 1, 10);
  CHECK(value_of(i, "7") == 7.0);
  CHECK(why_of(i, "2.5") == "2.5 is not an integer");
  CHECK(why_of(i, "11") == "11 is outside [1, 10]");
}

TEST_CASE("param text: a value's problem, whatever it came from") {
  const att_param_desc r = desc(ATT_PARAM_F64, 0, 1);
  CHECK(param_value_problem(r, 0.5).empty());
  CHECK(param_value_problem(r, 0.0).empty());
  CHECK(param_value_problem(r, 1.0).empty());
  CHECK(param_value_problem(r, std::nan("")) == "value is not finite");
  CHECK(param_value_problem(r, std::numeric_limits<double>::infinity()) == "value is not finite");
  CHECK(param_value_problem(r, 2.0) == "2 is outside [0, 1]");
  CHECK(param_value_problem(desc(ATT_PARAM_BOOL, 0, 1), 0.5) == "0.5 is not an integer (bool)");
  CHECK(param_value_problem(desc(ATT_PARAM_ENUM, 0, 1), 2.0) == "2 is outside [0, 1]");
}

TEST_CASE("param text: one line of values, with or without brackets") {
  const att_param_desc v = desc(ATT_PARAM_F64, -1, 1, 3);
  std::vector<double> out;
  CHECK(param_values_from_text(v, "[0.5, 0, -0.5]", out).empty());
  CHECK(out == std::vector<double>{0.5, 0.0, -0.5});
  CHECK(param_values_from_text(v, " 1,2e-1 ,0 ", out).empty());
  CHECK(out == std::vector<double>{1.0, 0.2, 0.0});
  CHECK(param_values_from_text(v, "1,2", out) == "'1,2' gives 2 value(s), it has 3");
  CHECK(param_values_from_text(v, "0,0,2", out) == "[2]: 2 is outside [-1, 1]");
  CHECK(param_values_from_text(v, "0,x,0", out) == "[1]: 'x': expected a finite number");
  const att_param_desc b = desc(ATT_PARAM_BOOL, 0, 1);
  CHECK(param_values_from_text(b, " on ", out).empty());
  CHECK(out == std::vector<double>{1.0});
  CHECK(param_values_from_text(b, "maybe", out) ==
        "'maybe': expected true or false (true, false, yes, no, on, off, 1 or 0)");
}

TEST_CASE("param text: values as text read back as the same values") {
  const att_param_desc e = desc(ATT_PARAM_ENUM, 0, 1);
  const att_param_desc b = desc(ATT_PARAM_BOOL, 0, 1);
  const att_param_desc r = desc(ATT_PARAM_F64, -10, 10, 3);
  CHECK(param_value_text(e, 1.0) == "measured");
  CHECK(param_value_text(e, 5.0) == "?");
  CHECK(param_value_text(b, 1.0) == "true");
  CHECK(param_value_text(b, 0.0) == "false");
  CHECK(param_value_text(r, 0.1) == "0.1");
  CHECK(param_value_text(r, 1.0 / 3.0) == "0.3333333333");  // 10 significant digits, as in the sweep labels
  CHECK(param_values_text(r, {0.5, -2, 3e-5}) == "[0.5,-2,3e-05]");
  CHECK(param_values_text(e, {0.0}) == "fixed");
  for (const char *t : {"fixed", "measured"}) CHECK(param_value_text(e, value_of(e, t)) == t);
  std::vector<double> back;
  CHECK(param_values_from_text(r, param_values_text(r, {0.5, -2, 3e-5}), back).empty());
  CHECK(back == std::vector<double>{0.5, -2, 3e-5});
}
