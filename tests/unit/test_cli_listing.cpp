// `attitude plugins` and `attitude describe` fit the width they print for (COLUMNS, the terminal, else no limit)
// without losing a word, and print the JSON forms of docs/cli-json.md with --json.
#include <sys/wait.h>

#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/text_reader.hpp>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using nlohmann::json;

namespace {

// The program's standard output for `args`, with `env` before it ("COLUMNS=60"); its exit status in `status`.
std::string cli(const std::string &env, const std::string &args, int *status = nullptr) {
  static const std::string dir = test::temp_dir("cli-listing");
  const std::string cmd = env + " " + ATTITUDE_CLI + " " + args + " > " + dir + "/out 2> " + dir + "/err < /dev/null";
  const int rc = std::system(cmd.c_str());
  if (status) *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return read_file(dir + "/out");
}

std::vector<std::string> lines_of(const std::string &text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::size_t longest_line(const std::string &text) {
  std::size_t m = 0;
  for (const auto &l : lines_of(text)) m = std::max(m, l.size());
  return m;
}

// The text without its white space: wrapping moves words, it must not drop or reorder any.
std::string squeezed(const std::string &s) {
  std::string o;
  for (char c : s)
    if (c != ' ' && c != '\n') o += c;
  return o;
}

// The text of column `header` in the row whose first cell is `first` (its line and the continuation lines
// below, whose first cell is empty), squeezed; "" when the column is printed under the rows.
std::string column_text(const std::string &table, const std::string &header, const std::string &first) {
  const std::vector<std::string> lines = lines_of(table);
  std::size_t at = std::string::npos, row = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (at == std::string::npos && lines[i].rfind("id ", 0) == 0) at = lines[i].find("  " + header);
    if (lines[i].rfind(first + " ", 0) == 0) row = i;
  }
  if (at == std::string::npos || row == lines.size()) return "";
  std::string cell;
  for (std::size_t i = row; i < lines.size() && (i == row || lines[i][0] == ' '); ++i)
    if (lines[i].size() > at) cell += lines[i].substr(at);
  return squeezed(cell);
}

std::vector<std::string> split_commas(const std::string &s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string x; std::getline(in, x, ',');) v.push_back(x);
  return v;
}

}  // namespace

TEST_CASE("describe and plugins fit the width, wrapping without losing a word", "[cli][listing]") {
  const FilterEntry &mw = test::filter("madgwick");
  for (int width : {80, 100, 132}) {
    INFO("COLUMNS=" << width);
    const std::string env = "COLUMNS=" + std::to_string(width);
    int status = -1;
    const std::string d = cli(env, "describe madgwick", &status);
    CHECK(status == 0);
    CHECK(longest_line(d) <= static_cast<std::size_t>(width));
    const std::string all = squeezed(d);
    CHECK(all.find(squeezed(mw.desc->description)) != std::string::npos);
    for (uint32_t k = 0; k < mw.desc->param_count; ++k)
      CHECK(all.find(squeezed(mw.desc->params[k].description)) != std::string::npos);
    const std::string p = cli(env, "plugins", &status);
    CHECK(status == 0);
    CHECK(longest_line(p) <= static_cast<std::size_t>(width));
    // The file beside the row (wrapped in its column) or under it.
    const std::string file = column_text(p, "file", "madgwick");
    if (file.empty())
      CHECK(squeezed(p).find(squeezed(mw.library->path)) != std::string::npos);
    else
      CHECK(file == squeezed(mw.library->path));
  }
  // Wide enough, a parameter is one line with its description. Without COLUMNS, output that is not a terminal
  // (a pipe here) is not wrapped at all: a script gets whole lines.
  const std::string wide = cli("COLUMNS=300", "describe madgwick");
  for (const auto &l : lines_of(wide))
    if (l.rfind("beta ", 0) == 0) CHECK(l.find(mw.desc->params[0].description) != std::string::npos);
  CHECK(longest_line(wide) > 100);
  const std::string unlimited = cli("COLUMNS=100000", "describe madgwick");
  CHECK(cli("env -u COLUMNS", "describe madgwick") == unlimited);
  CHECK(cli("COLUMNS=abc", "describe madgwick") == unlimited);  // not a width: ignored
  CHECK(unlimited != cli("COLUMNS=80", "describe madgwick"));
}

