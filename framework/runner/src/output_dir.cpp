#include <fcntl.h>
#include <unistd.h>

#include <attitude/runner/output_dir.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// A sink path that stays inside the output folder: relative, and no ".." leading out once normalised.
bool stays_inside(const std::string &p) {
  if (p.empty()) return true;
  const fs::path n = fs::path(p).lexically_normal();
  if (n.is_absolute() || n.has_root_name()) return false;
  return n.empty() || *n.begin() != "..";
}

std::string writable_problem(const std::string &dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir + ": cannot create the output folder: " + ec.message();
  if (!fs::is_directory(dir, ec)) return dir + ": the output path is not a folder";
  const std::string probe = (fs::path(dir) / (".attitude-write-probe-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return dir + ": the output folder is not writable: " + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace

std::vector<std::string> check_output_dir(const Graph &g, const std::string &out_dir) {
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < g.sinks.size(); ++i) {
    const SinkSpec &s = g.sinks[i];
    for (const auto &[field, value] : s.sink->output_paths())
      if (!stays_inside(value))
        problems.push_back(s.pos.str() + ": sinks[" + std::to_string(i) + "]." + field + ": '" + value +
                           "' would be written outside the output folder (a path inside it expected)");
  }
  if (std::string p = writable_problem(out_dir); !p.empty()) problems.push_back(p);
  return problems;
}

}  // namespace attitude
