// libattitude_host: the C host API of attitude/host.h over the framework's plugin loader and its
// FilterInstance (attitude/hosting/filter_instance.hpp), the instance type the runner uses: the same checks at
// creation, on parameters (attitude/hosting/param_text.hpp) and on every output (guard bytes included).
//
// Every entry point is `noexcept` in effect: its body runs inside guard(), which turns any exception into
// a result code and the thread-local message. Nothing allocated here is freed by the caller, and nothing
// the caller allocated is freed here. Plugin code is never unloaded (the loader never calls dlclose), so
// descriptors stay valid for as long as a host or a filter refers to them.
#include <attitude/host.h>
#include <dlfcn.h>

#include "guard.hpp"

#include <algorithm>
#include <attitude/core/edit_distance.hpp>
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/param_text.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <vector>

#ifndef ATTITUDE_HOST_PLUGIN_DIR_FROM_LIB
#define ATTITUDE_HOST_PLUGIN_DIR_FROM_LIB "attitude/plugins"
#endif
#ifndef ATTITUDE_HOST_INSTALL_PLUGIN_DIR
#define ATTITUDE_HOST_INSTALL_PLUGIN_DIR ""
#endif
#ifndef ATTITUDE_HOST_VERSION_STRING
#define ATTITUDE_HOST_VERSION_STRING "0.0.0"
#endif

namespace attitude_host {
thread_local std::string t_error;
}  // namespace attitude_host

struct atth_host {
  std::vector<attitude::FilterEntry> filters;
  std::vector<std::string> files;  // per filter
  std::vector<std::string> problems;
};

struct atth_filter {
  attitude::FilterInstance instance;
  bool initialized = false;  // initialize() succeeded and was not undone
  bool has_output = false;
  att_output last{};
  std::size_t pushed = 0;           // samples since atth_filter_init() (atth_filter_push's messages number them)
  std::vector<att_sample> samples;  // push_n block buffers
  std::vector<att_output> outputs;

  explicit atth_filter(attitude::FilterInstance &&i) : instance(std::move(i)) {}
};

