#include "plugin_json.hpp"

#include <nlohmann/json.hpp>

namespace attitude::cli {
namespace {

using nlohmann::ordered_json;

ordered_json capability_list(uint64_t caps) {
  ordered_json out = ordered_json::array();
  const std::string names = capability_names(caps);
  for (std::size_t at = 0; at < names.size();) {
    const std::size_t comma = std::min(names.find(',', at), names.size());
    out.push_back(names.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

ordered_json filter_head(const FilterEntry &f) {
  const att_filter_desc &d = *f.desc;
  ordered_json j;
  j["id"] = d.id;
  j["name"] = d.name;
  j["version"] = d.version;
  j["vendor"] = d.vendor;
  j["file"] = f.library->path;
  j["interface_version"] = f.library->version;
  j["capabilities"] = capability_list(d.capabilities);
  return j;
}

// One element of a parameter value as JSON: an integer, a bool, an enum's label or a number.
ordered_json element(const att_param_desc &p, double v) {
  switch (p.type) {
    case ATT_PARAM_I64:
      return static_cast<int64_t>(v);
    case ATT_PARAM_BOOL:
      return v != 0;
    case ATT_PARAM_ENUM:
      return std::string(p.enum_labels[static_cast<std::size_t>(v)]);
    default:
      return v;
  }
}

ordered_json parameter(const att_param_desc &p) {
  ordered_json j;
  j["key"] = p.key;
  j["type"] = param_type_name(p.type);
  j["count"] = p.count;
  j["unit"] = p.unit;
  if (p.type == ATT_PARAM_ENUM) {
    ordered_json labels = ordered_json::array();
    for (std::size_t k = 0; p.enum_labels[k]; ++k) labels.push_back(p.enum_labels[k]);
    j["labels"] = labels;
  } else if (p.type != ATT_PARAM_BOOL) {
    j["min"] = element(p, p.min_value);
    j["max"] = element(p, p.max_value);
  }
  if (p.count == 1) {
    j["default"] = element(p, p.default_value[0]);
  } else {
    ordered_json v = ordered_json::array();
    for (uint32_t k = 0; k < p.count; ++k) v.push_back(element(p, p.default_value[k]));
    j["default"] = v;
  }
  j["runtime"] = (p.flags & ATT_PF_RUNTIME) != 0;
  j["read_only"] = (p.flags & ATT_PF_READONLY) != 0;
  j["description"] = p.description;
  return j;
}

}  // namespace

std::string plugins_json(const PluginRegistry &reg) {
  ordered_json j;
  j["format"] = "attitude-plugins/1";
  ordered_json filters = ordered_json::array();
  for (const auto &f : reg.filters()) {
    ordered_json x = filter_head(f);
    x["description"] = f.desc->description;
    filters.push_back(x);
  }
  j["filters"] = filters;
  ordered_json problems = ordered_json::array();
  for (const auto &p : reg.problems()) problems.push_back({{"file", p.path}, {"message", p.message}});
  j["problems"] = problems;
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

std::string filter_json(const FilterEntry &f) {
  ordered_json j;
  j["format"] = "attitude-filter/1";
  j.update(filter_head(f));
  j["description"] = f.desc->description;
  ordered_json params = ordered_json::array();
  for (uint32_t k = 0; k < f.desc->param_count; ++k) params.push_back(parameter(f.desc->params[k]));
  j["parameters"] = params;
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace attitude::cli
