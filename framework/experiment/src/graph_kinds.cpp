#include <algorithm>
#include "graph_kinds.hpp"

#include "kind_registry.hpp"

namespace attitude {

using namespace graph_yaml;

namespace {

void parse_detectors(Ctx &c, const YAML::Node &n, const std::string &field, std::vector<QsfDetector> &out) {
  if (!n.IsSequence()) {
    c.error(n, field, std::string("expected a list of detectors, found ") + kind_name(n));
    return;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node d = n[i];
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!d.IsMap() || !d["type"]) {
      c.error(d, f, "expected {type: renaudin-acc | renaudin-mag | mag-norm | acc-norm, ...}");
      continue;
    }
    QsfDetector q;
    std::string type;
    if (!get_string(c, d["type"], f + ".type", type)) continue;
    if (!parse_qsf_kind(type, q.kind)) {
      c.error(d["type"], f + ".type", "'" + type + "': expected renaudin-acc, renaudin-mag, mag-norm or acc-norm");
      continue;
    }
    const bool window = q.kind == QsfDetector::kRenaudinAcc || q.kind == QsfDetector::kRenaudinMag;
    std::vector<std::string> keys = {"type", "threshold"};
    if (window) keys.push_back("window");
    if (q.kind == QsfDetector::kRenaudinMag) keys.push_back("outlier");
    if (!window) keys.push_back("reference");
    check_keys(c, d, f, keys);
    // Defaults: the benchmark's (docs/benchmark-protocol.md section 5-6).
    q.threshold = q.kind == QsfDetector::kRenaudinAcc   ? 3.92
                  : q.kind == QsfDetector::kRenaudinMag ? 6.0
                  : q.kind == QsfDetector::kMagNorm     ? 15.0
                                                        : 0.5;
    if (d["threshold"]) get_double(c, d["threshold"], f + ".threshold", q.threshold, 0.0, 1e6);
    if (d["outlier"]) get_double(c, d["outlier"], f + ".outlier", q.outlier, 0.0, 1e6);
    if (d["reference"]) get_double(c, d["reference"], f + ".reference", q.reference, 0.0, 1e6);
    if (d["window"]) {
      double w = 0;
      if (get_double(c, d["window"], f + ".window", w, 1, 100000)) q.window = static_cast<std::size_t>(w);
    }
    out.push_back(q);
  }
}

}  // namespace

void parse_inputs(Ctx &c, const YAML::Node &n, Graph &g) {
  if (!n) {
    c.problems.push_back(c.file + ": inputs: missing (expected a list of recordings to run on)");
    return;
  }
  if (!n.IsSequence() || n.size() == 0) {
    c.error(n, "inputs", "expected a non-empty list");
    return;
  }
  const std::string types = join_or(input_kind_names());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    const std::string f = "inputs[" + std::to_string(i) + "]";
    if (!e.IsMap()) {
      c.error(e, f, std::string("expected a mapping, found ") + kind_name(e));
      continue;
    }
    InputSpec in;
    in.pos = c.pos(e);
    in.text = YAML::Dump(e);
    if (!e["type"]) {
      c.error(e, f + ".type", "missing (expected: " + types + ")");
      continue;
    }
    get_string(c, e["type"], f + ".type", in.type);
    const InputKind *kind = find_input_kind(in.type);
    if (!kind) {
      c.error(e["type"], f + ".type", "'" + in.type + "' is not a known input type (expected: " + types + ")");
      continue;
    }
    std::vector<std::string> keys = {"name", "type"};
    keys.insert(keys.end(), kind->keys.begin(), kind->keys.end());
    keys.push_back("detectors");
    check_keys(c, e, f, keys);
    in.config = kind->parse(c, e, f);
    if (e["name"]) get_string(c, e["name"], f + ".name", in.name);
    if (e["detectors"]) parse_detectors(c, e["detectors"], f + ".detectors", in.detectors);
    if (in.name.empty()) in.name = in.type + std::to_string(i);
    g.inputs.push_back(in);
    // What every input so far provides.
    if (c.recording_properties.empty() && g.inputs.size() == 1) {
      c.recording_properties = {"recording", "input"};
      c.recording_properties.insert(c.recording_properties.end(), kind->properties.begin(), kind->properties.end());
    } else {
      auto &p = c.recording_properties;
      p.erase(std::remove_if(p.begin() + 2, p.end(),
                             [&](const std::string &k) {
                               return std::find(kind->properties.begin(), kind->properties.end(), k) ==
                                      kind->properties.end();
                             }),
              p.end());
    }
  }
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
    const SinkKind *kind = find_sink_kind(s.type);
    if (!kind) {
      c.error(e["type"], f + ".type",
              "'" + s.type + "' is not a sink type (expected " + join_or(sink_kind_names()) + ")");
      continue;
    }
    check_keys(c, e, f, kind->keys);
    s.sink = kind->parse(c, e, f);
    g.sinks.push_back(s);
  }
}

}  // namespace attitude
