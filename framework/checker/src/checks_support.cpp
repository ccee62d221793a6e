// The checks' shared support (checks_support.hpp).
#include "checks_support.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <attitude/core/number_text.hpp>
#include <attitude/core/rotation.hpp>
#include <attitude/core/synthetic.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace attitude::check_detail {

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

namespace {
void ATT_CALL quiet_log(void *, int32_t level, const char *msg) {
  if (level >= ATT_LOG_WARN) std::fprintf(stderr, "[plugin] %s\n", msg ? msg : "(null)");
}
}  // namespace

const att_host_api kHost{sizeof(att_host_api), 0, nullptr, &quiet_log};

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

// --- Data ------------------------------------------------------------------------------------------------

// A synthetic recording with every sensor, plus the true attitude as the "device attitude" and QSF flags
// (known; quasi-static in the static segments), so filters of every kind have what they use.
namespace {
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
}  // namespace

const Recording &data() {
  static const Recording r = make_recording(7, Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized())));
  return r;
}
const Recording &other_data() {
  static const Recording r = make_recording(11, Quat(Eigen::AngleAxisd(2.1, Vec3(-0.6, 0.2, 0.4).normalized())));
  return r;
}

// --- Runs and their comparison ---------------------------------------------------------------------------

Run run_updates(Instance &f, const std::vector<att_sample> &s, std::size_t begin, std::size_t end) {
  end = std::min(end, s.size());
  Run r;
  r.out.assign(end > begin ? end - begin : 0, make_output());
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

}  // namespace attitude::check_detail
