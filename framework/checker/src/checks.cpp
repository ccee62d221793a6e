// The checks of `attitude check-plugin`, each run inside a child process (see plugin_check.cpp).
//
// A check throws Fail("why") or Skip("why"); returning normally is a pass, with a short summary of what
// was verified. Everything goes through the C ABI only (attitude/plugin.h): the plugin is dlopen'ed here,
// never through the framework's FilterInstance, so the checker judges the raw tables a plugin returns.
//
// Comparisons of two runs are bitwise (every byte of q, and of cov / gyro_bias when flagged, plus valid,
// status and t_ns) when the filter declares ATT_CAP_DETERMINISTIC, else within 1e-9 per component.
#include <dlfcn.h>

#include <algorithm>
#include <attitude/core/number_text.hpp>
#include <attitude/core/recording.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <limits>
#include <memory>
#include <set>

#include "plugin_check_internal.hpp"

namespace attitude::check_detail {
namespace {

struct Fail {
  std::string why;
};
struct Skip {
  std::string why;
};
[[noreturn]] void fail(const std::string &why) {
  throw Fail{why};
}

std::string quat_text(const att_quat &q) {
  char b[160];
  std::snprintf(b, sizeof b, "(%.17g, %.17g, %.17g, %.17g)", q.w, q.x, q.y, q.z);
  return b;
}
std::string code(att_result r) {
  // The ABI's names (duplicated from filter_instance.cpp's result_name to keep this file ABI-only).
  switch (r) {
    case ATT_OK:
      return "ATT_OK";
    case ATT_W_SAMPLE_IGNORED:
      return "ATT_W_SAMPLE_IGNORED";
    case ATT_E_INVALID_ARG:
      return "ATT_E_INVALID_ARG";
    case ATT_E_UNSUPPORTED:
      return "ATT_E_UNSUPPORTED";
    case ATT_E_BAD_STATE:
      return "ATT_E_BAD_STATE";
    case ATT_E_OUT_OF_RANGE:
      return "ATT_E_OUT_OF_RANGE";
    case ATT_E_NUMERIC:
      return "ATT_E_NUMERIC";
    case ATT_E_NO_MEMORY:
      return "ATT_E_NO_MEMORY";
    case ATT_E_INTERNAL:
      return "ATT_E_INTERNAL";
    case ATT_E_TIME:
      return "ATT_E_TIME";
    default:
      return std::to_string(r);
  }
}
std::string at(const att_sample &s, std::size_t i) {
  char b[80];
  std::snprintf(b, sizeof b, "sample %zu (t = %.9g s)", i, static_cast<double>(s.t_ns) * 1e-9);
  return b;
}

// --- Loading -------------------------------------------------------------------------------------------

void ATT_CALL quiet_log(void *, int32_t level, const char *msg) {
  if (level >= ATT_LOG_WARN) std::fprintf(stderr, "[plugin] %s\n", msg ? msg : "(null)");
}
const att_host_api kHost{sizeof(att_host_api), 0, nullptr, &quiet_log};

struct Library {
  void *handle = nullptr;
  att_negotiate_fn negotiate = nullptr;
  const att_library *lib = nullptr;
  uint32_t version = 0;
  std::string path;
};

Library open_library(const std::string &path) {
  Library L;
  L.path = path;
  L.handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!L.handle) {
    const char *e = dlerror();
    fail(std::string("dlopen: ") + (e ? e : "failed"));
  }
  void *sym = dlsym(L.handle, ATT_ENTRY_SYMBOL);
  if (!sym) fail("entry symbol '" ATT_ENTRY_SYMBOL "' not exported (not an attitude plugin)");
  std::memcpy(&L.negotiate, &sym, sizeof L.negotiate);
  return L;
}

att_result negotiate(const Library &L, uint32_t min_v, uint32_t max_v, const att_host_api *host,
                     att_negotiate_out &out) {
  att_negotiate_in in{};
  in.hdr.type = ATT_T_NEGOTIATE_IN;
  in.hdr.size = sizeof in;
  in.min_version = min_v;
  in.max_version = max_v;
  in.host = host;
  in.plugin_path = L.path.c_str();
  std::memset(&out, 0, sizeof out);
  out.hdr.type = ATT_T_NEGOTIATE_OUT;
  out.hdr.size = sizeof out;
  return L.negotiate(&in, &out);
}

// Loaded and negotiated at [kMinInterfaceVersion, ATT_INTERFACE_VERSION], library table validated.
Library load_negotiated(const std::string &path) {
  Library L = open_library(path);
  att_negotiate_out out;
  const att_result r = negotiate(L, kMinInterfaceVersion, ATT_INTERFACE_VERSION, &kHost, out);
  if (r != ATT_OK)
    fail("negotiate([" + std::to_string(kMinInterfaceVersion) + ", " + std::to_string(ATT_INTERFACE_VERSION) +
         "]) returned " + code(r));
  const std::string why = validate_library(out.library, out.version);
  if (!why.empty()) fail(why);
  L.lib = out.library;
  L.version = out.version;
  return L;
}

const att_filter_desc *find_desc(const Library &L, const std::string &id) {
  for (uint32_t i = 0; i < L.lib->filter_count; ++i) {
    const att_filter_desc *d = L.lib->get_filter(i);
    if (d && id == d->id) return d;
  }
  fail("the library has no filter '" + id + "'");
}

// --- Instances -------------------------------------------------------------------------------------------

att_create_info create_info(uint32_t frame) {
  att_create_info ci;
  std::memset(&ci, 0, sizeof ci);
  ci.hdr.type = ATT_T_CREATE_INFO;
  ci.hdr.size = sizeof ci;
  ci.world_frame = frame;
  ci.nominal_rate_hz = 100.0;
  return ci;
}

att_output blank_output() {
  att_output o;
  std::memset(&o, 0, sizeof o);
  o.hdr.type = ATT_T_OUTPUT;
  o.hdr.size = sizeof o;
  return o;
}

att_init_info blank_init() {
  att_init_info i;
  std::memset(&i, 0, sizeof i);
  i.hdr.type = ATT_T_INIT_INFO;
  i.hdr.size = sizeof i;
  return i;
}

std::string safe_text(const char *s) {
  return s ? std::string(s, strnlen(s, 1024)) : std::string("(NULL)");
}

// The v1 slots an instance table must hold (update_batch and get_extension may be absent).
std::string table_problem(const att_filter *f, const att_filter_desc *d) {
  if (f->size < offsetof(att_filter, update_batch))
    return "att_filter.size " + std::to_string(f->size) + " is below the v1 mandatory slots";
  if (!f->destroy || !f->set_param || !f->get_param || !f->initialize || !f->update || !f->last_error)
    return "att_filter: a mandatory slot (destroy, set_param, get_param, initialize, update, last_error) is NULL";
  if (!f->desc || !f->desc->id || std::strcmp(f->desc->id, d->id) != 0)
    return "att_filter.desc is not the descriptor the instance was created from";
  return {};
}

class Instance {
 public:
  Instance(const Library &L, const att_filter_desc *d, uint32_t frame = ATT_FRAME_ENU) : d_(d) {
    const att_create_info ci = create_info(frame);
    char err[512] = "";
    const att_result r = L.lib->create(d->id, &ci, &f_, err, sizeof err);
    err[sizeof err - 1] = '\0';
    if (r != ATT_OK || !f_) {
      f_ = nullptr;
      fail(std::string("create('") + d->id + "') returned " + code(r) +
           (err[0] ? ": " + std::string(err) : std::string()));
    }
    const std::string why = table_problem(f_, d);
    if (!why.empty()) fail(why);
  }
  ~Instance() {
    if (f_) f_->destroy(f_);
  }
  Instance(const Instance &) = delete;
  Instance &operator=(const Instance &) = delete;