namespace {

using namespace attitude_host;
namespace fs = std::filesystem;
using attitude::FilterEntry;
using attitude::FilterInstance;
using attitude::format_number;
using attitude::PluginLibrary;
using attitude::PluginRegistry;

// " (did you mean 'x'?)" for the closest of `names` to `s`, or "".
std::string did_you_mean(const std::string &s, const std::vector<std::string> &names) {
  const std::vector<std::string> similar = attitude::similar_names(s, names);
  return similar.empty() ? std::string() : " (did you mean '" + similar[0] + "'?)";
}

std::vector<std::string> split_path(const char *list) {
  std::vector<std::string> out;
  if (!list) return out;
  const std::string s(list);
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = s.find(':', b);
    std::string part = s.substr(b, e == std::string::npos ? std::string::npos : e - b);
    if (!part.empty()) out.push_back(std::move(part));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

// The folder of this shared library (dladdr on an object of its own), or "".
const char kAnchor = 0;
std::string own_folder() {
  Dl_info info{};
  if (dladdr(&kAnchor, &info) == 0 || !info.dli_fname || !*info.dli_fname) return {};
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(info.dli_fname), ec);
  if (ec) return {};
  return p.parent_path().string();
}

const std::string &default_plugin_dir() {
  static const std::string dir = [] {
    const std::string lib = own_folder();
    if (!lib.empty()) return (fs::path(lib) / ATTITUDE_HOST_PLUGIN_DIR_FROM_LIB).lexically_normal().string();
    return std::string(ATTITUDE_HOST_INSTALL_PLUGIN_DIR);
  }();
  return dir;
}

void add_library(atth_host &h, const std::shared_ptr<const PluginLibrary> &lib) {
  for (const att_filter_desc *d : lib->filters) {
    const auto dup = std::find_if(h.filters.begin(), h.filters.end(),
                                  [&](const FilterEntry &f) { return std::strcmp(f.desc->id, d->id) == 0; });
    if (dup != h.filters.end()) {
      h.problems.push_back(lib->path + ": filter '" + d->id + "' is already provided by " + dup->library->path +
                           " (this one is ignored)");
      continue;
    }
    h.filters.push_back({d, lib});
    h.files.push_back(lib->path);
  }
}

// Exact id, or the part after the last '.' when exactly one id ends that way (as the CLI resolves).
const FilterEntry *find_entry(const atth_host &h, const std::string &id) {
  for (const auto &f : h.filters)
    if (id == f.desc->id) return &f;
  const FilterEntry *hit = nullptr;
  for (const auto &f : h.filters) {
    const char *dot = std::strrchr(f.desc->id, '.');
    if (dot && id == dot + 1) {
      if (hit) return nullptr;  // ambiguous
      hit = &f;
    }
  }
  return hit;
}

std::string not_found_message(const atth_host &h, const std::string &id) {
  std::vector<std::string> ids;
  for (const auto &f : h.filters) ids.emplace_back(f.desc->id);
  std::string m =
      "no filter '" + id + "' among the " + std::to_string(h.filters.size()) + " loaded" + did_you_mean(id, ids);
  if (h.filters.empty())
    m += " (no plugin was found: check the folders, ATTITUDE_PLUGIN_PATH and " +
         (default_plugin_dir().empty() ? std::string("the install") : default_plugin_dir()) + ")";
  return m;
}

atth_filter &filter_of(atth_filter *f) {
  need(f, "filter");
  return *f;
}
const atth_filter &filter_of(const atth_filter *f) {
  need(f, "filter");
  return *f;
}

std::string who(const atth_filter &f) {
  return std::string(f.instance.desc().id);
}

const att_param_desc &param_of(const atth_filter &f, const char *key) {
  need(key, "key");
  if (const att_param_desc *p = f.instance.param(key)) return *p;
  std::vector<std::string> keys;
  const att_filter_desc &d = f.instance.desc();
  for (uint32_t i = 0; i < d.param_count; ++i) keys.emplace_back(d.params[i].key);
  fail(ATTH_E_NOT_FOUND, who(f) + ": no parameter '" + key + "'" + did_you_mean(key, keys));
}

// Names what is wrong in a message ("madgwick: t[3]" or "madgwick: flags"), built only on failure so
// that the per-sample path does not allocate.
struct Where {
  const atth_filter &f;
  long long index;  // -1: a single sample
  std::string operator()(const char *what) const {
    return std::string(f.instance.desc().id) + ": " + what + (index >= 0 ? "[" + std::to_string(index) + "]" : "");
  }
};

int64_t seconds_to_ns(double t, const Where &at) {
  if (!std::isfinite(t)) fail(ATT_E_INVALID_ARG, at("t") + " is not finite");
  const double ns = t * 1e9;
  if (!(std::fabs(ns) < 9.2e18))
    fail(ATT_E_INVALID_ARG, at("t") + " = " + format_number(t) + " s is outside the int64 ns range");
  return static_cast<int64_t>(std::llround(ns));
}

int64_t double_ns(double t, const Where &at) {
  if (!std::isfinite(t) || t != std::floor(t))
    fail(ATT_E_INVALID_ARG, at("t") + " = " + format_number(t) + " ns is not a finite integer");
  if (!(std::fabs(t) < 9.2e18)) fail(ATT_E_INVALID_ARG, at("t") + " is outside the int64 ns range");
  return static_cast<int64_t>(t);
}

constexpr uint32_t kSensorBits = ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG;
constexpr uint32_t kHeldBits = ATT_S_GYRO_HELD | ATT_S_ACCEL_HELD | ATT_S_MAG_HELD;
constexpr uint32_t kFlagBits = kSensorBits | ATT_S_QSF_KNOWN | ATT_S_QSF_ACC | ATT_S_QSF_MAG | kHeldBits;
static_assert((ATT_S_GYRO_HELD >> 8) == ATT_S_GYRO && (ATT_S_ACCEL_HELD >> 8) == ATT_S_ACCEL &&
                  (ATT_S_MAG_HELD >> 8) == ATT_S_MAG,
              "each held bit is its sensor's bit shifted by 8");

// The att_sample.valid word for the given vectors and flags (see atth_filter_push()).
uint32_t valid_bits(uint32_t flags, const double *g, const double *a, const double *m, const Where &where) {
  if (flags & ~kFlagBits) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "%s: unknown or unsupported flag bits 0x%x (allowed: ATT_S_GYRO, ATT_S_ACCEL, "
                  "ATT_S_MAG, ATT_S_QSF_*, ATT_S_*_HELD)",
                  where("flags").c_str(), flags & ~kFlagBits);
    fail(ATT_E_INVALID_ARG, buf);
  }
  const uint32_t present =
      (g ? uint32_t{ATT_S_GYRO} : 0u) | (a ? uint32_t{ATT_S_ACCEL} : 0u) | (m ? uint32_t{ATT_S_MAG} : 0u);
  uint32_t sensors = flags & kSensorBits;
  if (sensors == 0) sensors = present;
  if (sensors & ~present) {
    const uint32_t missing = sensors & ~present;
    fail(ATT_E_INVALID_ARG, where("flags") + " name " +
                                std::string((missing & ATT_S_GYRO)    ? "gyro"
                                            : (missing & ATT_S_ACCEL) ? "accel"
                                                                      : "mag") +
                                " but its vector is NULL");
  }
  // A held bit needs its sensor in the sample (ATT_S_GYRO_HELD is bit 8, ATT_S_GYRO bit 0, and so on).
  const uint32_t held_without = ((flags & kHeldBits) >> 8) & ~sensors;
  if (held_without) {
    const std::string name = (held_without & ATT_S_GYRO) ? "gyro" : (held_without & ATT_S_ACCEL) ? "accel" : "mag";
    fail(ATT_E_INVALID_ARG,
         where("flags") + " mark " + name + " held (ATT_S_*_HELD) but the sample has no " + name + " reading");
  }
  return (flags & ~kSensorBits) | sensors;
}

