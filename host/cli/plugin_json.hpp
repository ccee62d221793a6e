// `attitude plugins --json` and `attitude describe --json`: the forms docs/cli-json.md documents
// ("attitude-plugins/1", "attitude-filter/1").
#pragma once

#include <attitude/hosting/plugin_registry.hpp>
#include <string>

namespace attitude::cli {

// Every filter found (without parameters) and every rejected file.
std::string plugins_json(const PluginRegistry &reg);
// One filter with its parameters.
std::string filter_json(const FilterEntry &f);

}  // namespace attitude::cli