  att_filter *raw() const { return f_; }
  const att_filter_desc &desc() const { return *d_; }
  std::string error() const { return safe_text(f_->last_error(f_)); }
  bool has_batch() const { return f_->size >= offsetof(att_filter, update_batch) + sizeof(void *) && f_->update_batch; }
  const att_ext_state *state_ext() const {
    if (f_->size < offsetof(att_filter, get_extension) + sizeof(void *) || !f_->get_extension) return nullptr;
    return static_cast<const att_ext_state *>(f_->get_extension(f_, ATT_EXT_STATE));
  }

  att_result set(uint32_t id, const std::vector<double> &v) {
    return f_->set_param(f_, id, v.data(), static_cast<uint32_t>(v.size()));
  }
  std::vector<double> get(const att_param_desc &p) {
    std::vector<double> v(p.count, std::numeric_limits<double>::quiet_NaN());
    const att_result r = f_->get_param(f_, p.id, v.data(), p.count);
    if (r != ATT_OK) fail(std::string("get_param('") + p.key + "') returned " + code(r) + ": " + error());
    return v;
  }
  void init(const att_init_info *in = nullptr) {
    const att_init_info none = blank_init();
    const att_result r = f_->initialize(f_, in ? in : &none);
    if (r != ATT_OK) fail("initialize returned " + code(r) + ": " + error());
  }
  att_result update(const att_sample &s, att_output &o) { return f_->update(f_, &s, &o); }

 private:
  const att_filter_desc *d_;
  att_filter *f_ = nullptr;
};

// --- Data ------------------------------------------------------------------------------------------------

// A synthetic recording with every sensor, plus the true attitude as the "device attitude" and QSF flags
// (known; quasi-static in the static segments), so filters of every kind have what they use.
Recording make_recording(uint64_t seed, const Quat &q0) {
  SyntheticSpec spec;
  spec.rate_hz = 100.0;
  spec.q0 = q0;
  spec.segments = {{2.0, Vec3::Zero()},
                   {3.0, Vec3(0.4, -0.3, 0.6)},
                   {1.5, Vec3::Zero()},
                   {3.0, Vec3(-0.5, 0.6, -0.2)},
                   {1.5, Vec3::Zero()}};
  spec.gyro_noise = 0.003;
  spec.accel_noise = 0.03;
  spec.mag_noise = 0.3;
  spec.gyro_bias = Vec3(0.004, -0.003, 0.002);
  spec.seed = seed;
  Recording r = synthesize(spec);
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    att_sample &s = r.samples[i];
    s.device_q = to_att(r.truth[i]);
    s.valid |= ATT_S_DEVICE_ATTITUDE | ATT_S_QSF_KNOWN;
    const bool still = i > 0 && r.truth[i].angularDistance(r.truth[i - 1]) < 1e-12;
    if (still) s.valid |= ATT_S_QSF_ACC | ATT_S_QSF_MAG;
  }
  return r;
}

const Recording &data() {
  static const Recording r = make_recording(7, Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized())));
  return r;
}
const Recording &other_data() {
  static const Recording r = make_recording(11, Quat(Eigen::AngleAxisd(2.1, Vec3(-0.6, 0.2, 0.4).normalized())));
  return r;
}

// --- Runs and their comparison ---------------------------------------------------------------------------

struct Run {
  std::vector<att_output> out;
  std::vector<att_result> rc;
};

Run run_updates(Instance &f, const std::vector<att_sample> &s, std::size_t begin = 0, std::size_t end = SIZE_MAX) {
  end = std::min(end, s.size());
  Run r;
  r.out.assign(end > begin ? end - begin : 0, blank_output());
  r.rc.assign(r.out.size(), ATT_OK);
  for (std::size_t i = begin; i < end; ++i) r.rc[i - begin] = f.update(s[i], r.out[i - begin]);
  return r;
}

bool same_bits(const void *a, const void *b, std::size_t n) {
  return std::memcmp(a, b, n) == 0;
}
bool close(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(a));
}

// "" if outputs a and b agree (see the file comment), else the first difference.
std::string differ(const att_output &a, const att_output &b, bool bitwise) {
  if (a.valid != b.valid) return "valid bits " + std::to_string(a.valid) + " vs " + std::to_string(b.valid);
  if (a.status != b.status) return "status " + std::to_string(a.status) + " vs " + std::to_string(b.status);
  if (a.t_ns != b.t_ns) return "t_ns " + std::to_string(a.t_ns) + " vs " + std::to_string(b.t_ns);
  if (a.valid & ATT_O_ATTITUDE) {
    const bool eq = bitwise ? same_bits(&a.q, &b.q, sizeof a.q)
                            : close(a.q.w, b.q.w) && close(a.q.x, b.q.x) && close(a.q.y, b.q.y) && close(a.q.z, b.q.z);
    if (!eq) return "q " + quat_text(a.q) + " vs " + quat_text(b.q);
  }
  if (a.valid & ATT_O_COVARIANCE) {
    bool eq = bitwise ? same_bits(a.cov, b.cov, sizeof a.cov) : true;
    for (int k = 0; !bitwise && k < 9; ++k) eq = eq && close(a.cov[k], b.cov[k]);
    if (!eq) return "covariance differs";
  }
  if (a.valid & ATT_O_GYRO_BIAS) {
    const bool eq = bitwise ? same_bits(&a.gyro_bias, &b.gyro_bias, sizeof a.gyro_bias)
                            : close(a.gyro_bias.x, b.gyro_bias.x) && close(a.gyro_bias.y, b.gyro_bias.y) &&
                                  close(a.gyro_bias.z, b.gyro_bias.z);
    if (!eq) return "gyro bias differs";
  }
  return {};
}

// Fails if two runs over samples[offset..] differ; `what` names the comparison.
void require_same(const Run &a, const Run &b, const std::vector<att_sample> &s, std::size_t offset, bool bitwise,
                  const std::string &what) {
  if (a.out.size() != b.out.size()) fail(what + ": run lengths differ");
  for (std::size_t i = 0; i < a.out.size(); ++i) {
    if (a.rc[i] != b.rc[i])
      fail(what + ": " + at(s[offset + i], offset + i) + ": returned " + code(a.rc[i]) + " vs " + code(b.rc[i]));
    const std::string d = differ(a.out[i], b.out[i], bitwise);
    if (!d.empty())
      fail(what + ": " + at(s[offset + i], offset + i) + ": " + d +
           (bitwise ? " (bitwise comparison: ATT_CAP_DETERMINISTIC)" : ""));
  }
}

bool unit_finite(const att_quat &q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return std::isfinite(n) && std::fabs(n - 1.0) <= 1e-6;
}