void fill_sample(att_sample &s, int64_t t_ns, uint32_t valid, const double *g, const double *a, const double *m) {
  std::memset(&s, 0, sizeof s);
  s.hdr.type = ATT_T_SAMPLE;
  s.hdr.size = sizeof s;
  s.t_ns = t_ns;
  s.valid = valid;
  if (g) s.gyro = {g[0], g[1], g[2]};
  if (a) s.accel = {a[0], a[1], a[2]};
  if (m) s.mag = {m[0], m[1], m[2]};
}

void need_initialized(const atth_filter &f) {
  if (!f.initialized)
    fail(ATT_E_BAD_STATE, who(f) + ": no atth_filter_init() yet (or the last one failed): initialise the filter first");
}

}  // namespace

extern "C" {

ATTH_API uint32_t atth_api_version(void) {
  return ATTH_API_VERSION;
}

ATTH_API const char *atth_version_string(void) {
  return ATTITUDE_HOST_VERSION_STRING;
}

ATTH_API const char *atth_result_name(atth_result r) {
  switch (r) {
    case ATTH_E_NOT_FOUND:
      return "ATTH_E_NOT_FOUND";
    case ATTH_E_LOAD:
      return "ATTH_E_LOAD";
    case ATTH_E_NO_ESTIMATE:
      return "ATTH_E_NO_ESTIMATE";
    default:
      return attitude::result_name(r);
  }
}

ATTH_API const char *atth_last_error(void) {
  return t_error.c_str();
}

ATTH_API const char *atth_default_plugin_dir(void) {
  try {
    return default_plugin_dir().c_str();
  } catch (...) {
    return "";
  }
}

ATTH_API atth_result atth_open(const char *folders, atth_host **out) {
  if (out) *out = nullptr;
  return guard("atth_open", [&] {
    need(out, "out");
    std::vector<std::string> dirs = split_path(folders);
    for (auto &d : split_path(std::getenv("ATTITUDE_PLUGIN_PATH"))) dirs.push_back(std::move(d));
    if (!default_plugin_dir().empty()) dirs.push_back(default_plugin_dir());
    PluginRegistry reg;
    reg.scan(dirs);  // first file providing an id wins; later duplicates are listed as problems
    auto h = std::make_unique<atth_host>();
    for (const auto &e : reg.filters()) {
      h->filters.push_back(e);
      h->files.push_back(e.library->path);
    }
    for (const auto &p : reg.problems()) h->problems.push_back(p.message);
    *out = h.release();
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_open_file(const char *path, atth_host **out) {
  if (out) *out = nullptr;
  return guard("atth_open_file", [&] {
    need(out, "out");
    need(path, "path");
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(ATTH_E_LOAD, std::string(path) + ": no such file");
    std::string problem;
    auto lib = PluginRegistry::load_file(path, problem);
    if (!lib) fail(ATTH_E_LOAD, problem);
    auto h = std::make_unique<atth_host>();
    add_library(*h, lib);
    *out = h.release();
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API void atth_close(atth_host *host) {
  delete host;
}

ATTH_API uint32_t atth_problem_count(const atth_host *host) {
  return guard_value<uint32_t>("atth_problem_count", 0u, [&] {
    need(host, "host");
    return static_cast<uint32_t>(host->problems.size());
  });
}

ATTH_API const char *atth_problem(const atth_host *host, uint32_t index) {
  return guard_value<const char *>("atth_problem", nullptr, [&]() -> const char * {
    need(host, "host");
    return index < host->problems.size() ? host->problems[index].c_str() : nullptr;
  });
}

ATTH_API uint32_t atth_filter_count(const atth_host *host) {
  return guard_value<uint32_t>("atth_filter_count", 0u, [&] {
    need(host, "host");
    return static_cast<uint32_t>(host->filters.size());
  });
}

ATTH_API const att_filter_desc *atth_filter_desc_at(const atth_host *host, uint32_t index) {
  return guard_value<const att_filter_desc *>("atth_filter_desc_at", nullptr, [&]() -> const att_filter_desc * {
    need(host, "host");
    return index < host->filters.size() ? host->filters[index].desc : nullptr;
  });
}

ATTH_API const char *atth_filter_file_at(const atth_host *host, uint32_t index) {
  return guard_value<const char *>("atth_filter_file_at", nullptr, [&]() -> const char * {
    need(host, "host");
    return index < host->files.size() ? host->files[index].c_str() : nullptr;
  });
}

ATTH_API const att_filter_desc *atth_find_filter(const atth_host *host, const char *filter_id) {
  return guard_value<const att_filter_desc *>("atth_find_filter", nullptr, [&] {
    need(host, "host");
    need(filter_id, "filter_id");
    const FilterEntry *e = find_entry(*host, filter_id);
    if (!e) fail(ATTH_E_NOT_FOUND, not_found_message(*host, filter_id));
    return e->desc;
  });
}

ATTH_API const att_param_desc *atth_find_param(const att_filter_desc *desc, const char *key) {
  return guard_value<const att_param_desc *>("atth_find_param", nullptr, [&]() -> const att_param_desc * {
    need(desc, "desc");
    need(key, "key");
    for (uint32_t i = 0; i < desc->param_count; ++i)
      if (std::strcmp(desc->params[i].key, key) == 0) return &desc->params[i];
    return nullptr;
  });
}

ATTH_API atth_result atth_filter_create(atth_host *host, const char *filter_id, uint32_t world_frame,
                                        double nominal_rate_hz, atth_filter **out) {
  if (out) *out = nullptr;
  return guard("atth_filter_create", [&] {
    need(host, "host");
    need(filter_id, "filter_id");
    need(out, "out");
    const FilterEntry *e = find_entry(*host, filter_id);
    if (!e) fail(ATTH_E_NOT_FOUND, not_found_message(*host, filter_id));
    auto f = std::make_unique<atth_filter>(FilterInstance(*e, world_frame, nominal_rate_hz));
    f->last = attitude::make_output();
    *out = f.release();
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API void atth_filter_destroy(atth_filter *filter) {
  try {
    delete filter;
  } catch (...) {
  }
}

ATTH_API const att_filter_desc *atth_filter_desc(const atth_filter *filter) {
  return guard_value<const att_filter_desc *>("atth_filter_desc", nullptr,
                                              [&] { return &filter_of(filter).instance.desc(); });
}

ATTH_API atth_result atth_filter_set(atth_filter *filter, const char *key, double value) {
  return guard("atth_filter_set", [&] {
    atth_filter &f = filter_of(filter);
    const att_param_desc &p = param_of(f, key);
    if (p.count != 1)
      fail(ATT_E_INVALID_ARG, who(f) + ": parameter '" + key + "' has " + std::to_string(p.count) +
                                  " values: use atth_filter_set_values()");
    f.instance.set_param(p, &value, 1);
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_set_values(atth_filter *filter, const char *key, const double *values,
                                            uint32_t count) {
  return guard("atth_filter_set_values", [&] {
    atth_filter &f = filter_of(filter);
    const att_param_desc &p = param_of(f, key);
    need(values, "values");
    f.instance.set_param(p, values, count);
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_set_text(atth_filter *filter, const char *key, const char *text) {
  return guard("atth_filter_set_text", [&] {
    atth_filter &f = filter_of(filter);
    const att_param_desc &p = param_of(f, key);
    need(text, "text");
    std::vector<double> v;
    const std::string why = attitude::param_values_from_text(p, text, v);
    if (!why.empty()) fail(ATT_E_OUT_OF_RANGE, who(f) + ": parameter '" + key + "': " + why);
    f.instance.set_param(p, v.data(), static_cast<uint32_t>(v.size()));
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_get(atth_filter *filter, const char *key, double *values, uint32_t capacity,
                                     uint32_t *count) {
  return guard("atth_filter_get", [&] {
    atth_filter &f = filter_of(filter);
    const att_param_desc &p = param_of(f, key);
    if (count) *count = p.count;
    need(values, "values");
    if (capacity < p.count)
      fail(ATT_E_INVALID_ARG, who(f) + ": parameter '" + key + "' has " + std::to_string(p.count) +
                                  " value(s), capacity is " + std::to_string(capacity));
    const std::vector<double> got = f.instance.get_param(key);
    std::copy(got.begin(), got.end(), values);
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API void atth_init_defaults(atth_init *init) {
  if (!init) return;
  std::memset(init, 0, sizeof *init);
  init->size = sizeof *init;
}

ATTH_API atth_result atth_filter_init(atth_filter *filter, const atth_init *init) {
  return guard("atth_filter_init", [&] {
    atth_filter &f = filter_of(filter);
    att_init_info ii = attitude::make_init_info();
    if (init) {
      if (init->size < sizeof(atth_init))
        fail(ATT_E_INVALID_ARG, who(f) + ": init->size is " + std::to_string(init->size) + ", expected " +
                                    std::to_string(sizeof(atth_init)) + " (call atth_init_defaults() first)");
      constexpr uint32_t known =
          ATT_I_ATTITUDE | ATT_I_GYRO_BIAS | ATT_I_COVARIANCE | ATT_I_MAG_REF | ATT_I_GRAVITY | ATT_I_TIME;
      if (init->valid & ~known) fail(ATT_E_INVALID_ARG, who(f) + ": init->valid has unknown bits");
      ii.valid = init->valid;
      ii.t_ns = init->t_ns;
      ii.q0 = {init->q0[0], init->q0[1], init->q0[2], init->q0[3]};
      ii.gyro_bias0 = {init->gyro_bias[0], init->gyro_bias[1], init->gyro_bias[2]};
      std::memcpy(ii.cov0, init->cov0, sizeof ii.cov0);
      ii.mag_ref = {init->mag_ref[0], init->mag_ref[1], init->mag_ref[2]};
      ii.gravity = init->gravity;
    }
    f.initialized = false;
    f.has_output = false;
    f.pushed = 0;
    f.last = attitude::make_output();
    f.instance.initialize(&ii);
    f.initialized = true;
    return static_cast<atth_result>(ATT_OK);
  });
}

namespace {

atth_result push_one(atth_filter &f, int64_t t_ns, const double *g, const double *a, const double *m, uint32_t flags) {
  need_initialized(f);
  att_sample s;
  fill_sample(s, t_ns, valid_bits(flags, g, a, m, Where{f, -1}), g, a, m);
  att_output out;
  const FilterInstance::RunStatus st = f.instance.run_block(&s, 1, &out, f.pushed, FilterInstance::Calls::kUpdate);
  if (!st.ok) fail(st.code, st.message);
  f.last = out;
  f.has_output = true;
  ++f.pushed;
  return st.code;
}

}  // namespace

ATTH_API atth_result atth_filter_push(atth_filter *filter, int64_t t_ns, const double *gyro, const double *accel,
                                      const double *mag, uint32_t flags) {
  return guard("atth_filter_push", [&] { return push_one(filter_of(filter), t_ns, gyro, accel, mag, flags); });
}

ATTH_API atth_result atth_filter_push_s(atth_filter *filter, double t_s, const double *gyro, const double *accel,
                                        const double *mag, uint32_t flags) {
  return guard("atth_filter_push_s", [&] {
    atth_filter &f = filter_of(filter);
    return push_one(f, seconds_to_ns(t_s, Where{f, -1}), gyro, accel, mag, flags);
  });
}

ATTH_API atth_result atth_filter_push_n(atth_filter *filter, uint32_t n, const double *t, uint32_t time_unit,
                                        const double *gyro, const double *accel, const double *mag,
                                        const uint32_t *flags, double *q_out, uint32_t *status_out,
                                        uint32_t *processed) {
  uint32_t done = 0;
  const atth_result result = guard("atth_filter_push_n", [&] {
    atth_filter &f = filter_of(filter);
    if (n == 0) return static_cast<atth_result>(ATT_OK);
    need(t, "t");
    if (time_unit != ATTH_TIME_S && time_unit != ATTH_TIME_NS)
      fail(ATT_E_INVALID_ARG,
           who(f) + ": time_unit " + std::to_string(time_unit) + " (ATTH_TIME_S = 0, ATTH_TIME_NS = 1)");
    need_initialized(f);
    constexpr uint32_t kBlock = 1024;
    f.samples.resize(std::min(n, kBlock));
    f.outputs.resize(std::min(n, kBlock));
    while (done < n) {
      // Fill one block; a bad sample ends it early, and its error is raised after the samples before it ran.
      const uint32_t want = std::min(kBlock, n - done);
      uint32_t filled = 0;
      Failure pending{ATT_OK, {}};
      for (; filled < want; ++filled) {
        const std::size_t i = static_cast<std::size_t>(done) + filled;
        try {
          const int64_t tn = time_unit == ATTH_TIME_S ? seconds_to_ns(t[i], Where{f, static_cast<long long>(i)})
                                                      : double_ns(t[i], Where{f, static_cast<long long>(i)});
          const double *g = gyro ? gyro + 3 * i : nullptr, *a = accel ? accel + 3 * i : nullptr,
                       *m = mag ? mag + 3 * i : nullptr;
          fill_sample(f.samples[filled], tn,
                      valid_bits(flags ? flags[i] : 0u, g, a, m, Where{f, static_cast<long long>(i)}), g, a, m);
        } catch (const Failure &e) {
          pending = e;
          break;
        }
      }
      const FilterInstance::RunStatus st = f.instance.run_block(f.samples.data(), filled, f.outputs.data(), done);
      for (std::size_t k = 0; k < st.processed; ++k) {
        const att_output &o = f.outputs[k];
        const std::size_t i = static_cast<std::size_t>(done) + k;
        if (q_out) {
          const bool has = (o.valid & ATT_O_ATTITUDE) != 0;
          const double nan = std::nan("");
          q_out[4 * i + 0] = has ? o.q.w : nan;
          q_out[4 * i + 1] = has ? o.q.x : nan;
          q_out[4 * i + 2] = has ? o.q.y : nan;
          q_out[4 * i + 3] = has ? o.q.z : nan;
        }
        if (status_out) status_out[i] = o.status;
        f.last = o;
        f.has_output = true;
      }
      done += static_cast<uint32_t>(st.processed);
      f.pushed += st.processed;
      if (!st.ok) fail(st.code, st.message);
      if (pending.code != ATT_OK) fail(pending.code, pending.message);
    }
    return static_cast<atth_result>(ATT_OK);
  });
  if (processed) *processed = done;
  return result;
}

ATTH_API atth_result atth_filter_attitude(const atth_filter *filter, double q[4]) {
  return guard("atth_filter_attitude", [&] {
    const atth_filter &f = filter_of(filter);
    need(q, "q");
    if (!f.has_output || !(f.last.valid & ATT_O_ATTITUDE))
      fail(ATTH_E_NO_ESTIMATE, who(f) + ": no attitude yet" +
                                   (f.has_output ? " (the filter is waiting for the data it initialises from)"
                                                 : " (no sample since atth_filter_init())"));
    q[0] = f.last.q.w;
    q[1] = f.last.q.x;
    q[2] = f.last.q.y;
    q[3] = f.last.q.z;
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_gyro_bias(const atth_filter *filter, double b[3]) {
  return guard("atth_filter_gyro_bias", [&] {
    const atth_filter &f = filter_of(filter);
    need(b, "b");
    if (!f.has_output || !(f.last.valid & ATT_O_GYRO_BIAS))
      fail(ATTH_E_NO_ESTIMATE,
           who(f) + ": no gyro bias in the last output" +
               ((f.instance.desc().capabilities & ATT_CAP_OUT_GYRO_BIAS) ? std::string()
                                                                         : " (the filter does not estimate it)"));
    b[0] = f.last.gyro_bias.x;
    b[1] = f.last.gyro_bias.y;
    b[2] = f.last.gyro_bias.z;
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_covariance(const atth_filter *filter, double cov[9]) {
  return guard("atth_filter_covariance", [&] {
    const atth_filter &f = filter_of(filter);
    need(cov, "cov");
    if (!f.has_output || !(f.last.valid & ATT_O_COVARIANCE))
      fail(ATTH_E_NO_ESTIMATE,
           who(f) + ": no covariance in the last output" +
               ((f.instance.desc().capabilities & ATT_CAP_OUT_COVARIANCE) ? std::string()
                                                                          : " (the filter does not output one)"));
    std::memcpy(cov, f.last.cov, sizeof f.last.cov);
    return static_cast<atth_result>(ATT_OK);
  });
}

ATTH_API atth_result atth_filter_status(const atth_filter *filter, uint32_t *status, int64_t *t_ns) {
  return guard("atth_filter_status", [&] {
    const atth_filter &f = filter_of(filter);
    if (!f.has_output) fail(ATTH_E_NO_ESTIMATE, who(f) + ": no sample since atth_filter_init()");
    if (status) *status = f.last.status;
    if (t_ns) *t_ns = f.last.t_ns;
    return static_cast<atth_result>(ATT_OK);
  });
}

}  // extern "C"
