#include <attitude/core/error.hpp>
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

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Splits one line into fields; returns false if the line is blank or a comment.
bool split(const char *b, const char *e, char delim, std::vector<std::pair<const char *, const char *>> &out) {
  out.clear();
  while (b < e && is_space(*b)) ++b;
  while (e > b && is_space(e[-1])) --e;
  if (b == e || *b == '#') return false;
  if (delim == ' ') {
    const char *p = b;
    while (p < e) {
      const char *s = p;
      while (p < e && !is_space(*p)) ++p;
      out.emplace_back(s, p);
      while (p < e && is_space(*p)) ++p;
    }
  } else {
    const char *s = b;
    for (const char *p = b;; ++p) {
      if (p == e || *p == delim) {
        const char *fs = s, *fe = p;
        while (fs < fe && is_space(*fs)) ++fs;
        while (fe > fs && is_space(fe[-1])) --fe;
        out.emplace_back(fs, fe);
        if (p == e) break;
        s = p + 1;
      }
    }
  }
  return true;
}

}  // namespace

TextTable parse_text_table(const std::string &text, const std::string &name, const TextTableOptions &opt) {
  TextTable t;
  const std::size_t max_cols = opt.max_cols ? opt.max_cols : opt.min_cols;
  std::vector<std::pair<const char *, const char *>> fields;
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
        for (auto &f : fields) t.header.emplace_back(f.first, f.second);
        need_header = false;
      } else {
        if (fields.size() < opt.min_cols || fields.size() > max_cols) {
          std::string want = opt.min_cols == max_cols ? std::to_string(max_cols)
                                                       : std::to_string(opt.min_cols) + " to " + std::to_string(max_cols);
          throw Error(name + ":" + std::to_string(line) + ": " + std::to_string(fields.size()) + " columns, expected " +
                      want);
        }
        for (std::size_t c = 0; c < fields.size(); ++c) {
          buf.assign(fields[c].first, fields[c].second);
          char *stop = nullptr;
          errno = 0;
          const double v = buf.empty() ? 0.0 : std::strtod(buf.c_str(), &stop);
          if (buf.empty() || stop != buf.c_str() + buf.size() || (!opt.allow_nan && !std::isfinite(v)))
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
