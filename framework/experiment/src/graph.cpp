#include <attitude/core/edit_distance.hpp>
#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/hosting/param_text.hpp>
#include <attitude/io/text_reader.hpp>

#include "graph_kinds.hpp"
#include "graph_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

namespace attitude {

using namespace graph_yaml;

namespace {

namespace fs = std::filesystem;

WrittenValue parse_value(Ctx &c, const YAML::Node &n, const std::string &field, int depth = 0) {
  WrittenValue w;
  w.pos = c.pos(n);
  if (n.IsScalar()) {
    w.kind = WrittenValue::kScalar;
    w.scalar = n.Scalar();
  } else if (n.IsSequence() && depth < 2) {
    w.kind = WrittenValue::kList;
    if (n.size() == 0) c.error(n, field, "empty list");
    for (std::size_t i = 0; i < n.size(); ++i)
      w.items.push_back(parse_value(c, n[i], field + "[" + std::to_string(i) + "]", depth + 1));
  } else if (n.IsMap() && depth == 0) {
    w.kind = WrittenValue::kRange;
    check_keys(c, n, field, {"from", "to", "step"});
    double *slots[] = {&w.from, &w.to, &w.step};
    const char *names[] = {"from", "to", "step"};
    for (int i = 0; i < 3; ++i) {
      const YAML::Node v = n[names[i]];
      if (!v) {
        c.error(n, field, std::string("a range needs '") + names[i] + "'");
      } else if (!v.IsScalar() || !parse_number(v.Scalar(), *slots[i])) {
        c.error(v, field + "." + names[i], "expected a finite number");
      }
    }
    if (w.step <= 0 && n["step"]) c.error(n["step"], field + ".step", "must be positive");
    if (w.to < w.from) c.error(n, field, "'to' is below 'from'");
    if (w.step > 0 && (w.to - w.from) / w.step > 100000) c.error(n, field, "more than 100000 values");
  } else {
    c.error(n, field, std::string("expected a value, a list of values or {from, to, step}, found ") + kind_name(n));
  }
  return w;
}

uint32_t parse_frame(Ctx &c, const YAML::Node &n, const std::string &field) {
  std::string s;
  if (!get_string(c, n, field, s)) return ATT_FRAME_ENU;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (s == "enu") return ATT_FRAME_ENU;
  if (s == "ned") return ATT_FRAME_NED;
  c.error(n, field, "'" + s + "': expected enu or ned");
  return ATT_FRAME_ENU;
}

void parse_vars(Ctx &c, const YAML::Node &n) {
  if (!n) return;
  if (!n.IsMap()) {
    c.error(n, "vars", std::string("expected a mapping of NAME: value, found ") + kind_name(n));
    return;
  }
  for (const auto &kv : n) {
    const std::string name = kv.first.Scalar();
    const std::string field = "vars." + name;
    bool ok = !name.empty();
    for (char ch : name) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
    if (!ok) {
      c.error(kv.first, field, "variable names are letters, digits and _");
      continue;
    }
    const YAML::Node &v = kv.second;
    std::string value;
    if (v.IsScalar()) {
      get_string(c, v, field, value);
    } else if (v.IsMap()) {
      check_keys(c, v, field, {"env", "default", "first_existing"});
      std::string env;
      if (v["env"] && get_string(c, v["env"], field + ".env", env, false)) {
        if (const char *e = std::getenv(env.c_str()); e && *e) value = e;
      }
      if (v["default"] && v["first_existing"])
        c.error(v, field, "give either default or first_existing, not both");
      if (value.empty() && v["default"]) get_string(c, v["default"], field + ".default", value);
      if (value.empty() && v["first_existing"]) {
        // The first path of the list that exists, else the last one (so that what fails names it).
        std::vector<std::string> candidates;
        get_string_list(c, v["first_existing"], field + ".first_existing", candidates);
        if (!candidates.empty()) {
          value = candidates.back();
          for (const std::string &p : candidates) {
            std::error_code ec;
            if (std::filesystem::exists(p, ec)) {
              value = p;
              break;
            }
          }
        }
      }
      if (value.empty() && !v["default"] && !v["first_existing"])
        c.error(v, field, "environment variable " + env + " is not set and no default is given");
    } else {
      c.error(v, field, std::string("expected a string, {env, default} or {env, first_existing}, found ") + kind_name(v));
    }
    c.vars[name] = value;
  }
}

void parse_gate(Ctx &c, const YAML::Node &n, const std::string &f, GateSpec &gs) {
  gs.pos = c.pos(n);
  if (!n.IsMap()) {
    c.error(n, f, std::string("expected a mapping, found ") + kind_name(n));
    return;
  }
  check_keys(c, n, f, {"threshold_uT", "reference_uT", "wait", "wait_s", "replay", "replay_s", "buffer", "repeat_oldest",
                       "replay_overwrites_current", "replay_params"});
  GateOptions &o = gs.options;
  if (n["threshold_uT"]) get_double(c, n["threshold_uT"], f + ".threshold_uT", o.threshold_uT, 0.0, 1e6);
  if (n["reference_uT"]) get_double(c, n["reference_uT"], f + ".reference_uT", o.reference_norm_uT, 0.0, 1e6);
  if (n["wait"]) get_bool(c, n["wait"], f + ".wait", o.wait);
  if (n["wait_s"]) get_double(c, n["wait_s"], f + ".wait_s", o.wait_s, 0.0, 1e6);
  if (n["replay"]) get_bool(c, n["replay"], f + ".replay", o.replay);
  if (n["replay_s"]) get_double(c, n["replay_s"], f + ".replay_s", o.replay_s, 0.0, 3600.0);
  if (n["repeat_oldest"]) get_bool(c, n["repeat_oldest"], f + ".repeat_oldest", o.repeat_oldest);
  if (n["replay_overwrites_current"])
    get_bool(c, n["replay_overwrites_current"], f + ".replay_overwrites_current", o.replay_overwrites_current);
  if (const YAML::Node b = n["buffer"]) {
    std::string s;
    if (get_string(c, b, f + ".buffer", s)) {
      if (s == "before") o.buffer = GateOptions::Buffer::kBefore;
      else if (s == "after") o.buffer = GateOptions::Buffer::kAfter;
      else c.error(b, f + ".buffer", "'" + s + "': expected before or after");
    }
  }
  if (const YAML::Node p = n["replay_params"]) {
    if (!p.IsMap()) {
      c.error(p, f + ".replay_params", "expected a mapping of key: value");
    } else {
      for (const auto &kv : p) {
        ParamSetting ps;
        ps.pos = c.pos(kv.first);
        ps.key = kv.first.Scalar();
        ps.written = parse_value(c, kv.second, f + ".replay_params." + ps.key);
        gs.replay_params.push_back(ps);
      }
    }
  }
}

// A filter entry as its jobs' identity holds it: what changes its results besides the parameters (which
// the identity holds as resolved): the plugin, the frame, the gate. Its name is only its label.
std::string identity_text(const YAML::Node &e) {
  if (!e.IsMap()) return YAML::Dump(e);
  YAML::Node n = YAML::Clone(e);
  n.remove("params");
  n.remove("name");
  return YAML::Dump(n);
}

void parse_filters(Ctx &c, const YAML::Node &n, Graph &g) {
  if (!n) {
    c.problems.push_back(c.file + ": filters: missing (expected a list of {plugin, params})");
    return;
  }
  if (!n.IsSequence()) {
    c.error(n, "filters", "expected a list (it may be empty, [], for a graph of recording statistics only)");
    return;
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    const std::string f = "filters[" + std::to_string(i) + "]";
    FilterSpec fs;
    fs.pos = c.pos(e);
    fs.text = identity_text(e);
    if (e.IsScalar()) {  // shorthand: just the plugin id
      get_string(c, e, f, fs.plugin);
    } else if (e.IsMap()) {
      check_keys(c, e, f, {"plugin", "name", "params", "frame", "gate"});
      if (e["gate"]) {
        fs.gated = true;
        parse_gate(c, e["gate"], f + ".gate", fs.gate);
      }
      if (!e["plugin"]) c.error(e, f + ".plugin", "missing (expected a filter id, see `attitude plugins`)");
      else get_string(c, e["plugin"], f + ".plugin", fs.plugin);
      if (e["name"]) get_string(c, e["name"], f + ".name", fs.name);
      if (e["frame"]) fs.frame = parse_frame(c, e["frame"], f + ".frame");
      if (const YAML::Node p = e["params"]) {
        if (!p.IsMap()) {
          c.error(p, f + ".params", std::string("expected a mapping of key: value, found ") + kind_name(p));
        } else {
          for (const auto &kv : p) {
            ParamSetting ps;
            ps.pos = c.pos(kv.first);
            ps.key = kv.first.Scalar();
            ps.written = parse_value(c, kv.second, f + ".params." + ps.key);
            fs.params.push_back(ps);
          }
        }
      }
    } else {
      c.error(e, f, std::string("expected a plugin id or a mapping, found ") + kind_name(e));
      continue;
    }
    if (fs.name.empty()) fs.name = fs.plugin;
    if (!fs.name.empty() && !names.insert(fs.name).second)
      c.error(e, f + ".name", "'" + fs.name + "' is used by another filter (give each a unique name)");
    g.filters.push_back(fs);
  }
}

}  // namespace

std::string attitude_cache_dir() {
  if (const char *e = std::getenv("ATTITUDE_CACHE"); e && *e) return e;
  if (const char *e = std::getenv("XDG_CACHE_HOME"); e && *e) return (std::filesystem::path(e) / "attitude").string();
  if (const char *e = std::getenv("HOME"); e && *e) return (std::filesystem::path(e) / ".cache" / "attitude").string();
  return (std::filesystem::temp_directory_path() / "attitude-cache").string();
}

namespace {

Graph parse_root(Ctx &c, const YAML::Node &root, const std::string &dir) {
  Graph g;
  g.path = c.file;
  if (!root.IsMap()) {
    c.problems.push_back(c.pos(root).str() + ": expected a mapping at the top level (experiment, inputs, filters, sinks)");
    throw GraphError(c.problems);
  }
  check_keys(c, root, "", {"experiment", "description", "vars", "plugin_paths", "inputs", "filters", "sinks", "base", "threads"});
  c.vars["GRAPH_DIR"] = dir;
  c.vars["ATTITUDE_CACHE"] = attitude_cache_dir();
  parse_vars(c, root["vars"]);
  if (!root["experiment"]) {
    c.problems.push_back(c.file + ": experiment: missing (expected a short name for the results folder)");
  } else if (get_string(c, root["experiment"], "experiment", g.experiment)) {
    bool ok = !g.experiment.empty() && g.experiment[0] != '.';  // it names a folder: not "." or ".."
    for (char ch : g.experiment) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.');
    if (!ok)
      c.error(root["experiment"], "experiment",
              "'" + g.experiment + "': use letters, digits, '-', '_' and '.' (not first)");
  }
  if (root["description"]) get_string(c, root["description"], "description", g.description);
  if (root["plugin_paths"]) get_string_list(c, root["plugin_paths"], "plugin_paths", g.plugin_paths);
  // Relative to the graph file's folder, not to the working folder.
  for (auto &p : g.plugin_paths)
    if (!p.empty() && fs::path(p).is_relative()) p = (fs::path(dir) / p).lexically_normal().string();
  parse_inputs(c, root["inputs"], g);
  parse_filters(c, root["filters"], g);
  parse_sinks(c, root["sinks"], g);
  if (root["threads"]) {
    double t = 0;
    if (get_double(c, root["threads"], "threads", t, 0, 1024)) g.threads = static_cast<unsigned>(t);
  }
  g.vars = c.vars;
  if (!c.problems.empty()) throw GraphError(c.problems);
  return g;
}

void resolve_param(std::vector<std::string> &problems, const std::string &where, const att_param_desc &d,
                   ParamSetting &ps) {
  auto bad = [&](const SourcePos &pos, const std::string &msg) { problems.push_back(pos.str() + ": " + where + ": " + msg); };
  auto one = [&](const WrittenValue &w, std::vector<double> &out) -> bool {
    if (d.count == 1) {
      if (w.kind != WrittenValue::kScalar) {
        bad(w.pos, "expected a single value");
        return false;
      }
      double v = 0;
      const std::string why = param_value_from_text(d, w.scalar, v);
      if (!why.empty()) {
        bad(w.pos, why);
        return false;
      }
      out = {v};
      return true;
    }
    if (w.kind != WrittenValue::kList || w.items.size() != d.count) {
      bad(w.pos, "expected a list of " + std::to_string(d.count) + " values");
      return false;
    }
    out.clear();
    for (const auto &it : w.items) {
      double v = 0;
      const std::string why =
          it.kind == WrittenValue::kScalar ? param_value_from_text(d, it.scalar, v) : "expected a value";
      if (!why.empty()) {
        bad(it.pos, why);
        return false;
      }
      out.push_back(v);
    }
    return true;
  };
  ps.alternatives.clear();
  const WrittenValue &w = ps.written;
  std::vector<double> v;
  if (w.kind == WrittenValue::kRange) {
    if (d.count != 1 || d.type == ATT_PARAM_ENUM || d.type == ATT_PARAM_BOOL) {
      bad(w.pos, "a {from, to, step} range needs a scalar numeric parameter");
      return;
    }
    const auto n = static_cast<std::size_t>(std::floor((w.to - w.from) / w.step + 1e-9)) + 1;
    for (std::size_t k = 0; k < n; ++k) {
      const double x = w.from + static_cast<double>(k) * w.step;
      WrittenValue s;
      s.pos = w.pos;
      s.scalar = format_number(x, 12);
      if (!one(s, v)) return;
      ps.alternatives.push_back(v);
    }
  } else if (d.count == 1 && w.kind == WrittenValue::kList) {
    for (const auto &it : w.items) {
      if (!one(it, v)) return;
      ps.alternatives.push_back(v);
    }
  } else if (d.count > 1 && w.kind == WrittenValue::kList && !w.items.empty() && w.items[0].kind == WrittenValue::kList) {
    for (const auto &it : w.items) {
      if (!one(it, v)) return;
      ps.alternatives.push_back(v);
    }
  } else {
    if (!one(w, v)) return;
    ps.alternatives.push_back(v);
  }
  ps.labels.clear();
  for (const auto &a : ps.alternatives) ps.labels.push_back(param_values_text(d, a));
}

}  // namespace

GraphError::GraphError(std::vector<std::string> problems)
    : std::runtime_error(join(problems)), problems_(std::move(problems)) {}

std::string SourcePos::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string substitute(const std::string &s, const std::map<std::string, std::string> &vars,
                       std::vector<std::string> *unknown, std::size_t max_bytes, bool *cut) {
  std::string out;
  std::size_t i = 0;
  if (cut) *cut = false;
  auto append = [&](const char *p, std::size_t n) {
    if (n > max_bytes - out.size()) {
      if (cut) *cut = true;
      return false;
    }
    out.append(p, n);
    return true;
  };
  while (i < s.size()) {
    if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == '{') {
      const std::size_t e = s.find('}', i + 2);
      if (e == std::string::npos) {
        append(s.data() + i, s.size() - i);
        break;
      }
      const std::string name = s.substr(i + 2, e - i - 2);
      bool ok = true;
      if (auto it = vars.find(name); it != vars.end())
        ok = append(it->second.data(), it->second.size());
      else if (const char *env = std::getenv(name.c_str()))
        ok = append(env, std::strlen(env));
      else if (unknown)
        unknown->push_back(name);
      if (!ok) return out;
      i = e + 1;
    } else {
      if (!append(&s[i++], 1)) return out;
    }
  }
  return out;
}