// "" if an output returned with code rc >= 0 keeps the ABI's promises, else what is wrong.
std::string output_problem(const att_output &o, const att_sample &s, uint64_t caps) {
  uint32_t allowed = ATT_O_ATTITUDE;
  if (caps & ATT_CAP_OUT_COVARIANCE) allowed |= ATT_O_COVARIANCE;
  if (caps & ATT_CAP_OUT_GYRO_BIAS) allowed |= ATT_O_GYRO_BIAS;
  if (o.valid & ~allowed)
    return "output valid bits 0x" +
           [&] {
             char b[16];
             std::snprintf(b, sizeof b, "%x", o.valid);
             return std::string(b);
           }() +
           " include fields the capabilities do not promise (ATT_O_COVARIANCE needs ATT_CAP_OUT_COVARIANCE, "
           "ATT_O_GYRO_BIAS needs ATT_CAP_OUT_GYRO_BIAS)";
  if (o.t_ns != s.t_ns)
    return "output t_ns " + std::to_string(o.t_ns) + " is not the sample's " + std::to_string(s.t_ns);
  if ((o.valid & ATT_O_ATTITUDE) && !unit_finite(o.q)) return "attitude " + quat_text(o.q) + " is not finite and unit";
  if (o.valid & ATT_O_COVARIANCE) {
    for (int k = 0; k < 9; ++k)
      if (!std::isfinite(o.cov[k])) return "covariance element " + std::to_string(k) + " is " + format_number(o.cov[k]);
    for (int r = 0; r < 3; ++r) {
      if (o.cov[4 * r] < 0) return "covariance diagonal " + format_number(o.cov[4 * r]) + " is negative";
      for (int c = r + 1; c < 3; ++c) {
        const double a = o.cov[3 * r + c], b = o.cov[3 * c + r];
        if (std::fabs(a - b) > 1e-9 * std::max({1e-300, std::fabs(a), std::fabs(b), o.cov[0], o.cov[4], o.cov[8]}))
          return "covariance is not symmetric (" + format_number(a) + " vs " + format_number(b) + ")";
      }
    }
  }
  if ((o.valid & ATT_O_GYRO_BIAS) &&
      !(std::isfinite(o.gyro_bias.x) && std::isfinite(o.gyro_bias.y) && std::isfinite(o.gyro_bias.z)))
    return "gyro bias is not finite";
  return {};
}

bool deterministic(const att_filter_desc &d) {
  return (d.capabilities & ATT_CAP_DETERMINISTIC) != 0;
}

// --- Library checks --------------------------------------------------------------------------------------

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
  constexpr uint64_t kKnownCaps = (uint64_t{1} << 10) - 1;  // ATT_CAP(0) .. ATT_CAP(9) in interface version 1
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

// --- Filter checks ---------------------------------------------------------------------------------------

struct Ctx {
  Library L;
  const att_filter_desc *d;
};

std::string check_create(Ctx &c) {
  const att_filter_desc *d = c.d;
  { Instance a(c.L, d); }
  // NULL info (ENU, unknown rate).
  {
    att_filter *f = nullptr;
    char err[256] = "";
    const att_result r = c.L.lib->create(d->id, nullptr, &f, err, sizeof err);
    if (r != ATT_OK || !f)
      fail("create with info NULL returned " + code(r) + ": " + std::string(err, strnlen(err, sizeof err)));
    const std::string why = table_problem(f, d);
    if (!why.empty()) fail(why);
    const char *e = f->last_error(f);
    if (!e) fail("last_error() of a fresh instance returned NULL (must be \"\")");
    f->destroy(f);
  }
  // Unknown id, unknown world frame, NED without the capability.
  auto refused = [&](const std::string &id, uint32_t frame, const std::string &what) {
    const att_create_info ci = create_info(frame);
    att_filter *f = reinterpret_cast<att_filter *>(&c);  // not NULL: the plugin must set it to NULL
    char err[256];
    std::memset(err, 'x', sizeof err);
    const att_result r = c.L.lib->create(id.c_str(), &ci, &f, err, sizeof err);
    if (r == ATT_OK) {
      if (f && f != reinterpret_cast<att_filter *>(&c)) f->destroy(f);
      fail("create(" + what + ") succeeded, expected ATT_E_UNSUPPORTED");
    }
    if (r != ATT_E_UNSUPPORTED) fail("create(" + what + ") returned " + code(r) + ", expected ATT_E_UNSUPPORTED");
    if (f != nullptr) fail("create(" + what + ") failed but did not set *out to NULL");
    if (!std::memchr(err, '\0', sizeof err))
      fail("create(" + what + ") failed without a NUL-terminated message in the error buffer");
    if (err[0] == '\0') fail("create(" + what + ") failed with an empty message");
  };
  refused(std::string(d->id) + "x1", ATT_FRAME_ENU, std::string("'") + d->id + "x1'");
  refused(d->id, 7, "world_frame 7");
  std::string ned = "NED refused (no ATT_CAP_FRAME_NED)";
  if (d->capabilities & ATT_CAP_FRAME_NED) {
    Instance n(c.L, d, ATT_FRAME_NED);
    ned = "NED accepted";
  } else {
    refused(d->id, ATT_FRAME_NED, "world_frame NED without ATT_CAP_FRAME_NED");
  }
  // Several live instances, destroyed out of order.
  {
    auto a = std::make_unique<Instance>(c.L, d);
    auto b = std::make_unique<Instance>(c.L, d);
    auto e = std::make_unique<Instance>(c.L, d);
    b.reset();
    a.reset();
    e.reset();
  }
  return "instance table complete (info given and NULL); '" + std::string(d->id) +
         "x1' and world frame 7 refused with ATT_E_UNSUPPORTED; " + ned;
}

// The values every parameter must accept: min, max, default, and for enums every label.
std::vector<double> legal_values(const att_param_desc &p) {
  std::vector<double> v{p.min_value, p.max_value, p.default_value[0]};
  if (p.type == ATT_PARAM_ENUM)
    for (double k = p.min_value; k <= p.max_value; k += 1.0) v.push_back(k);
  return v;
}
std::vector<double> defaults(const att_param_desc &p) {
  return std::vector<double>(p.default_value, p.default_value + p.count);
}
bool same_values(const std::vector<double> &a, const std::vector<double> &b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) { return x == y; });
}
std::string values_text(const std::vector<double> &v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_number(x);
  return v.size() == 1 ? s : "[" + s + "]";
}

std::string check_parameters(Ctx &c) {
  Instance f(c.L, c.d);
  std::size_t sets = 0;
  std::set<uint32_t> ids;
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    ids.insert(p.id);
    const std::vector<double> def = defaults(p);
    if (!same_values(f.get(p), def))
      fail(std::string("'") + p.key + "': a new instance reads " + values_text(f.get(p)) + ", not its default " +
           values_text(def));
    if (p.flags & ATT_PF_READONLY) {
      const att_result r = f.set(p.id, def);
      if (r >= 0) fail(std::string("'") + p.key + "' is read-only but set_param returned " + code(r));
      continue;
    }
    for (double v : legal_values(p)) {
      const std::vector<double> vals(p.count, v);
      const att_result r = f.set(p.id, vals);
      if (r != ATT_OK)
        fail(std::string("'") + p.key + "' = " + values_text(vals) + " (inside [min, max]) refused: " + code(r) + ": " +
             f.error());
      const std::vector<double> got = f.get(p);
      if (!same_values(got, vals))
        fail(std::string("'") + p.key + "': set " + values_text(vals) + ", get returned " + values_text(got));
      ++sets;
    }
    if (f.set(p.id, def) != ATT_OK) fail(std::string("'") + p.key + "': its default was refused: " + f.error());
    // Wrong count.
    std::vector<double> more(p.count + 1, def[0]);
    const att_result r = f.set(p.id, more);
    if (r != ATT_E_INVALID_ARG)
      fail(std::string("'") + p.key + "': set_param with count " + std::to_string(p.count + 1) + " returned " +
           code(r) + ", expected ATT_E_INVALID_ARG");
  }
  uint32_t unknown = 0;
  while (ids.count(unknown)) ++unknown;
  unknown += 1000;
  while (ids.count(unknown)) ++unknown;
  double v = 0;
  att_result r = f.raw()->set_param(f.raw(), unknown, &v, 1);
  if (r != ATT_E_UNSUPPORTED)
    fail("set_param of unknown id " + std::to_string(unknown) + " returned " + code(r) +
         ", expected ATT_E_UNSUPPORTED");
  if (f.error().empty()) fail("set_param of an unknown id failed with an empty last_error()");
  r = f.raw()->get_param(f.raw(), unknown, &v, 1);
  if (r != ATT_E_UNSUPPORTED)
    fail("get_param of unknown id " + std::to_string(unknown) + " returned " + code(r) +
         ", expected ATT_E_UNSUPPORTED");
  return std::to_string(c.d->param_count) + " parameter(s), " + std::to_string(sets) +
         " in-range values set and read back exactly; unknown id and wrong count refused";
}

