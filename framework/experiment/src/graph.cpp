#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/io/text_reader.hpp>

#include "graph_kinds.hpp"
#include "graph_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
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
      } else if (!v.IsScalar() || !parse_double(v.Scalar(), *slots[i])) {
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
        ParamSpec ps;
        ps.pos = c.pos(kv.first);
        ps.key = kv.first.Scalar();
        ps.written = parse_value(c, kv.second, f + ".replay_params." + ps.key);
        gs.replay_params.push_back(ps);
      }
    }
  }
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
            ParamSpec ps;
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

std::vector<std::string> expand_metric_groups(const std::string &id) {
  if (id == "broad") return {"total_rmse", "heading_rmse", "inclination_rmse"};
  if (id == "paper") return {"qad_mean", "qad_std", "yaw_mean", "yaw_std", "pitch_mean", "pitch_std", "roll_mean", "roll_std"};
  return {id};
}

void parse_sinks(Ctx &c, const YAML::Node &n, Graph &g) {
  if (!n) return;
  if (!n.IsSequence()) {
    c.error(n, "sinks", std::string("expected a list, found ") + kind_name(n));
    return;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    const std::string f = "sinks[" + std::to_string(i) + "]";
    if (!e.IsMap()) {
      c.error(e, f, std::string("expected a mapping, found ") + kind_name(e));
      continue;
    }
    SinkSpec s;
    s.pos = c.pos(e);
    if (!e["type"]) {
      c.error(e, f + ".type", "missing (expected metrics or estimates)");
      continue;
    }
    get_string(c, e["type"], f + ".type", s.type);
    auto group = [&](const char *key) {
      if (!e[key]) return;
      std::string v;
      if (!get_string(c, e[key], f + "." + key, v)) return;
      static const std::vector<std::string> allowed = {"recording", "input", "motion", "device", "platform", "user",
                                                       "mag_perturbation", "calibration", "dataset"};
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
        c.error(e[key], f + "." + key, "'" + v + "': expected one of: " + join(allowed, ", "));
      else s.group_by = v;
    };
    auto print = [&] {
      if (e["print"]) get_bool(c, e["print"], f + ".print", s.print);
    };
    if (s.type == "metrics") {
      check_keys(c, e, f, {"type", "metrics", "out", "print", "group_by", "remove_offset", "timing"});
      std::vector<std::string> ids;
      if (e["metrics"]) get_string_list(c, e["metrics"], f + ".metrics", ids);
      else ids = {"broad"};
      for (const auto &id : ids)
        for (const auto &m : expand_metric_groups(id)) {
          if (!find_metric(m)) {
            std::vector<std::string> all = {"broad", "paper"};
            for (const auto &mi : metric_catalog()) all.push_back(mi.id);
            c.error(e["metrics"], f + ".metrics", "'" + m + "' is not a metric; expected one of: " + join(all, ", "));
          } else if (std::find(s.metrics.begin(), s.metrics.end(), m) == s.metrics.end()) {
            s.metrics.push_back(m);
          }
        }
      if (e["out"]) get_string(c, e["out"], f + ".out", s.out);
      print();
      group("group_by");
      if (e["remove_offset"]) get_bool(c, e["remove_offset"], f + ".remove_offset", s.remove_offset);
      if (e["timing"]) get_bool(c, e["timing"], f + ".timing", s.timing);
    } else if (s.type == "recording-stats") {
      check_keys(c, e, f, {"type", "stats", "out", "print", "group_by"});
      std::vector<std::string> ids;
      if (e["stats"]) get_string_list(c, e["stats"], f + ".stats", ids);
      else ids = {"acc_norm_mean", "acc_norm_std", "mag_norm_mean", "mag_norm_std"};
      for (const auto &id : ids) {
        if (!find_recording_stat(id)) {
          std::vector<std::string> all;
          for (const auto &st : recording_stat_catalog()) all.push_back(st.id);
          c.error(e["stats"], f + ".stats", "'" + id + "' is not a recording statistic; expected one of: " + join(all, ", "));
        } else {
          s.metrics.push_back(id);
        }
      }
      if (e["out"]) get_string(c, e["out"], f + ".out", s.out);
      print();
      group("group_by");
    } else if (s.type == "estimates" || s.type == "series") {
      check_keys(c, e, f, {"type", "dir", "recordings", "every"});
      s.dir = s.type == "estimates" ? "estimates" : "series";
      if (e["dir"]) get_string(c, e["dir"], f + ".dir", s.dir);
      if (e["recordings"]) get_string_list(c, e["recordings"], f + ".recordings", s.recordings);
      if (e["every"]) {
        double v = 1;
        if (get_double(c, e["every"], f + ".every", v, 1, 1e9)) s.every = static_cast<std::size_t>(v);
      }
    } else if (s.type == "report") {
      check_keys(c, e, f, {"type", "out"});
      s.out = "report.html";
      if (e["out"]) get_string(c, e["out"], f + ".out", s.out);
    } else {
      c.error(e["type"], f + ".type", "'" + s.type + "' is not a sink type (expected metrics, recording-stats, estimates, series or report)");
      continue;
    }
    g.sinks.push_back(s);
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
    bool ok = !g.experiment.empty();
    for (char ch : g.experiment) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.');
    if (!ok) c.error(root["experiment"], "experiment", "'" + g.experiment + "': use letters, digits, '-', '_' and '.'");
  }
  if (root["description"]) get_string(c, root["description"], "description", g.description);
  if (root["plugin_paths"]) get_string_list(c, root["plugin_paths"], "plugin_paths", g.plugin_paths);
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

// Converts one scalar to a parameter value of descriptor d; "" on success, else the reason.
std::string scalar_value(const att_param_desc &d, const std::string &s, double &v) {
  if (d.type == ATT_PARAM_ENUM) {
    for (std::size_t k = 0; d.enum_labels && d.enum_labels[k]; ++k)
      if (s == d.enum_labels[k]) {
        v = static_cast<double>(k);
        return {};
      }
    std::string labels;
    for (std::size_t k = 0; d.enum_labels && d.enum_labels[k]; ++k) labels += (k ? ", " : "") + std::string(d.enum_labels[k]);
    return "'" + s + "' is not one of: " + labels;
  }
  if (d.type == ATT_PARAM_BOOL) {
    std::string l = s;
    std::transform(l.begin(), l.end(), l.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (l == "true" || l == "yes" || l == "on" || l == "1") v = 1.0;
    else if (l == "false" || l == "no" || l == "off" || l == "0") v = 0.0;
    else return "'" + s + "': expected true or false";
    return {};
  }
  if (!parse_double(s, v)) return "'" + s + "': expected a finite number";
  if (d.type == ATT_PARAM_I64 && v != std::floor(v)) return "'" + s + "': expected an integer";
  if (v < d.min_value || v > d.max_value) {
    std::ostringstream o;
    o.precision(12);
    o << s << " outside [" << d.min_value << ", " << d.max_value << "]" << (*d.unit ? std::string(" ") + d.unit : "");
    return o.str();
  }
  return {};
}

std::string label_of(const att_param_desc &d, const std::vector<double> &v) {
  std::ostringstream o;
  o.precision(10);
  if (v.size() > 1) o << "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) o << ",";
    if (d.type == ATT_PARAM_ENUM) o << d.enum_labels[static_cast<std::size_t>(v[i])];
    else if (d.type == ATT_PARAM_BOOL) o << (v[i] != 0 ? "true" : "false");
    else o << v[i];
  }
  if (v.size() > 1) o << "]";
  return o.str();
}

void resolve_param(std::vector<std::string> &problems, const std::string &where, const att_param_desc &d, ParamSpec &ps) {
  auto bad = [&](const SourcePos &pos, const std::string &msg) { problems.push_back(pos.str() + ": " + where + ": " + msg); };
  auto one = [&](const WrittenValue &w, std::vector<double> &out) -> bool {
    if (d.count == 1) {
      if (w.kind != WrittenValue::kScalar) {
        bad(w.pos, "expected a single value");
        return false;
      }
      double v = 0;
      const std::string why = scalar_value(d, w.scalar, v);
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
      const std::string why = it.kind == WrittenValue::kScalar ? scalar_value(d, it.scalar, v) : "expected a value";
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
      std::ostringstream o;
      o.precision(12);
      o << x;
      WrittenValue s;
      s.pos = w.pos;
      s.scalar = o.str();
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
  for (const auto &a : ps.alternatives) ps.labels.push_back(label_of(d, a));
}

}  // namespace

GraphError::GraphError(std::vector<std::string> problems)
    : std::runtime_error(join(problems)), problems_(std::move(problems)) {}

std::string SourcePos::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string substitute(const std::string &s, const std::map<std::string, std::string> &vars, std::vector<std::string> *unknown) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == '{') {
      const std::size_t e = s.find('}', i + 2);
      if (e == std::string::npos) {
        out += s.substr(i);
        break;
      }
      const std::string name = s.substr(i + 2, e - i - 2);
      if (auto it = vars.find(name); it != vars.end()) out += it->second;
      else if (const char *env = std::getenv(name.c_str())) out += env;
      else if (unknown) unknown->push_back(name);
      i = e + 1;
    } else {
      out += s[i++];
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

// Resolves `base: other.yaml` (relative to the file's folder), up to 8 levels.
YAML::Node with_bases(YAML::Node root, const std::string &name, const std::string &dir, int depth) {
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
  YAML::Node base = with_bases(load_yaml(text, path.string()), path.string(), path.parent_path().string(), depth + 1);
  YAML::Node over = YAML::Clone(root);
  over.remove("base");
  return merge(base, over);
}

}  // namespace

Graph parse_graph_text(const std::string &text, const std::string &name, const std::string &dir) {
  Ctx c;
  c.file = name;
  YAML::Node root = with_bases(load_yaml(text, name), name, dir, 0);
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
                         (sug.empty() ? "" : " (did you mean '" + sug[0] + "'?)") + "; see `attitude plugins`");
      continue;
    }
    f.entry = *e;
    const att_filter_desc &d = *e->desc;
    if (f.frame == ATT_FRAME_NED && !(d.capabilities & ATT_CAP_FRAME_NED))
      problems.push_back(f.pos.str() + ": " + where + ".frame: filter '" + d.id + "' supports ENU only");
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
        const std::string hint = closest(ps.key, keys);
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