namespace {

YAML::Node load_yaml(const std::string &text, const std::string &name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception &e) {
    SourcePos p;
    p.file = name;
    if (!e.mark.is_null()) {
      p.line = e.mark.line + 1;
      p.column = e.mark.column + 1;
    }
    throw GraphError({p.str() + ": YAML syntax error: " + e.msg});
  }
}

// `over` on top of `base`: mappings merge key by key (recursively), anything else is replaced.
YAML::Node merge(const YAML::Node &base, const YAML::Node &over) {
  if (!base.IsMap() || !over.IsMap()) return over;
  YAML::Node out = YAML::Clone(base);
  for (const auto &kv : over) {
    const std::string k = kv.first.Scalar();
    out[k] = out[k] && out[k].IsMap() && kv.second.IsMap() ? merge(out[k], kv.second) : kv.second;
  }
  return out;
}

// Refuses a graph whose files together (`total` bytes so far) exceed kMaxGraphBytes.
void check_graph_size(std::size_t &total, std::size_t more, const std::string &name) {
  total += more;
  if (total > kMaxGraphBytes)
    throw GraphError({name + ": the graph" + (total > more ? " and its bases" : std::string()) + " make " +
                      std::to_string(total) + " bytes of text, more than the limit of " +
                      std::to_string(kMaxGraphBytes)});
}