std::string check_parameter_ranges(Ctx &c) {
  Instance f(c.L, c.d);
  std::size_t tried = 0;
  const double inf = std::numeric_limits<double>::infinity();
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if (p.flags & ATT_PF_READONLY) continue;
    std::vector<double> bad{std::nextafter(p.min_value, -inf),
                            std::nextafter(p.max_value, inf),
                            p.min_value - 1.0,
                            p.max_value + 1.0,
                            std::numeric_limits<double>::quiet_NaN(),
                            inf,
                            -inf};
    if (p.type != ATT_PARAM_F64 && p.min_value + 0.5 <= p.max_value) bad.push_back(p.min_value + 0.5);
    const std::vector<double> def = defaults(p);
    for (double b : bad) {
      if (b >= p.min_value && b <= p.max_value && (p.type == ATT_PARAM_F64 || b == std::floor(b))) continue;
      std::vector<double> vals = def;
      vals.back() = b;
      const att_result r = f.set(p.id, vals);
      if (r != ATT_E_OUT_OF_RANGE)
        fail(std::string("'") + p.key + "' = " + values_text(vals) + " (range [" + format_number(p.min_value) + ", " +
             format_number(p.max_value) + "], " + param_type_name(p.type) + ") returned " + code(r) +
             ", expected ATT_E_OUT_OF_RANGE");
      if (f.error().empty()) fail(std::string("'") + p.key + "': refused with an empty last_error()");
      const std::vector<double> got = f.get(p);
      if (!same_values(got, def))
        fail(std::string("'") + p.key + "': a refused value changed it to " + values_text(got));
      ++tried;
    }
  }
  return std::to_string(tried) + " out-of-range or ill-typed values refused with ATT_E_OUT_OF_RANGE, values unchanged";
}

std::string check_runtime_parameters(Ctx &c) {
  Instance f(c.L, c.d);
  f.init();
  const auto &s = data().samples;
  run_updates(f, s, 0, 10);
  std::size_t runtime = 0, fixed = 0;
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if (p.flags & ATT_PF_READONLY) continue;
    const std::vector<double> def = defaults(p);
    if (p.flags & ATT_PF_RUNTIME) {
      const std::vector<double> mx(p.count, p.max_value);
      for (const auto &v : {mx, def}) {
        const att_result r = f.set(p.id, v);
        if (r != ATT_OK)
          fail(std::string("runtime parameter '") + p.key + "' = " + values_text(v) +
               " refused after initialize(): " + code(r) + ": " + f.error());
        if (!same_values(f.get(p), v))
          fail(std::string("runtime parameter '") + p.key + "': set after initialize() but get returned " +
               values_text(f.get(p)));
      }
      ++runtime;
    } else {
      std::vector<double> other(p.count, def[0] == p.max_value ? p.min_value : p.max_value);
      for (const auto &v : {def, other}) {
        const att_result r = f.set(p.id, v);
        if (r != ATT_E_BAD_STATE)
          fail(std::string("parameter '") + p.key + "' (no ATT_PF_RUNTIME) = " + values_text(v) +
               " after initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
        if (!same_values(f.get(p), def))
          fail(std::string("parameter '") + p.key + "' changed after initialize() although refused");
      }
      ++fixed;
    }
  }
  // Still refused after another initialize().
  f.init();
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if ((p.flags & (ATT_PF_READONLY | ATT_PF_RUNTIME)) == 0 && f.set(p.id, defaults(p)) != ATT_E_BAD_STATE)
      fail(std::string("parameter '") + p.key + "' (no ATT_PF_RUNTIME) accepted after a second initialize()");
  }
  return std::to_string(fixed) + " construction-time parameter(s) refused with ATT_E_BAD_STATE, " +
         std::to_string(runtime) + " runtime parameter(s) accepted, after initialize()";
}

