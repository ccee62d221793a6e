#include "job_identity.hpp"

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/sha256.hpp>
#include <filesystem>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// "<absolute path> <size> <sha256>\n" for a file.
std::string file_line(const std::string &path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  const std::string p = (ec ? fs::path(path) : abs).lexically_normal().string();
  const auto size = fs::file_size(p, ec);
  if (ec) throw Error(p + ": cannot read its size (" + ec.message() + ")");
  return p + " " + std::to_string(size) + " " + sha256_file(p) + "\n";
}

}  // namespace

std::string FileDigests::line(const std::string &path) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = lines_.find(path); it != lines_.end()) return it->second;
  }
  std::string l = file_line(path);  // outside the lock: files are hashed in parallel
  std::lock_guard<std::mutex> lock(mutex_);
  return lines_.emplace(path, std::move(l)).first->second;
}

std::string recording_identity_text(const Graph &g, const InputSpec &in, const Recording &r, FileDigests &digests) {
  std::string t = "input " + in.name + " (" + in.type + ")\n" + in.text + "\nvars\n";
  for (const auto &[k, v] : g.vars) t += k + "=" + v + "\n";
  t += "recording " + r.name + "\n";
  std::vector<std::string> files = r.inputs;
  if (files.empty() && !r.source.empty()) files.push_back(r.source);
  for (const auto &f : files) {
    std::error_code ec;
    if (fs::is_directory(f, ec)) {
      std::vector<std::string> inside;
      for (const auto &e : fs::recursive_directory_iterator(f, ec))
        if (e.is_regular_file()) inside.push_back(e.path().string());
      std::sort(inside.begin(), inside.end());
      for (const auto &x : inside) t += digests.line(x);
    } else {
      t += digests.line(f);
    }
  }
  return t;
}

std::string filter_identity_text(const FilterSpec &f, const FilterProvenance &p) {
  return "filter " + p.plugin + " " + p.version + "\n" +
         (p.file.empty() ? std::string("(built in)\n") : file_line(p.file)) + f.text + "\n";
}

std::string job_identity_text(const std::string &attitude_version, const std::string &recording_text,
                              const std::string &filter_text,
                              const std::vector<std::pair<std::string, std::string>> &params, bool offset_removal) {
  std::string t = "attitude " + attitude_version + "\n" + recording_text + filter_text + "params\n";
  for (const auto &[k, v] : params) t += k + "=" + v + "\n";
  return t + "offset_removal " + (offset_removal ? "1" : "0") + "\n";
}

std::string identity_hash(const std::string &identity_text) {
  return sha256_hex(identity_text);
}

}  // namespace attitude
