#include <attitude/core/text_fields.hpp>

namespace attitude {

std::string_view trim_text(std::string_view s, std::string_view chars) {
  const std::size_t b = s.find_first_not_of(chars);
  if (b == std::string_view::npos) return s.substr(s.size());
  return s.substr(b, s.find_last_not_of(chars) - b + 1);
}

std::vector<std::string_view> split_fields(std::string_view line, char delim, std::string_view trim) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t p = line.find(delim, start);
    const std::string_view f = line.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start);
    out.push_back(trim.empty() ? f : trim_text(f, trim));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

std::vector<std::string_view> split_words(std::string_view line, std::string_view spaces) {
  std::vector<std::string_view> out;
  for (std::size_t p = line.find_first_not_of(spaces); p != std::string_view::npos;
       p = line.find_first_not_of(spaces, p)) {
    const std::size_t e = line.find_first_of(spaces, p);
    out.push_back(line.substr(p, e == std::string_view::npos ? std::string_view::npos : e - p));
    p = e;
    if (p == std::string_view::npos) break;
  }
  return out;
}

std::vector<std::string> as_strings(const std::vector<std::string_view> &fields) {
  return std::vector<std::string>(fields.begin(), fields.end());
}

}  // namespace attitude
