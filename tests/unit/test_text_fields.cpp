// The one tokeniser (attitude/core/text_fields.hpp) and the table reader over it: delimiters, runs of
// blanks, CRLF line ends, empty and trailing fields; numbers through the one parser, errors naming the line
// and the column.
#include <attitude/core/text_fields.hpp>
#include <attitude/io/text_reader.hpp>
#include <catch2/catch.hpp>
#include <cmath>

using namespace attitude;
using Catch::Matchers::Contains;
using V = std::vector<std::string>;

TEST_CASE("text fields: split by a delimiter, trimmed; n delimiters give n + 1 fields", "[text-fields]") {
  CHECK(as_strings(split_fields("a, b ,c", ',')) == V{"a", "b", "c"});
  CHECK(as_strings(split_fields("a,b,\r", ',')) == V{"a", "b", ""});  // a CRLF line's trailing field
  CHECK(as_strings(split_fields("a,,b", ',')) == V{"a", "", "b"});
  CHECK(as_strings(split_fields("", ',')) == V{""});
  CHECK(as_strings(split_fields(" a , b ", ',', "")) == V{" a ", " b "});  // untrimmed when asked
  CHECK(as_strings(split_fields("1;2", ';')) == V{"1", "2"});
}

TEST_CASE("text fields: words between runs of blanks", "[text-fields]") {
  CHECK(as_strings(split_words("  1  2\t3\r")) == V{"1", "2", "3"});
  CHECK(split_words(" \t\r").empty());
  CHECK(split_words("").empty());
  CHECK(as_strings(split_words("a\vb", kWhiteSpace)) == V{"a", "b"});
  CHECK(as_strings(split_words("a\vb")) == V{"a\vb"});  // \v is not a blank of a line
  CHECK(trim_text(" \tx y\r") == "x y");
  CHECK(trim_text(" \t").empty());
}

TEST_CASE("text table: CRLF, comments, exponent forms; a trailing or damaged field names its line and column",
          "[text-fields]") {
  TextTableOptions opt;
  opt.header = true;
  opt.min_cols = 3;
  const TextTable t = parse_text_table("t,x,y\r\n# comment\r\n0,1e-3,-2.5E+2\r\n\r\n1,0x10,+7\r\n", "f.csv", opt);
  REQUIRE(t.rows() == 2);
  CHECK(t.header == V{"t", "x", "y"});
  CHECK(t.values == std::vector<double>{0, 1e-3, -250, 1, 16, 7});
  CHECK(t.lines == std::vector<std::size_t>{3, 5});
  CHECK_THROWS_WITH(parse_text_table("t,x,y\n0,1,2,\n", "f.csv", opt), "f.csv:2: 4 columns, expected 3");
  opt.max_cols = 4;
  CHECK_THROWS_WITH(parse_text_table("t,x,y\n0,1,2,\n", "f.csv", opt), "f.csv:2: column 4: '' is not a number");
  CHECK_THROWS_WITH(parse_text_table("t,x,y\n0,1,2\n0,1,2,5\n0,1.5.2,2\n", "f.csv", opt),
                    "f.csv:4: column 2: '1.5.2' is not a number");
  // Non-finite values: accepted or refused as asked.
  const TextTable n = parse_text_table("t,x,y\n0,nan,inf\n", "f.csv", opt);
  CHECK(std::isnan(n.values[1]));
  CHECK(std::isinf(n.values[2]));
  opt.allow_nan = false;
  CHECK_THROWS_WITH(parse_text_table("t,x,y\n0,nan,1\n", "f.csv", opt), "f.csv:2: column 2: 'nan' is not a number");
  CHECK_THROWS_WITH(parse_text_table("t,x,y\n0,1e400,1\n", "f.csv", opt), "f.csv:2: column 2: '1e400' is not a number");
  // Runs of blanks.
  TextTableOptions ws;
  ws.delimiter = ' ';
  ws.min_cols = 2;
  ws.max_cols = 3;
  const TextTable w = parse_text_table("1  2\t3\r\n 4 5\n", "w.txt", ws);
  CHECK(w.values.size() == 6);
  CHECK(w.values[3] == 4);
  CHECK(std::isnan(w.values[5]));  // the short row padded
}
