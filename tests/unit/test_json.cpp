// JSON through nlohmann-json (attitude/core/json.hpp): errors naming the line, numbers kept as their text
// for tables, strings that always read back, and run.json keys of any length and content read back (the
// 256-byte limit of the yaml-cpp reader is gone).
#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/io/output_files.hpp>
#include <attitude/io/table_writer.hpp>
#include <catch2/catch.hpp>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;

TEST_CASE("json: JSON's number grammar, no more", "[json]") {
  for (const char *ok : {"0", "-0", "12", "2.350", "-1e-3", "1E+21", "0.5e0", "-12.25"}) CHECK(is_json_number(ok));
  for (const char *bad :
       {"", "-", "+1", "01", ".5", "1.", "0x10", " 1", "1 ", "1e", "1e+", "nan", "inf", "-inf", "1,5", "FAILED"})
    CHECK_FALSE(is_json_number(bad));
}

TEST_CASE("json: a text that is not JSON names the line where it stops", "[json]") {
  CHECK_THROWS_WITH(parse_json("{\n  \"a\": [1,\n", "x.json"), Contains("x.json:3: not valid JSON: "));
  CHECK_THROWS_WITH(parse_json("{\"a\": NaN}", "x.json"), Contains("x.json:1: not valid JSON"));
  // A number beyond a double's range (found by fuzz_run_json: nlohmann throws out_of_range, not parse_error).
  CHECK_THROWS_WITH(parse_json("{\"a\": 2.9e18446744073709551616}", "x.json"),
                    Contains("x.json: not valid JSON: number overflow parsing '2.9e18446744073709551616'"));
  CHECK_THROWS_WITH(parse_json_numbers_as_text("[1e99999999999999999999]", "t.json"), Contains("t.json"));
  CHECK_THROWS_WITH(read_json_file("/nonexistent/x.json"), "/nonexistent/x.json: cannot read");
}

TEST_CASE("json: numbers as their text, as a table wrote them", "[json]") {
  const Json j = parse_json_numbers_as_text("{\"rows\": [[2.350, 12, -0.5e3, \"a\", null, true]]}", "t.json");
  const Json &r = j["rows"][0];
  CHECK(r[0] == "2.350");
  CHECK(r[1] == "12");
  CHECK(r[2] == "-0.5e3");
  CHECK(r[3] == "a");
  CHECK(r[4].is_null());
  CHECK(r[5] == true);
  CHECK_THROWS_WITH(parse_json_numbers_as_text("[1,\n2,,]", "t.json"), Contains("t.json:2: not valid JSON"));
}

TEST_CASE("json: quoted strings read back, control characters escaped, bytes that are not UTF-8 replaced", "[json]") {
  CHECK(json_quote("a\"b\\c\n\t") == "\"a\\\"b\\\\c\\n\\t\"");
  CHECK(json_quote(std::string("\x01", 1)) == "\"\\u0001\"");
  CHECK(json_quote(std::string(1, '\0')) == "\"\\u0000\"");
  CHECK(json_quote("\xc3\xa9") == "\"\xc3\xa9\"");  // UTF-8 as it is
  CHECK(json_quote("a\xff"
                   "b") ==
        "\"a\xef\xbf\xbd"
        "b\"");  // U+FFFD
  for (const std::string &s : {std::string("x\0y", 3), std::string("\x7f\x1f"), std::string(300, 'k')})
    CHECK(parse_json(json_quote(s), "q").get<std::string>() == s);
}

TEST_CASE("json: a table's JSON: numbers as written, other cells as strings", "[json]") {
  Table t;
  t.title = "t\x01";
  t.columns = {"filter", "qad"};
  t.rows = {{"a", "2.350"}, {"b", "0x10"}, {"c", "FAILED"}};
  CHECK(t.to_json() ==
        "{\"title\": \"t\\u0001\", \"columns\": [\"filter\", \"qad\"], \"rows\": [\n  [\"a\", 2.350],\n"
        "  [\"b\", \"0x10\"],\n  [\"c\", \"FAILED\"]\n]}\n");
  CHECK_NOTHROW(parse_json(t.to_json(), "t"));
}

TEST_CASE("run.json: keys of any length or content read back", "[json][shard]") {
  RunSummary s;
  s.experiment = "keys";
  s.graph_hash = std::string(64, 'a');
  s.jobs_total = 1;
  RecordingSummary r;
  r.name = "r";
  r.input = "in";
  r.info[std::string(300, 'k')] = "long";
  r.info[std::string("nul\0key", 7)] = "nul";
  r.info["\x01"] = "control";
  r.files = {{"/data/r.mat", 1234}};
  s.recordings.push_back(r);
  JobResult j;
  j.filter_label = "f";
  j.recording = "r";
  j.ok = true;
  j.param_labels = {{std::string(500, 'p'), "1"}, {"b", "2"}, {"a", "3"}};  // order kept
  s.jobs.push_back(j);
  const std::string path = test::temp_dir("json-keys") + "/run.json";
  write_file_atomic(path, run_to_json(s));
  const RunSummary back = read_run_json(path);
  REQUIRE(back.recordings.size() == 1);
  CHECK(back.recordings[0].info == r.info);
  CHECK(back.recordings[0].files == r.files);
  REQUIRE(back.jobs.size() == 1);
  CHECK(back.jobs[0].param_labels == j.param_labels);
  CHECK(run_to_json(back) == run_to_json(s));
  // A field of the wrong type names the field.
  write_file_atomic(
      path, std::string(run_to_json(s)).replace(run_to_json(s).find("\"jobs_total\": 1"), 15, "\"jobs_total\": -1"));
  CHECK_THROWS_WITH(read_run_json(path),
                    path + ": malformed run file: run: field 'jobs_total': an integer >= 0 expected, not number");
}