// Resolves `base: other.yaml` (relative to the file's folder), up to 8 levels.
YAML::Node with_bases(YAML::Node root, const std::string &name, const std::string &dir, int depth, std::size_t &total) {
  if (!root.IsMap() || !root["base"]) return root;
  const YAML::Node b = root["base"];
  if (!b.IsScalar()) throw GraphError({name + ": base: expected the file name of another graph"});
  if (depth > 8) throw GraphError({name + ": base: more than 8 levels (a cycle?)"});
  fs::path path(b.Scalar());
  if (path.is_relative()) path = fs::path(dir) / path;
  std::string text;
  try {
    text = read_file(path.string());
  } catch (const std::exception &e) {
    SourcePos p;
    p.file = name;
    p.line = b.Mark().line + 1;
    p.column = b.Mark().column + 1;
    throw GraphError({p.str() + ": base: " + e.what()});
  }
  check_graph_size(total, text.size(), path.string());
  YAML::Node base =
      with_bases(load_yaml(text, path.string()), path.string(), path.parent_path().string(), depth + 1, total);
  YAML::Node over = YAML::Clone(root);
  over.remove("base");
  return merge(base, over);
}

}  // namespace

Graph parse_graph_text(const std::string &text, const std::string &name, const std::string &dir) {
  Ctx c;
  c.file = name;
  std::size_t total = 0;
  check_graph_size(total, text.size(), name);
  YAML::Node root = with_bases(load_yaml(text, name), name, dir, 0, total);
  try {
    Graph g = parse_root(c, root, dir);
    g.text = YAML::Dump(root);
    return g;
  } catch (const GraphError &) {
    throw;
  } catch (const YAML::Exception &e) {
    c.problems.push_back(name + ": " + e.what());
    throw GraphError(c.problems);
  }
}