std::string check_update_before_initialize(Ctx &c) {
  Instance f(c.L, c.d);
  const auto &s = data().samples;
  att_output o = blank_output();
  att_result r = f.update(s[0], o);
  if (r != ATT_E_BAD_STATE) fail("update() before initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
  if (f.error().empty()) fail("update() before initialize() failed with an empty last_error()");
  std::string batch = "no update_batch";
  if (f.has_batch()) {
    std::vector<att_output> outs(4, blank_output());
    uint32_t done = 77;
    r = f.raw()->update_batch(f.raw(), s.data(), 4, sizeof(att_sample), outs.data(), sizeof(att_output), &done);
    if (r != ATT_E_BAD_STATE)
      fail("update_batch() before initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
    if (done != 0) fail("update_batch() before initialize() reported " + std::to_string(done) + " samples processed");
    batch = "update_batch too";
  }
  // And it works once initialized.
  f.init();
  r = f.update(s[0], o);
  if (r < 0) fail("update() after initialize() returned " + code(r) + ": " + f.error());
  return "update() refused with ATT_E_BAD_STATE (" + batch + "), accepted after initialize()";
}

std::string check_time_order(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  const std::size_t n = 300;
  Instance ref(c.L, c.d);
  ref.init();
  const Run want = run_updates(ref, s, 0, n);

  Instance f(c.L, c.d);
  f.init();
  Run got = run_updates(f, s, 0, 2);
  const int64_t t1 = s[1].t_ns, t0 = s[0].t_ns;
  for (int64_t t : {t1, t1 - 1, t0, t0 - 1000000000}) {
    att_sample bad = s[2];
    bad.t_ns = t;
    att_output o = blank_output();
    const att_result r = f.update(bad, o);
    if (r != ATT_E_TIME)
      fail("a sample at t_ns = " + std::to_string(t) + " after one at " + std::to_string(t1) + " returned " + code(r) +
           ", expected ATT_E_TIME");
    if (f.error().empty()) fail("ATT_E_TIME with an empty last_error()");
  }
  const Run rest = run_updates(f, s, 2, n);
  got.out.insert(got.out.end(), rest.out.begin(), rest.out.end());
  got.rc.insert(got.rc.end(), rest.rc.begin(), rest.rc.end());
  require_same(got, want, s, 0, bits,
               "after refused samples, the run differs from one without them (the state changed)");
  return "equal, earlier and much earlier t_ns refused with ATT_E_TIME; state unchanged (continuation identical)";
}

std::string check_reinitialize(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  Instance f(c.L, c.d);
  f.init();
  const Run first = run_updates(f, s);
  f.init();
  const Run second = run_updates(f, s);
  require_same(second, first, s, 0, bits, "initialize -> run -> initialize -> run: the second run differs");
  // Reset mid-run.
  f.init();
  run_updates(f, s, 0, s.size() / 2);
  f.init();
  const Run third = run_updates(f, s);
  require_same(third, first, s, 0, bits, "initialize -> half a run -> initialize -> run: differs from a fresh run");
  // From a given attitude and time.
  att_init_info in = blank_init();
  in.valid = ATT_I_ATTITUDE | ATT_I_TIME;
  in.q0 = to_att(data().truth[0]);
  in.t_ns = s[0].t_ns - 10000000;
  f.init(&in);
  const Run a = run_updates(f, s);
  f.init(&in);
  const Run b = run_updates(f, s);
  require_same(b, a, s, 0, bits, "runs initialised with the same attitude and time differ");
  return "repeated runs, a reset mid-run and runs from an initial attitude are " +
         std::string(bits ? "bitwise identical" : "identical within 1e-9");
}

// Hostile sample kinds: each alters one normal sample.
struct Hostile {
  const char *name;
  void (*apply)(att_sample &s);
};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const Hostile kHostile[] = {
    {"gyro.x NaN", [](att_sample &s) { s.gyro.x = kNaN; }},
    {"gyro +Inf",
     [](att_sample &s) {
       s.gyro = {kInf, kInf, kInf};
     }},
    {"gyro 1e300",
     [](att_sample &s) {
       s.gyro = {1e300, -1e300, 1e300};
     }},
    {"gyro 1e150",
     [](att_sample &s) {
       s.gyro = {-1e150, 1e150, 1e150};
     }},
    {"gyro 1e6 rad/s",
     [](att_sample &s) {
       s.gyro = {0.0, 0.0, 1e6};
     }},
    {"gyro subnormal",
     [](att_sample &s) {
       s.gyro = {4.9e-324, -4.9e-324, 1e-310};
     }},
    {"accel.y NaN", [](att_sample &s) { s.accel.y = kNaN; }},
    {"accel -Inf",
     [](att_sample &s) {
       s.accel = {-kInf, -kInf, -kInf};
     }},
    {"accel zero",
     [](att_sample &s) {
       s.accel = {0.0, 0.0, 0.0};
     }},
    {"accel 1e300",
     [](att_sample &s) {
       s.accel = {1e300, 1e300, -1e300};
     }},
    {"accel 1e150",
     [](att_sample &s) {
       s.accel = {1e150, -1e150, 1e150};
     }},
    {"accel 1e-300",
     [](att_sample &s) {
       s.accel = {1e-300, 0.0, 1e-300};
     }},
    {"accel subnormal",
     [](att_sample &s) {
       s.accel = {0.0, 0.0, 4.9e-324};
     }},
    {"mag.z NaN", [](att_sample &s) { s.mag.z = kNaN; }},
    {"mag +Inf",
     [](att_sample &s) {
       s.mag = {kInf, 0.0, 0.0};
     }},
    {"mag zero",
     [](att_sample &s) {
       s.mag = {0.0, 0.0, 0.0};
     }},
    {"mag 1e300",
     [](att_sample &s) {
       s.mag = {-1e300, 1e300, 1e300};
     }},
    {"mag 1e-300",
     [](att_sample &s) {
       s.mag = {0.0, 1e-300, 0.0};
     }},
    {"mag parallel to accel",
     [](att_sample &s) {
       s.mag = {s.accel.x * 5.0, s.accel.y * 5.0, s.accel.z * 5.0};
     }},
    {"all sensors NaN",
     [](att_sample &s) {
       s.gyro = s.accel = s.mag = {kNaN, kNaN, kNaN};
     }},
    {"all sensors zero",
     [](att_sample &s) {
       s.gyro = s.accel = s.mag = {0.0, 0.0, 0.0};
     }},
    {"nothing flagged, NaN fields",
     [](att_sample &s) {
       s.valid = 0;
       s.gyro = s.accel = s.mag = {kNaN, kNaN, kNaN};
       s.device_q = {kNaN, kNaN, kNaN, kNaN};
     }},
    {"gyro only, NaN in unflagged fields",
     [](att_sample &s) {
       s.valid = ATT_S_GYRO;
       s.accel = s.mag = {kNaN, kNaN, kNaN};
       s.device_q = {kNaN, 0.0, 0.0, 0.0};
     }},
    {"device attitude NaN",
     [](att_sample &s) {
       s.device_q = {kNaN, kNaN, kNaN, kNaN};
     }},
    {"device attitude zero",
     [](att_sample &s) {
       s.device_q = {0.0, 0.0, 0.0, 0.0};
     }},
    {"device attitude not unit",
     [](att_sample &s) {
       s.device_q = {2.0, 0.0, 0.0, 0.0};
     }},
    {"device attitude 1e300",
     [](att_sample &s) {
       s.device_q = {1e300, 1e300, 0.0, 0.0};
     }},
    {"QSF flags on a NaN sample",
     [](att_sample &s) {
       s.valid |= ATT_S_QSF_KNOWN | ATT_S_QSF_ACC | ATT_S_QSF_MAG;
       s.accel = s.mag = {kNaN, kNaN, kNaN};
     }},
    {"time step 1e6 s", [](att_sample &s) { s.t_ns += 1000000000000000LL; }},
    {"time step 1 ns", [](att_sample &) {}},  // handled by the caller (placed 1 ns after the previous sample)
};

std::string check_hostile_inputs(Ctx &c) {
  const auto &base = data().samples;
  const uint64_t caps = c.d->capabilities;
  // The reference: does the filter give an attitude after k normal samples? (fresh run)
  Instance ref(c.L, c.d);
  ref.init();
  const Run want = run_updates(ref, base);
  std::size_t calls = 0, errors = 0;
  auto judge = [&](Instance &f, const att_sample &smp, const std::string &where) {
    att_output o = blank_output();
    const att_result r = f.update(smp, o);
    ++calls;
    if (r < 0) {
      ++errors;
      return r;
    }
    const std::string why = output_problem(o, smp, caps);
    if (!why.empty()) fail(where + ": returned " + code(r) + " with " + why);
    return r;
  };
  for (const Hostile &h : kHostile) {
    const bool one_ns = std::strcmp(h.name, "time step 1 ns") == 0;
    for (int phase = 0; phase < 2; ++phase) {
      // phase 0: the hostile sample comes first after initialize(); phase 1: after 200 normal samples.
      const std::size_t k = phase == 0 ? 0 : 200;
      Instance f(c.L, c.d);
      f.init();
      for (std::size_t i = 0; i < k; ++i) {
        att_output o = blank_output();
        f.update(base[i], o);
      }
      att_sample bad = base[k];
      h.apply(bad);
      if (one_ns) bad.t_ns = (k == 0 ? base[0].t_ns : base[k - 1].t_ns + 1);
      const std::string where = std::string(h.name) + (phase == 0 ? " as the first sample" : " mid-run");
      note(("update() with " + where).c_str());
      judge(f, bad, where);
      note(("normal samples after " + where).c_str());
      // Then normal data again, shifted after the hostile sample's time when it jumped.
      const int64_t shift = bad.t_ns - base[k].t_ns > 0 ? bad.t_ns - base[k].t_ns : 0;
      const std::size_t after = 60;
      for (std::size_t i = k + 1; i <= k + after; ++i) {
        att_sample s = base[i];
        s.t_ns += shift;
        const att_result r =
            judge(f, s, std::string(h.name) + (phase == 0 ? " first" : " mid-run") + ", then normal " + at(s, i));
        if (r < 0)
          fail(std::string("after '") + h.name + "'" + (phase == 0 ? " as the first sample" : " mid-run") +
               ", normal data is refused: " + at(s, i) + " returned " + code(r) + ": " + f.error());
      }
      att_output last = blank_output();
      att_sample s = base[k + after + 1];
      s.t_ns += shift;
      if (f.update(s, last) < 0) fail(std::string("after '") + h.name + "', normal data is refused: " + f.error());
      const bool attitude = (last.valid & ATT_O_ATTITUDE) != 0;
      if (!attitude && (want.out[k + after + 1].valid & ATT_O_ATTITUDE))
        fail(std::string("after '") + h.name + "'" + (phase == 0 ? " as the first sample" : " mid-run") +
             ", still no attitude " + std::to_string(after + 1) +
             " normal samples later (a fresh instance has one by then)");
    }
  }
  return std::to_string(std::size(kHostile)) + " hostile sample kinds, first and mid-run (" + std::to_string(calls) +
         " calls, " + std::to_string(errors) +
         " error returns): outputs finite and unit or an error code; normal data processed afterwards";
}

std::string check_output_fields(Ctx &c) {
  const auto &s = data().samples;
  const uint64_t caps = c.d->capabilities;
  Instance f(c.L, c.d);
  f.init();
  const Run run = run_updates(f, s);
  uint32_t seen = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (run.rc[i] < 0) continue;
    const std::string why = output_problem(run.out[i], s[i], caps);
    if (!why.empty()) fail(at(s[i], i) + ": " + why);
    seen |= run.out[i].valid;
  }
  // The size rule: with a short att_output, nothing is written past hdr.size.
  const uint32_t sizes[] = {static_cast<uint32_t>(offsetof(att_output, cov)),
                            static_cast<uint32_t>(offsetof(att_output, gyro_bias))};
  f.init();
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    unsigned char buf[sizeof(att_output) + 64];
    std::memset(buf, 0xA5, sizeof buf);
    att_header h{ATT_T_OUTPUT, sizes[i % 2], nullptr};
    std::memcpy(buf, &h, sizeof h);
    const att_result r = f.raw()->update(f.raw(), &s[i], reinterpret_cast<att_output *>(buf));
    for (std::size_t b = sizes[i % 2]; b < sizeof buf; ++b)
      if (buf[b] != 0xA5)
        fail("update() with att_output.hdr.size = " + std::to_string(sizes[i % 2]) + " wrote byte " +
             std::to_string(b) + " (past hdr.size)");
    if (r >= 0)
      ++accepted;
    else if (r != ATT_E_INVALID_ARG)
      fail("update() with a short att_output returned " + code(r) + " (expected success or ATT_E_INVALID_ARG)");
  }
  std::string fields = "attitude";
  if (seen & ATT_O_COVARIANCE) fields += ", covariance";
  if (seen & ATT_O_GYRO_BIAS) fields += ", gyro bias";
  return "outputs carry " + fields + " (within the capabilities), consistent and finite; short att_output (" +
         std::to_string(accepted) + "/200 accepted) never written past hdr.size";
}

