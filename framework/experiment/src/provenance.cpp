#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/core/sha256.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/provenance.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

// ATTITUDE_GIT_REVISION, written at build time (cmake/git_revision.cmake).
#include "attitude_git_revision.h"

#ifndef ATTITUDE_VERSION_STRING
#define ATTITUDE_VERSION_STRING "0.0.0"
#endif

namespace attitude {
namespace {

namespace fs = std::filesystem;

// The shortest %.*g text that reads back to v.
std::string shortest(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  // Plain notation where %g would switch to an exponent for a value that has a short plain form (10, not 1e+01).
  const bool plain = v == 0 || (std::fabs(v) >= 1e-4 && std::fabs(v) < 1e15);
  std::string text;
  for (int p = 1; p <= 17; ++p) {
    text = format_number(v, p);
    double back = 0;
    if (parse_number(text, back) && back == v && (!plain || text.find('e') == std::string::npos)) break;
  }
  return text;
}

// The values of one parameter set: the written ones (by descriptor) from `chosen`, defaults for the rest.
std::vector<std::pair<std::string, std::string>> resolved(const att_filter_desc &d,
                                                          const std::vector<const ParamSetting *> &spec,
                                                          const std::vector<std::size_t> &chosen) {
  std::vector<std::pair<std::string, std::string>> out;
  for (uint32_t k = 0; k < d.param_count; ++k) {
    const att_param_desc &p = d.params[k];
    if (p.flags & ATT_PF_READONLY) continue;
    std::vector<double> v(p.default_value, p.default_value + p.count);
    for (std::size_t i = 0; i < spec.size(); ++i)
      if (spec[i]->desc == &p && chosen[i] < spec[i]->alternatives.size()) v = spec[i]->alternatives[chosen[i]];
    out.emplace_back(p.key, param_value_text(p, v));
  }
  return out;
}

}  // namespace

const char *attitude_version() {
  return ATTITUDE_VERSION_STRING;
}

const char *attitude_revision() {
  return ATTITUDE_GIT_REVISION;
}

std::vector<InputFile> input_files(const std::vector<std::string> &paths) {
  std::vector<InputFile> out;
  auto add = [&](const fs::path &p) {
    std::error_code ec;
    const uintmax_t bytes = fs::file_size(p, ec);
    if (ec) return;
    const std::string a = absolute_path(p.string());
    if (std::none_of(out.begin(), out.end(), [&](const InputFile &f) { return f.path == a; }))
      out.push_back({a, static_cast<uint64_t>(bytes)});
  };
  for (const std::string &path : paths) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
      add(path);
    } else if (fs::is_directory(path, ec)) {
      std::vector<fs::path> files;
      for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec)) files.push_back(it->path());
      std::sort(files.begin(), files.end());
      for (const fs::path &f : files) add(f);
    }
  }
  return out;
}

std::string param_value_text(const att_param_desc &d, const std::vector<double> &v) {
  std::string o = v.size() == 1 ? "" : "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) o += ", ";
    if (d.type == ATT_PARAM_ENUM && d.enum_labels)
      o += d.enum_labels[static_cast<std::size_t>(v[i])];
    else if (d.type == ATT_PARAM_BOOL)
      o += v[i] != 0 ? "true" : "false";
    else
      o += shortest(v[i]);
  }
  return v.size() == 1 ? o : o + "]";
}

std::string absolute_path(const std::string &path) {
  std::error_code ec;
  const fs::path a = fs::absolute(path, ec);
  return ec || path.empty() ? path : a.lexically_normal().string();
}

std::vector<FilterProvenance> filter_provenance(const Graph &g) {
  std::vector<FilterProvenance> out;
  for (const FilterSpec &f : g.filters) {
    FilterProvenance p;
    p.name = f.name;
    p.plugin = f.entry.desc ? f.entry.desc->id : f.plugin;
    p.version = f.entry.desc && f.entry.desc->version ? f.entry.desc->version : "";
    p.file = f.entry.library ? absolute_path(f.entry.library->path) : "";
    if (!p.file.empty()) {
      try {
        p.sha256 = sha256_file(p.file);
      } catch (const std::exception &) {
        // unreadable now (it was loaded): recorded as ""
      }
    }
    p.frame = f.frame == ATT_FRAME_NED ? "ned" : "enu";
    p.gated = f.gated;
    p.non_causal = f.entry.desc && (f.entry.desc->capabilities & ATT_CAP_NON_CAUSAL);
    if (f.entry.desc) {
      std::vector<const ParamSetting *> spec;
      for (const auto &ps : f.params) spec.push_back(&ps);
      // Odometer over the alternatives, the last parameter fastest (the runner's param_sets order).
      std::vector<std::size_t> chosen(spec.size(), 0);
      bool any_empty = false;
      for (const auto *s : spec) any_empty = any_empty || s->alternatives.empty();
      while (!any_empty) {
        p.param_sets.push_back(resolved(*f.entry.desc, spec, chosen));
        std::size_t i = spec.size();
        while (i > 0 && ++chosen[i - 1] == spec[i - 1]->alternatives.size()) chosen[--i] = 0;
        if (i == 0) break;
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::string filters_json(const std::vector<FilterProvenance> &filters) {
  // A filter per line, broken before its parameter sets; "[]" when there is none.
  std::string o = "[";
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const FilterProvenance &f = filters[i];
    Json d = Json::object();
    d["name"] = f.name;
    d["plugin"] = f.plugin;
    d["version"] = f.version;
    d["file"] = f.file;
    d["sha256"] = f.sha256;
    d["frame"] = f.frame;
    d["gated"] = f.gated;
    if (f.non_causal) d["non_causal"] = true;  // only then: the run files of causal filters are as before
    Json sets = Json::array();
    for (const auto &set : f.param_sets) {
      Json kv = Json::object();
      for (const auto &[k, v] : set) kv[k] = v;
      sets.push_back(kv);
    }
    d["param_sets"] = sets;
    o += std::string(i ? "," : "") + "\n    " + json_inline(d, {{"param_sets", "\n     "}});
  }
  return o + (filters.empty() ? "]" : "\n  ]");
}

std::vector<FilterProvenance> filters_from(const Json &n, const std::string &where) {
  std::vector<FilterProvenance> out;
  if (!n.is_array()) throw Error(where + ": filters: a list expected");
  for (const Json &f : n) {
    const std::string at = where + ": filter " + std::to_string(out.size());
    FilterProvenance p;
    p.name = json_string(f, "name", at);
    p.plugin = json_string(f, "plugin", at);
    p.version = json_string(f, "version", at);
    p.file = json_string(f, "file", at);
    if (json_optional(f, "sha256")) p.sha256 = json_string(f, "sha256", at);
    p.frame = json_string(f, "frame", at);
    p.gated = json_bool(f, "gated", at);
    if (json_optional(f, "non_causal")) p.non_causal = json_bool(f, "non_causal", at);
    for (const Json &set : json_array(f, "param_sets", at)) {
      if (!set.is_object()) throw Error(where + ": filter '" + p.name + "': param_sets: a mapping per set expected");
      std::vector<std::pair<std::string, std::string>> kv;
      for (const auto &[k, v] : set.items()) {
        if (!v.is_string())
          throw Error(where + ": filter '" + p.name + "': param_sets: '" + k + "': a string expected");
        kv.emplace_back(k, v.get<std::string>());
      }
      p.param_sets.push_back(std::move(kv));
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace attitude