TEST_CASE("describe --json: the filter and every parameter as its descriptor says", "[cli][listing]") {
  const FilterEntry &mw = test::filter("madgwick");
  const att_filter_desc &d = *mw.desc;
  int status = -1;
  const json j = json::parse(cli("", "describe madgwick --json", &status));
  CHECK(status == 0);
  CHECK(j["format"] == "attitude-filter/1");
  CHECK(j["id"] == d.id);
  CHECK(j["name"] == d.name);
  CHECK(j["version"] == d.version);
  CHECK(j["vendor"] == d.vendor);
  CHECK(j["description"] == d.description);
  CHECK(j["file"] == mw.library->path);
  CHECK(j["interface_version"] == mw.library->version);
  CHECK(j["capabilities"].get<std::vector<std::string>>() == split_commas(capability_names(d.capabilities)));
  REQUIRE(j["parameters"].size() == d.param_count);
  for (uint32_t k = 0; k < d.param_count; ++k) {
    const att_param_desc &p = d.params[k];
    const json &q = j["parameters"][k];
    INFO(p.key);
    CHECK(q["key"] == p.key);
    CHECK(q["type"] == param_type_name(p.type));
    CHECK(q["unit"] == p.unit);
    CHECK(q["description"] == p.description);
    CHECK(q["count"] == p.count);
    CHECK(q["runtime"] == ((p.flags & ATT_PF_RUNTIME) != 0));
    CHECK(q["read_only"] == ((p.flags & ATT_PF_READONLY) != 0));
    if (p.type == ATT_PARAM_F64) {
      CHECK(q["min"].get<double>() == p.min_value);  // bitwise: shortest round-trip text
      CHECK(q["max"].get<double>() == p.max_value);
      CHECK(q["default"].get<double>() == p.default_value[0]);
    } else if (p.type == ATT_PARAM_ENUM) {
      CHECK(q["default"] == p.enum_labels[static_cast<std::size_t>(p.default_value[0])]);
      CHECK_FALSE(q.contains("min"));
      std::vector<std::string> labels;
      for (std::size_t i = 0; p.enum_labels[i]; ++i) labels.push_back(p.enum_labels[i]);
      CHECK(q["labels"].get<std::vector<std::string>>() == labels);
    }
  }
  CHECK(j["parameters"][0]["key"] == "beta");
  CHECK(j["parameters"][0]["default"] == 0.08);
  CHECK(j["parameters"][0]["max"] == 10);
  cli("", "describe madgwik --json", &status);
  CHECK(status == 2);
}

TEST_CASE("plugins --json: every filter found and every rejected file", "[cli][listing]") {
  int status = -1;
  const json j = json::parse(cli("", "plugins --json -p " + test::test_plugin_dir(), &status));
  CHECK(status == 0);
  CHECK(j["format"] == "attitude-plugins/1");
  std::vector<std::string> ids;
  for (const auto &f : j["filters"]) ids.push_back(f["id"]);
  for (const char *id : {"madgwick", "mahony", "gyro", "c_complementary", "test.sdk-probe"})
    CHECK(std::find(ids.begin(), ids.end(), id) != ids.end());
  for (const auto &f : j["filters"])
    if (f["id"] == "madgwick") {
      CHECK(f["file"] == test::filter("madgwick").library->path);
      CHECK(f["capabilities"].get<std::vector<std::string>>() ==
            split_commas(capability_names(test::filter("madgwick").desc->capabilities)));
      CHECK_FALSE(f.contains("parameters"));
    }
  REQUIRE(j["problems"].size() == 4);
  bool duplicate = false;
  for (const auto &p : j["problems"]) {
    CHECK(p["message"].get<std::string>().rfind(p["file"].get<std::string>(), 0) == 0);
    duplicate = duplicate || p["file"].get<std::string>().find("duplicate_id.so") != std::string::npos;
  }
  CHECK(duplicate);
}
