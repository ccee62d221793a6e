// Case-insensitive path resolution (see path_nocase.hpp).
#include <attitude/core/error.hpp>
#include <attitude/core/path_nocase.hpp>

#include <filesystem>
#include <vector>

namespace attitude {
namespace {

namespace fs = std::filesystem;

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

std::vector<std::string> components(const std::string &relative, const std::string &root) {
  if (!relative.empty() && relative[0] == '/')
    throw Error(root + ": '" + relative + "' is an absolute path, expected a path relative to the root");
  std::vector<std::string> out;
  std::size_t b = 0;
  while (b <= relative.size()) {
    std::size_t e = relative.find('/', b);
    if (e == std::string::npos) e = relative.size();
    const std::string c = relative.substr(b, e - b);
    if (c == "..") throw Error(root + ": '" + relative + "': '..' is not allowed in a dataset path");
    if (!c.empty() && c != ".") out.push_back(c);
    b = e + 1;
  }
  return out;
}

// The result of one lookup: the path found, or the folder and component that failed.
struct Lookup {
  std::optional<fs::path> path;
  fs::path folder;
  std::string missing;
};

Lookup lookup(const std::string &root, const std::string &relative) {
  fs::path cur(root);
  for (const std::string &c : components(relative, root)) {
    std::error_code ec;
    const fs::path exact = cur / c;
    if (fs::exists(exact, ec)) {
      cur = exact;
      continue;
    }
    if (!fs::is_directory(cur, ec)) return {std::nullopt, cur, c};
    std::vector<fs::path> matches;
    fs::directory_iterator it(cur, ec);
    if (ec) throw Error(cur.string() + ": cannot list (" + ec.message() + ")");
    for (const auto &e : it)
      if (iequals(e.path().filename().string(), c)) matches.push_back(e.path());
    if (matches.empty()) return {std::nullopt, cur, c};
    if (matches.size() > 1) {
      std::string names;
      for (const auto &m : matches) names += (names.empty() ? "'" : ", '") + m.filename().string() + "'";
      throw Error(cur.string() + ": '" + c + "' is ambiguous ignoring case (" + names + ")");
    }
    cur = matches.front();
  }
  return {cur, {}, {}};
}

}  // namespace

bool iequals(const std::string &a, const std::string &b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

std::optional<std::string> find_path_nocase(const std::string &root, const std::string &relative) {
  const Lookup l = lookup(root, relative);
  if (!l.path) return std::nullopt;
  return l.path->string();
}

std::string resolve_path_nocase(const std::string &root, const std::string &relative) {
  const Lookup l = lookup(root, relative);
  if (!l.path) {
    std::error_code ec;
    if (!fs::is_directory(l.folder, ec))
      throw Error((fs::path(root) / relative).string() + ": not found (" + l.folder.string() + " is not a folder)");
    throw Error((fs::path(root) / relative).string() + ": not found (no entry '" + l.missing + "' in " + l.folder.string() +
                ", in any letter case)");
  }
  return l.path->string();
}

}  // namespace attitude