// q_ned_from_enu: NED = (north, east, down) = (y, x, -z) of ENU, the half turn about (1, 1, 0) / sqrt(2).
Quat ned_from_enu() {
  return Quat(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
}

// Started at the true attitude, the estimate stays within 10 deg of the truth. The bound: on this recording
// plain gyro integration drifts by at most |gyro bias| * duration = 0.0054 rad/s * 11 s = 3.4 deg (the
// white noise adds ~0.01 deg), and accelerometer / magnetometer corrections only reduce that; a convention
// error (conjugated quaternion, body/world increment order, ENU/NED swap) is of the order of the rotations
// (two 3 s turns of about 0.8 rad/s: ~135 deg each).
std::string check_conventions(Ctx &c) {
  const Recording &r = data();
  const auto &s = r.samples;
  std::string summary;
  for (uint32_t frame : {uint32_t{ATT_FRAME_ENU}, uint32_t{ATT_FRAME_NED}}) {
    if (frame == ATT_FRAME_NED && !(c.d->capabilities & ATT_CAP_FRAME_NED)) continue;
    const char *fname = frame == ATT_FRAME_NED ? "NED" : "ENU";
    const Quat rot = frame == ATT_FRAME_NED ? ned_from_enu() : Quat::Identity();
    Instance f(c.L, c.d, frame);
    att_init_info in = blank_init();
    in.valid = ATT_I_ATTITUDE;
    in.q0 = to_att((rot * r.truth[0]).normalized());
    f.init(&in);
    const Run run = run_updates(f, s);
    double worst = 0.0;
    std::size_t worst_i = 0, with = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (run.rc[i] < 0 || !(run.out[i].valid & ATT_O_ATTITUDE)) continue;
      ++with;
      const Quat want = rot * r.truth[i];
      const att_quat &q = run.out[i].q;
      const double dot = std::fabs(q.w * want.w() + q.x * want.x() + q.y * want.y() + q.z * want.z());
      const double err = 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / 3.14159265358979323846;
      if (err > worst) {
        worst = err;
        worst_i = i;
      }
    }
    if (with == 0) fail(std::string("no attitude output at all (") + fname + ")");
    char b[200];
    if (worst > 10.0) {
      std::snprintf(b, sizeof b, "%s: the estimate is %.1f deg from the true attitude at ", fname, worst);
      fail(b + at(s[worst_i], worst_i) + " (expected < 10 deg: Hamilton, scalar first, q_world_from_body, " + fname +
           " world; see attitude/plugin.h)");
    }
    std::snprintf(b, sizeof b, "%s%s max %.2f deg", summary.empty() ? "" : ", ", fname, worst);
    summary += b;
  }
  return "started at the truth, the estimate stays within 10 deg of it over the synthetic recording (" + summary + ")";
}

std::string check_determinism(Ctx &c) {
  const auto &s = data().samples;
  const auto &s2 = other_data().samples;
  const bool bits = deterministic(*c.d);
  Instance ref(c.L, c.d), ref2(c.L, c.d);
  ref.init();
  ref2.init();
  const Run want = run_updates(ref, s);
  const Run want2 = run_updates(ref2, s2);
  Instance a(c.L, c.d), b(c.L, c.d), o(c.L, c.d);
  a.init();
  b.init();
  o.init();
  Run ra, rb, ro;
  const std::size_t n = std::min(s.size(), s2.size());
  for (Run *r : {&ra, &rb, &ro}) {
    r->out.assign(n, blank_output());
    r->rc.assign(n, ATT_OK);
  }
  for (std::size_t i = 0; i < n; ++i) {
    ra.rc[i] = a.update(s[i], ra.out[i]);
    ro.rc[i] = o.update(s2[i], ro.out[i]);
    rb.rc[i] = b.update(s[i], rb.out[i]);
  }
  Run w{std::vector<att_output>(want.out.begin(), want.out.begin() + static_cast<std::ptrdiff_t>(n)),
        std::vector<att_result>(want.rc.begin(), want.rc.begin() + static_cast<std::ptrdiff_t>(n))};
  Run w2{std::vector<att_output>(want2.out.begin(), want2.out.begin() + static_cast<std::ptrdiff_t>(n)),
         std::vector<att_result>(want2.rc.begin(), want2.rc.begin() + static_cast<std::ptrdiff_t>(n))};
  require_same(ra, w, s, 0, bits, "instance A (interleaved with others) differs from an instance run alone");
  require_same(rb, w, s, 0, bits, "instance B (interleaved with others) differs from an instance run alone");
  require_same(ro, w2, s2, 0, bits, "the instance on other data (interleaved) differs from one run alone");
  return std::string("interleaved instances match instances run alone, ") + (bits ? "bitwise" : "within 1e-9") +
         " (no shared mutable state)";
}

