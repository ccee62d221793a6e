// The `broad` input kind: BROAD .mat files named by glob patterns, with a fallback list.
#include <glob.h>

#include <algorithm>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/io/broad.hpp>
#include <filesystem>

#include "../kind_registry.hpp"

namespace attitude {
namespace {

namespace fs = std::filesystem;
using namespace graph_yaml;

std::vector<std::string> glob_files(const std::string &pattern) {
  std::vector<std::string> out;
  glob_t g{};
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) {
      std::error_code ec;
      if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
    }
  }
  globfree(&g);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> expand(const std::vector<std::string> &patterns) {
  std::vector<std::string> files;
  for (const auto &p : patterns)
    for (auto &f : glob_files(p))
      if (std::find(files.begin(), files.end(), f) == files.end()) files.push_back(f);
  return files;
}

class BroadFiles : public RecordingList {
 public:
  explicit BroadFiles(std::vector<std::string> files) : files_(std::move(files)) {}
  std::size_t size() const override { return files_.size(); }
  std::string name(std::size_t i) const override { return fs::path(files_[i]).stem().string(); }
  Recording read(std::size_t i) const override { return read_broad(files_[i]); }
  Recording read_packed(std::size_t i) const override {
    return fs::path(files_[i]).extension() == ".mat" ? read_broad_mat_packed(files_[i]) : read_broad(files_[i]);
  }

 private:
  std::vector<std::string> files_;
};

std::shared_ptr<const InputConfig> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto in = std::make_shared<BroadInput>();
  if (!e["paths"])
    c.error(e, f + ".paths", "missing (expected file names or glob patterns)");
  else
    get_string_list(c, e["paths"], f + ".paths", in->paths);
  if (e["fallback"]) get_string_list(c, e["fallback"], f + ".fallback", in->fallback);
  return in;
}

}  // namespace

std::unique_ptr<RecordingList> BroadInput::list(const InputSpec &in, std::vector<std::string> &notes,
                                                std::vector<std::string> &problems) const {
  // The files the patterns designate (globs expanded, sorted), else the fallback's.
  std::vector<std::string> files = expand(paths);
  if (files.empty() && !fallback.empty()) {
    files = expand(fallback);
    std::string pats;
    for (const auto &p : paths) pats += (pats.empty() ? "" : ", ") + p;
    if (!files.empty())
      notes.push_back(in.pos.str() + ": input '" + in.name + "': nothing matches " + pats + "; using the fallback (" +
                      std::to_string(files.size()) + " file(s): " + fs::path(files[0]).filename().string() +
                      (files.size() > 1 ? ", ..." : "") + ")");
  }
  if (files.empty()) {
    std::string pats;
    for (const auto &p : paths) pats += (pats.empty() ? "" : ", ") + p;
    for (const auto &p : fallback) pats += ", " + p;
    problems.push_back(in.pos.str() + ": input '" + in.name + "': no file matches " + pats);
  }
  return std::make_unique<BroadFiles>(std::move(files));
}

InputKind broad_input_kind() {
  return {"broad", {"paths", "fallback"}, parse, {"dataset", "group", "condition"}};
}

}  // namespace attitude
