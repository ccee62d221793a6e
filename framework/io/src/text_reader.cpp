#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/text_fields.hpp>
#include <attitude/io/text_reader.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace attitude {

std::string read_file(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return ss.str();
}

namespace {

// Splits one line into fields (runs of blanks for ' ', else the delimiter, each field trimmed); returns false
// if the line is blank or a comment.
bool split(const char *b, const char *e, char delim, std::vector<std::string_view> &out) {
  const std::string_view line = trim_text(std::string_view(b, static_cast<std::size_t>(e - b)));
  if (line.empty() || line[0] == '#') return false;
  out = delim == ' ' ? split_words(line) : split_fields(line, delim);
  return true;
}

}  // namespace

TextTable parse_text_table(const std::string &text, const std::string &name, const TextTableOptions &opt) {
  TextTable t;
  const std::size_t max_cols = opt.max_cols ? opt.max_cols : opt.min_cols;
  std::vector<std::string_view> fields;
  std::string buf;
  const char *p = text.data(), *end = text.data() + text.size();
  std::size_t line = 0;
  bool need_header = opt.header;
  if (text.find('\0') != std::string::npos) throw Error(name + ": binary data (NUL byte), expected a text table");
  while (p < end) {
    const char *nl = static_cast<const char *>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char *le = nl ? nl : end;
    ++line;
    if (split(p, le, opt.delimiter, fields)) {
      if (need_header) {
        for (const auto &f : fields) t.header.emplace_back(f);
        need_header = false;
      } else {
        if (fields.size() < opt.min_cols || fields.size() > max_cols) {
          std::string want = opt.min_cols == max_cols ? std::to_string(max_cols)
                                                       : std::to_string(opt.min_cols) + " to " + std::to_string(max_cols);
          throw Error(name + ":" + std::to_string(line) + ": " + std::to_string(fields.size()) + " columns, expected " +
                      want);
        }
        for (std::size_t c = 0; c < fields.size(); ++c) {
          buf.assign(fields[c]);
          double v = 0;
          if (!parse_number(buf, v, opt.allow_nan ? NonFinite::accepted : NonFinite::rejected))
            throw Error(name + ":" + std::to_string(line) + ": column " + std::to_string(c + 1) + ": '" +
                        buf.substr(0, 40) + "' is not a number");
          t.values.push_back(v);
        }
        for (std::size_t c = fields.size(); c < max_cols; ++c) t.values.push_back(std::nan(""));
        t.lines.push_back(line);
      }
    }
    p = nl ? nl + 1 : end;
  }
  t.cols = max_cols;
  return t;
}

TextTable read_text_table(const std::string &path, const TextTableOptions &options) {
  return parse_text_table(read_file(path), path, options);
}

}  // namespace attitude
