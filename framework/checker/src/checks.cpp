// The checks of `attitude check-plugin` by name, each run inside a child process (see plugin_check.cpp):
// library checks (checks_library.cpp), then filter checks (checks_parameters, checks_lifecycle,
// checks_hostile, checks_conventions, checks_update_batch, checks_realtime), over checks_support.hpp.
#include <string>
#include <utility>

#include "checks_support.hpp"

namespace attitude::check_detail {

Outcome run_library_check(const std::string &path, const std::string &check) {
  try {
    if (check == "load") return {CheckStatus::kPass, check_load(path), {}};
    if (check == "negotiate") return {CheckStatus::kPass, check_negotiate(path), {}};
    if (check == "descriptors") return check_descriptors(path);
    return {CheckStatus::kFail, "checker error: unknown library check '" + check + "'", {}};
  } catch (const Fail &f) {
    return {CheckStatus::kFail, f.why, {}};
  } catch (const Skip &s) {
    return {CheckStatus::kSkip, s.why, {}};
  }
}

Outcome run_filter_check(const std::string &path, const std::string &filter, const std::string &check) {
  using Fn = std::string (*)(Ctx &);
  static const std::pair<const char *, Fn> kFns[] = {
      {"create", &check_create},
      {"parameters", &check_parameters},
      {"parameter-ranges", &check_parameter_ranges},
      {"runtime-parameters", &check_runtime_parameters},
      {"update-before-initialize", &check_update_before_initialize},
      {"time-order", &check_time_order},
      {"reinitialize", &check_reinitialize},
      {"hostile-inputs", &check_hostile_inputs},
      {"output-fields", &check_output_fields},
      {"conventions", &check_conventions},
      {"determinism", &check_determinism},
      {"synthetic-recording", &check_synthetic},
      {"update-batch", &check_update_batch},
      {"state", &check_state},
      {"realtime", &check_realtime},
  };
  try {
    Ctx c{load_negotiated(path), nullptr};
    c.d = find_desc(c.L, filter);
    data();
    other_data();
    for (const auto &[name, fn] : kFns) {
      if (check != name) continue;
      std::string reason = fn(c);
      if (c.L.lib->deinit) c.L.lib->deinit();
      return {CheckStatus::kPass, reason, {}};
    }
    return {CheckStatus::kFail, "checker error: unknown check '" + check + "'", {}};
  } catch (const Fail &f) {
    alloc_counter::arm(false);
    return {CheckStatus::kFail, f.why, {}};
  } catch (const Skip &s) {
    return {CheckStatus::kSkip, s.why, {}};
  }
}

}  // namespace attitude::check_detail