std::string check_synthetic(Ctx &c) {
  const auto &s = data().samples;
  std::string frames = "ENU";
  for (uint32_t frame : {uint32_t{ATT_FRAME_ENU}, uint32_t{ATT_FRAME_NED}}) {
    if (frame == ATT_FRAME_NED && !(c.d->capabilities & ATT_CAP_FRAME_NED)) continue;
    if (frame == ATT_FRAME_NED) frames += " and NED";
    const std::string fr = frame == ATT_FRAME_NED ? " (NED)" : "";
    Instance f(c.L, c.d, frame);
    f.init();
    const Run r = run_updates(f, s);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (r.rc[i] < 0) fail(at(s[i], i) + fr + ": returned " + code(r.rc[i]) + " on clean data: " + f.error());
      if ((r.out[i].valid & ATT_O_ATTITUDE) && !unit_finite(r.out[i].q))
        fail(at(s[i], i) + fr + ": attitude " + quat_text(r.out[i].q) + " is not finite and unit");
    }
    if (!(r.out.back().valid & ATT_O_ATTITUDE)) fail("no attitude at the last sample of an 11 s recording" + fr);
  }
  return std::to_string(s.size()) + " samples at 100 Hz (" + frames +
         "): every call succeeded, every attitude finite and unit";
}

std::string check_update_batch(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  Instance f(c.L, c.d);
  if (!f.has_batch()) throw Skip{"the instance has no update_batch slot (hosts fall back to update())"};
  f.init();
  const Run want = run_updates(f, s);
  att_filter *raw = f.raw();
  const auto n = static_cast<uint32_t>(s.size());
  auto batch = [&](uint32_t begin, uint32_t count, Run &into) {
    uint32_t done = 12345;
    const att_result r = raw->update_batch(raw, s.data() + begin, count, sizeof(att_sample), into.out.data() + begin,
                                           sizeof(att_output), &done);
    if (r < 0)
      fail("update_batch(" + std::to_string(begin) + ", " + std::to_string(count) + ") returned " + code(r) + ": " +
           f.error());
    if (done != count)
      fail("update_batch of " + std::to_string(count) + " samples reported " + std::to_string(done) + " processed");
    for (uint32_t i = begin; i < begin + count; ++i) into.rc[i] = want.rc[i];  // no per-sample codes from a batch
  };
  auto blank_run = [&] {
    Run r;
    r.out.assign(s.size(), blank_output());
    r.rc.assign(s.size(), ATT_OK);
    return r;
  };
  // Per-sample codes are not returned by update_batch: only warnings-or-better are comparable; require the
  // reference to have had no errors on clean data.
  for (std::size_t i = 0; i < s.size(); ++i)
    if (want.rc[i] < 0) fail(at(s[i], i) + ": update() returned " + code(want.rc[i]) + " on clean data");
  {
    Run got = blank_run();
    f.init();
    batch(0, n, got);
    require_same(got, want, s, 0, bits, "update_batch over the whole recording differs from update()");
  }
  {
    Run got = blank_run();
    f.init();
    const uint32_t blocks[] = {1, 7, 1, 250, 3, 64};
    uint32_t i = 0;
    for (std::size_t b = 0; i < n; ++b) {
      const uint32_t len = std::min(blocks[b % std::size(blocks)], n - i);
      batch(i, len, got);
      i += len;
    }
    require_same(got, want, s, 0, bits, "update_batch in blocks of 1, 7, 250, ... differs from update()");
  }
  {
    // A newer host's larger structs: samples and outputs 24 / 40 bytes longer, with canaries in between.
    constexpr std::size_t kSx = 24, kOx = 40;
    const std::size_t ss = sizeof(att_sample) + kSx, os = sizeof(att_output) + kOx;
    std::vector<unsigned char> sbuf(ss * n, 0), obuf(os * n, 0xA5);
    for (uint32_t i = 0; i < n; ++i) {
      att_sample x = s[i];
      x.hdr.size = static_cast<uint32_t>(ss);
      std::memcpy(&sbuf[i * ss], &x, sizeof x);
      att_output o = blank_output();
      std::memcpy(&obuf[i * os], &o, sizeof o);
    }
    f.init();
    uint32_t done = 0;
    const att_result r =
        raw->update_batch(raw, reinterpret_cast<const att_sample *>(sbuf.data()), n, static_cast<uint32_t>(ss),
                          reinterpret_cast<att_output *>(obuf.data()), static_cast<uint32_t>(os), &done);
    if (r < 0 || done != n)
      fail("update_batch with strides " + std::to_string(ss) + "/" + std::to_string(os) + " returned " + code(r) +
           " after " + std::to_string(done) + " samples: " + f.error());
    Run got = blank_run();
    for (uint32_t i = 0; i < n; ++i) {
      std::memcpy(&got.out[i], &obuf[i * os], sizeof(att_output));
      got.rc[i] = want.rc[i];
      for (std::size_t b = sizeof(att_output); b < os; ++b)
        if (obuf[i * os + b] != 0xA5)
          fail("update_batch wrote past an output's hdr.size (output " + std::to_string(i) + ")");
    }
    require_same(got, want, s, 0, bits, "update_batch with larger structs and strides differs from update()");
  }
  {
    // outputs NULL for the first half: the state advances all the same.
    f.init();
    const uint32_t half = n / 2;
    uint32_t done = 0;
    const att_result r = raw->update_batch(raw, s.data(), half, sizeof(att_sample), nullptr, sizeof(att_output), &done);
    if (r < 0 || done != half)
      fail("update_batch with outputs NULL returned " + code(r) + " after " + std::to_string(done) + ": " + f.error());
    Run got = blank_run();
    batch(half, n - half, got);
    Run tail{std::vector<att_output>(got.out.begin() + half, got.out.end()),
             std::vector<att_result>(got.rc.begin() + half, got.rc.end())};
    Run wtail{std::vector<att_output>(want.out.begin() + half, want.out.end()),
              std::vector<att_result>(want.rc.begin() + half, want.rc.end())};
    require_same(tail, wtail, s, half, bits, "after update_batch with outputs NULL, the continuation differs");
  }
  {
    // Stops at the first error with *processed = its index; the state is as after the samples before it.
    const uint32_t k = 40;
    std::vector<att_sample> bad(s.begin(), s.begin() + 80);
    bad[k].t_ns = bad[k - 1].t_ns;
    f.init();
    std::vector<att_output> outs(bad.size(), blank_output());
    uint32_t done = 999;
    const att_result r = raw->update_batch(raw, bad.data(), static_cast<uint32_t>(bad.size()), sizeof(att_sample),
                                           outs.data(), sizeof(att_output), &done);
    if (r != ATT_E_TIME)
      fail("update_batch with a repeated t_ns at index " + std::to_string(k) + " returned " + code(r) +
           ", expected ATT_E_TIME");
    if (done != k)
      fail("update_batch stopped by the sample at index " + std::to_string(k) + " reported " + std::to_string(done) +
           " processed");
    Run got;
    got.out.assign(outs.begin(), outs.begin() + k);
    got.rc.assign(want.rc.begin(), want.rc.begin() + k);
    const Run rest = run_updates(f, s, k, n);
    got.out.insert(got.out.end(), rest.out.begin(), rest.out.end());
    got.rc.insert(got.rc.end(), rest.rc.begin(), rest.rc.end());
    require_same(got, want, s, 0, bits, "after update_batch stopped at an error, outputs or state differ");
  }
  {
    f.init();
    uint32_t done = 5;
    const att_result r = raw->update_batch(raw, s.data(), 0, sizeof(att_sample), nullptr, sizeof(att_output), &done);
    if (r != ATT_OK || done != 0)
      fail("update_batch of 0 samples returned " + code(r) + " with " + std::to_string(done) + " processed");
  }
  return std::string("equal to update() ") + (bits ? "bitwise" : "within 1e-9") +
         " in one call, in mixed blocks, with larger structs and strides, after NULL outputs; stops at an error with "
         "*processed = its index";
}

