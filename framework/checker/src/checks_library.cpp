// Library checks: the file loads, negotiates an interface version, and its descriptors are valid.
#include <dlfcn.h>

#include <attitude/hosting/plugin_registry.hpp>
#include <cstdio>
#include <string>

#include "checks_support.hpp"

namespace attitude::check_detail {

std::string check_load(const std::string &path) {
  open_library(path);
  return "dlopen(RTLD_NOW | RTLD_LOCAL) and dlsym('" ATT_ENTRY_SYMBOL "') succeed";
}

std::string check_negotiate(const std::string &path) {
  const Library L = open_library(path);
  const uint32_t cur = ATT_INTERFACE_VERSION;
  auto range = [](uint32_t a, uint32_t b) { return "[" + std::to_string(a) + ", " + std::to_string(b) + "]"; };
  auto accept = [&](uint32_t a, uint32_t b, const att_host_api *host) {
    att_negotiate_out out;
    const att_result r = negotiate(L, a, b, host, out);
    if (r != ATT_OK)
      fail("negotiate(" + range(a, b) + (host ? "" : ", host NULL") + ") returned " + code(r) + ", expected ATT_OK");
    if (out.version < a || out.version > b)
      fail("negotiate(" + range(a, b) + ") chose version " + std::to_string(out.version) + ", outside the range");
    if (!out.library) fail("negotiate(" + range(a, b) + ") returned ATT_OK with a NULL library");
    return out;
  };
  auto refuse = [&](uint32_t a, uint32_t b, bool exactly_unsupported) {
    att_negotiate_out out;
    const att_result r = negotiate(L, a, b, &kHost, out);
    if (r >= 0 || (exactly_unsupported && r != ATT_E_UNSUPPORTED))
      fail("negotiate(" + range(a, b) + ") returned " + code(r) + ", expected " +
           (exactly_unsupported ? "ATT_E_UNSUPPORTED" : "a refusal (negative code)") +
           (a > b ? " (min > max)" : " (no version the plugin implements lies in it)"));
  };
  const att_negotiate_out main = accept(kMinInterfaceVersion, cur, &kHost);
  if (main.library->deinit) main.library->deinit();
  const att_negotiate_out one = accept(1, 1, &kHost);
  if (one.version != 1) fail("negotiate([1, 1]) chose version " + std::to_string(one.version));
  if (one.library->deinit) one.library->deinit();
  const att_negotiate_out wide = accept(1, 99, &kHost);
  if (wide.version > cur)
    fail("negotiate([1, 99]) chose interface version " + std::to_string(wide.version) + ", newer than this checker's " +
         std::to_string(cur) + ": check it with a newer attitude");
  if (wide.version < main.version)
    fail("negotiate([1, 99]) chose version " + std::to_string(wide.version) + ", below the " +
         std::to_string(main.version) + " chosen from " + range(kMinInterfaceVersion, cur) +
         " (the highest version both support must be chosen)");
  if (wide.library->deinit) wide.library->deinit();
  refuse(cur + 1, 99, true);
  refuse(0, 0, false);
  refuse(2, 1, false);
  refuse(cur + 1, cur, false);
  const att_negotiate_out nohost = accept(kMinInterfaceVersion, cur, nullptr);
  if (nohost.library->deinit) nohost.library->deinit();
  // Idempotent across negotiate/deinit cycles: the same table, still valid.
  const att_negotiate_out again = accept(kMinInterfaceVersion, cur, &kHost);
  if (again.library != main.library || again.version != main.version)
    fail("negotiate is not idempotent: a second negotiate/deinit cycle returned another library table or version");
  const std::string why = validate_library(again.library, again.version);
  if (!why.empty()) fail("after a negotiate/deinit cycle: " + why);
  if (again.library->deinit) again.library->deinit();
  return "chose version " + std::to_string(main.version) + "; [1, 1] -> 1, [1, 99] -> " + std::to_string(wide.version) +
         "; " + range(cur + 1, 99) + ", [0, 0], [2, 1] refused; NULL host accepted; idempotent over deinit cycles";
}

Outcome check_descriptors(const std::string &path) {
  const Library L = load_negotiated(path);
  Outcome o;
  // ATT_CAP(0) .. ATT_CAP(9) in interface version 1, and ATT_CAP_NON_CAUSAL (10), a bit added without a new
  // version (attitude/plugin.h).
  constexpr uint64_t kKnownCaps = (uint64_t{1} << 11) - 1;
  constexpr uint32_t kKnownFlags = ATT_PF_RUNTIME | ATT_PF_READONLY;
  std::size_t params = 0;
  for (uint32_t i = 0; i < L.lib->filter_count; ++i) {
    const att_filter_desc *d = L.lib->get_filter(i);
    if (d->capabilities & ~kKnownCaps) {
      char b[32];
      std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(d->capabilities & ~kKnownCaps));
      fail(std::string("filter '") + d->id + "': capabilities: unknown bits " + b + " for interface version " +
           std::to_string(L.version));
    }
    for (uint32_t k = 0; k < d->param_count; ++k)
      if (d->params[k].flags & ~kKnownFlags)
        fail(std::string("filter '") + d->id + "': parameter '" + d->params[k].key + "': unknown flag bits");
    params += d->param_count;
    o.filters.push_back(d->id);
  }
  std::string ids;
  for (const auto &f : o.filters) ids += (ids.empty() ? "" : ", ") + f;
  o.status = CheckStatus::kPass;
  o.reason = std::to_string(o.filters.size()) + " filter(s) (" + ids + "), " + std::to_string(params) +
             " parameter(s): ids, keys, ranges, defaults and labels valid";
  return o;
}

}  // namespace attitude::check_detail