Graph parse_graph(const std::string &path) {
  std::error_code size_ec;
  const auto size = fs::file_size(path, size_ec);  // refused before it is read
  if (!size_ec && size > kMaxGraphBytes)
    throw GraphError({path + ": " + std::to_string(size) + " bytes, more than the limit of " +
                      std::to_string(kMaxGraphBytes) + " for a graph"});
  const std::string text = read_file(path);
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  return parse_graph_text(text, path, (ec ? fs::path(path) : abs).parent_path().lexically_normal().string());
}

void resolve_graph(Graph &g, const PluginRegistry &registry) {
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < g.filters.size(); ++i) {
    FilterSpec &f = g.filters[i];
    const std::string where = "filters[" + std::to_string(i) + "]";
    const FilterEntry *e = registry.find(f.plugin);
    if (!e) {
      const auto sug = registry.suggestions(f.plugin);
      problems.push_back(f.pos.str() + ": " + where + ".plugin: no plugin provides filter '" + f.plugin + "'" +
                         (sug.empty() ? "" : " (did you mean '" + sug[0] + "'?)") + "; see `attitude plugins`" +
                         (registry.searched().empty() ? "" : "; folders searched: " + join(registry.searched(), ", ")));
      continue;
    }
    f.entry = *e;
    const att_filter_desc &d = *e->desc;
    if (f.frame == ATT_FRAME_NED && !(d.capabilities & ATT_CAP_FRAME_NED))
      problems.push_back(f.pos.str() + ": " + where + ".frame: filter '" + d.id + "' supports ENU only");
    if (f.gated && (d.capabilities & ATT_CAP_NON_CAUSAL))
      problems.push_back(f.gate.pos.str() + ": " + where + ".gate: filter '" + d.id +
                         "' is non-causal (ATT_CAP_NON_CAUSAL): the gate feeds it one sample at a time; run it "
                         "without the gate");
    std::set<std::string> seen;
    for (auto &ps : f.params) {
      const std::string pw = where + ".params." + ps.key;
      if (!seen.insert(ps.key).second) {
        problems.push_back(ps.pos.str() + ": " + pw + ": given twice");
        continue;
      }
      const att_param_desc *pd = nullptr;
      std::vector<std::string> keys;
      for (uint32_t k = 0; k < d.param_count; ++k) {
        keys.push_back(d.params[k].key);
        if (ps.key == d.params[k].key) pd = &d.params[k];
      }
      if (!pd) {
        const std::string hint = closest_name(ps.key, keys, 3);
        problems.push_back(ps.pos.str() + ": " + pw + ": filter '" + d.id + "' has no parameter '" + ps.key + "'" +
                           (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                           (keys.empty() ? "; it has no parameters" : "; expected one of: " + join(keys, ", ")));
        continue;
      }
      if (pd->flags & ATT_PF_READONLY) {
        problems.push_back(ps.pos.str() + ": " + pw + ": read-only parameter");
        continue;
      }
      ps.desc = pd;
      resolve_param(problems, pw + " (" + d.id + ")", *pd, ps);
    }
    if (f.gated) {
      f.gate.options.replay_params.clear();
      for (auto &ps : f.gate.replay_params) {
        const std::string pw = where + ".gate.replay_params." + ps.key;
        const att_param_desc *pd = nullptr;
        for (uint32_t k = 0; k < d.param_count; ++k)
          if (ps.key == d.params[k].key) pd = &d.params[k];
        if (!pd) {
          problems.push_back(ps.pos.str() + ": " + pw + ": filter '" + d.id + "' has no parameter '" + ps.key + "'");
          continue;
        }
        if (!(pd->flags & ATT_PF_RUNTIME)) {
          problems.push_back(ps.pos.str() + ": " + pw + ": '" + ps.key + "' cannot change while the filter runs (not a runtime parameter)");
          continue;
        }
        ps.desc = pd;
        resolve_param(problems, pw + " (" + d.id + ")", *pd, ps);
        if (ps.alternatives.size() > 1) problems.push_back(ps.pos.str() + ": " + pw + ": one value expected");
        else if (ps.alternatives.size() == 1) f.gate.options.replay_params.emplace_back(ps.key, ps.alternatives[0]);
      }
    }
  }
  if (!problems.empty()) throw GraphError(problems);
}

}  // namespace attitude