std::string check_state(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  Instance f(c.L, c.d);
  const att_ext_state *e = f.state_ext();
  if (!e) throw Skip{"the filter offers no " ATT_EXT_STATE " extension"};
  if (e->size < sizeof(att_ext_state) || !e->state_size || !e->save || !e->load)
    fail(ATT_EXT_STATE ": table size " + std::to_string(e->size) + " or a NULL slot");
  if (f.raw()->get_extension(f.raw(), "attitude.no-such-extension/1") != nullptr)
    fail("get_extension of an unknown id did not return NULL");
  f.init();
  const std::size_t k = s.size() / 2;
  run_updates(f, s, 0, k);
  const uint64_t size = e->state_size(f.raw());
  if (size == 0 || size > (uint64_t{1} << 30)) fail("state_size() returned " + std::to_string(size));
  if (e->state_size(f.raw()) != size) fail("state_size() is not constant between initialize() calls");
  std::vector<unsigned char> blob(size + 16, 0);
  uint64_t written = 0;
  att_result r = e->save(f.raw(), blob.data(), size, &written);
  if (r != ATT_OK) fail("save() returned " + code(r) + ": " + f.error());
  if (written == 0 || written > size)
    fail("save() wrote " + std::to_string(written) + " bytes for a state_size of " + std::to_string(size));
  blob.resize(written);
  std::vector<unsigned char> small(size, 0);
  uint64_t w2 = 0;
  r = e->save(f.raw(), small.data(), size - 1, &w2);
  if (r >= 0) fail("save() into a buffer one byte short returned " + code(r));
  const Run cont = run_updates(f, s, k);
  // Into a new instance with the same parameters.
  Instance g(c.L, c.d);
  const att_ext_state *eg = g.state_ext();
  if (!eg) fail("a second instance offers no " ATT_EXT_STATE);
  g.init();
  r = eg->load(g.raw(), blob.data(), blob.size());
  if (r != ATT_OK) fail("load() into a new instance returned " + code(r) + ": " + g.error());
  const Run other = run_updates(g, s, k);
  require_same(other, cont, s, k, bits, "a new instance loaded from the saved state continues differently");
  // Into the same instance, rewinding it.
  r = e->load(f.raw(), blob.data(), blob.size());
  if (r != ATT_OK) fail("load() into the same instance returned " + code(r) + ": " + f.error());
  const Run again = run_updates(f, s, k);
  require_same(again, cont, s, k, bits, "the instance rewound with load() continues differently");
  // Wrong blobs.
  if (blob.size() > 1 && e->load(f.raw(), blob.data(), blob.size() - 1) >= 0)
    fail("load() of a truncated blob succeeded");
  return std::to_string(written) + "-byte state: save, continue, load into a new and into the same instance give " +
         (bits ? "bitwise" : "1e-9") + " identical continuations; short buffer and truncated blob refused";
}

std::string check_realtime(Ctx &c) {
  if (!(c.d->capabilities & ATT_CAP_REALTIME_SAFE)) throw Skip{"not claimed (no ATT_CAP_REALTIME_SAFE)"};
  if (!alloc_counter::available())
    throw Skip{"allocation counting is unavailable in this build (a sanitizer owns malloc)"};
  // The counter must see a plain malloc, or a pass would mean nothing.
  alloc_counter::arm(true);
  const uint64_t a0 = alloc_counter::allocations();
  void *volatile probe = std::malloc(24);
  std::free(probe);
  const uint64_t a1 = alloc_counter::allocations();
  alloc_counter::arm(false);
  if (a1 == a0)
    fail("the allocation counter did not see a malloc() (the allocator is not interposed in this executable)");

  const auto &base = data().samples;
  // The stream: the recording, then hostile samples with normal ones between them, all prepared up front.
  std::vector<att_sample> stream(base.begin(), base.end());
  int64_t t = base.back().t_ns;
  for (std::size_t rep = 0; rep < 2; ++rep)
    for (const Hostile &h : kHostile) {
      for (std::size_t i = 0; i < 3; ++i) {
        att_sample x = base[100 + i];
        t += 10000000;
        x.t_ns = t;
        stream.push_back(x);
      }
      att_sample x = base[103];
      h.apply(x);
      const int64_t jump = x.t_ns - base[103].t_ns;  // the "time step" kinds
      t += std::strcmp(h.name, "time step 1 ns") == 0 ? 1 : 10000000 + jump;
      x.t_ns = t;
      stream.push_back(x);
    }
  Instance f(c.L, c.d);
  f.init();
  std::vector<att_output> outs(stream.size(), blank_output());
  std::vector<uint64_t> after(stream.size(), 0);
  const uint64_t before = alloc_counter::allocations(), fbefore = alloc_counter::frees();
  alloc_counter::arm(true);
  for (std::size_t i = 0; i < stream.size(); ++i) {
    f.raw()->update(f.raw(), &stream[i], &outs[i]);
    after[i] = alloc_counter::allocations() + alloc_counter::frees();
  }
  alloc_counter::arm(false);
  const uint64_t na = alloc_counter::allocations() - before, nf = alloc_counter::frees() - fbefore;
  if (na || nf) {
    std::size_t first = 0;
    while (first < stream.size() && after[first] == before + fbefore) ++first;
    fail(std::to_string(na) + " allocation(s) and " + std::to_string(nf) + " free(s) in " +
         std::to_string(stream.size()) + " update() calls, the first in " +
         (first < stream.size() ? at(stream[first], first) : std::string("?")) +
         " (ATT_CAP_REALTIME_SAFE promises none)");
  }
  std::string batch;
  if (f.has_batch()) {
    f.init();
    const uint64_t b0 = alloc_counter::allocations(), bf0 = alloc_counter::frees();
    uint32_t done = 0;
    alloc_counter::arm(true);
    std::size_t i = 0;
    while (i < stream.size()) {
      const auto len = static_cast<uint32_t>(std::min<std::size_t>(97, stream.size() - i));
      const att_result r =
          f.raw()->update_batch(f.raw(), &stream[i], len, sizeof(att_sample), &outs[i], sizeof(att_output), &done);
      i += r < 0 ? done + 1 : len;
    }
    alloc_counter::arm(false);
    const uint64_t ba = alloc_counter::allocations() - b0, bfr = alloc_counter::frees() - bf0;
    if (ba || bfr)
      fail(std::to_string(ba) + " allocation(s) and " + std::to_string(bfr) + " free(s) in update_batch() over " +
           std::to_string(stream.size()) + " samples (ATT_CAP_REALTIME_SAFE promises none)");
    batch = " and update_batch()";
  }
  return "no allocation or free in " + std::to_string(stream.size()) + " update()" + batch +
         " calls (recording and hostile samples), counted by the interposed allocator";
}

}  // namespace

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
