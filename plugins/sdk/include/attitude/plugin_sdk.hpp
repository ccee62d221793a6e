// SPDX-License-Identifier: MIT
// attitude/plugin_sdk.hpp: header-only C++17 SDK that turns C++ filter classes into the C tables of
// attitude/plugin.h. It is not part of the ABI: a plugin built with it exports only the C entry function.
//
// A filter class F provides:
//
//   struct Params { ... };                                 // parameter values (set from the descriptor defaults)
//   static attitude::sdk::FilterInfo info();               // id, name, version, vendor, description, capabilities
//   static attitude::sdk::ParamTable<Params> param_table(); // typed, ranged, unit-tagged parameters
//   explicit F(const attitude::sdk::CreateContext&);       // may throw attitude::sdk::Error
//   void initialize(const Params&, const attitude::sdk::Init&);
//   void update(const Params&, const attitude::sdk::Sample&, att_output&);   // out.hdr is already set
//
// and optionally a public member `state` of a trivially copyable type: the SDK then implements the
// "attitude.state/1" extension by copying it (keep coefficients and parameters outside `state`).
//
// A non-causal filter (ATT_CAP_NON_CAUSAL, e.g. a smoother) provides instead of update():
//
//   void update_batch(const Params&, const attitude::sdk::Sample *samples, std::size_t count,
//                     att_output *outputs);                  // outputs[i].hdr is already set, full size
//
// The SDK checks every sample of the call first (struct, time order) and hands the filter the samples
// before the first bad one in one call; update() is a batch of one sample.
//
// Then one macro per library:   ATTITUDE_PLUGIN_LIBRARY(MyFilter, MyOtherFilter)
//
// The SDK validates every parameter value (count, range, type, runtime flag) before it reaches Params,
// checks struct types and sizes, enforces increasing timestamps and computes dt, guards the output
// (a non-finite or non-unit quaternion re-initialises the filter and returns ATT_E_NUMERIC), implements
// update_batch() over update(), and catches every exception at the boundary (ATT_E_INTERNAL, or the code
// of an attitude::sdk::Error) with its text in last_error().
#ifndef ATTITUDE_PLUGIN_SDK_HPP
#define ATTITUDE_PLUGIN_SDK_HPP

#include <attitude/plugin.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace attitude::sdk {

// An error a filter may throw from its constructor, initialize() or update(); becomes (code, message).
class Error : public std::exception {
 public:
  Error(att_result code, std::string message) : code_(code), message_(std::move(message)) {}
  att_result code() const noexcept { return code_; }
  const char *what() const noexcept override { return message_.c_str(); }

 private:
  att_result code_;
  std::string message_;
};

struct FilterInfo {
  const char *id;
  const char *name;
  const char *version;
  const char *vendor;
  const char *description;
  uint64_t capabilities;
};

struct CreateContext {
  uint32_t world_frame = ATT_FRAME_ENU;  // ATT_FRAME_*
  double nominal_rate_hz = 0.0;          // 0 = unknown
};

// What initialize() was given; optional fields carry a has_ flag.
struct Init {
  bool has_attitude = false;
  att_quat q0{1.0, 0.0, 0.0, 0.0};
  bool has_gyro_bias = false;
  att_vec3 gyro_bias0{0.0, 0.0, 0.0};  // rad/s
  bool has_covariance = false;
  std::array<double, 9> cov0{};  // rad^2
  bool has_mag_ref = false;
  att_vec3 mag_ref{0.0, 0.0, 0.0};  // uT, world frame
  bool has_gravity = false;
  double gravity = 9.80665;  // m/s^2
  bool has_time = false;
  int64_t t_ns = 0;
  uint32_t world_frame = ATT_FRAME_ENU;
};

// One sample as a filter sees it: the host's struct plus the time step.
struct Sample {
  const att_sample *raw;
  double dt;           // s since the previous sample (or since Init::t_ns); 0 for the first sample without it
  bool first;          // first sample after initialize()
  bool has_device_q;   // raw->device_q is present and flagged
  uint32_t valid() const { return raw->valid; }
};

// ---------------------------------------------------------------------------------------------------
// Small vector helpers every filter needs (inline, allocation-free).
inline bool finite3(const att_vec3 &v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline double norm3(const att_vec3 &v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
// A vector a filter may use for a correction: flagged, finite, and of non-negligible norm.
inline bool usable(const att_sample &s, uint32_t bit, const att_vec3 &v) {
  if (!(s.valid & bit) || !finite3(v)) return false;
  const double n = norm3(v);
  return n > 1e-12 && std::isfinite(n);
}
inline bool usable_gyro(const att_sample &s) { return (s.valid & ATT_S_GYRO) && finite3(s.gyro) && std::isfinite(norm3(s.gyro)); }
// `bit` if `cond`, else 0 (status and flag words are uint32_t; the ABI's constants are plain enums).
inline uint32_t bit_if(bool cond, uint32_t bit) { return cond ? bit : 0u; }
// The ATT_ST_*_SKIPPED bits for sensors that are not usable.
inline uint32_t skipped_bits(bool gyro_ok, bool acc_ok, bool mag_ok) {
  return bit_if(!gyro_ok, ATT_ST_GYRO_SKIPPED) | bit_if(!acc_ok, ATT_ST_ACCEL_SKIPPED) |
         bit_if(!mag_ok, ATT_ST_MAG_SKIPPED);
}

// ---------------------------------------------------------------------------------------------------
// Parameters.
enum ParamFlags : uint32_t { kNone = 0, kRuntime = ATT_PF_RUNTIME, kReadOnly = ATT_PF_READONLY };

// One parameter of a filter with parameters struct P: the ABI's descriptor (att_param_desc) with its
// defaults and labels, bound to the member of P that holds the value (set / get).
template <class P>
struct ParamBinding {
  att_param_desc desc{};
  std::vector<double> defaults;
  std::vector<std::string> labels_storage;
  std::vector<const char *> labels;
  std::string key, unit, description;
  std::function<void(P &, const double *)> set;
  std::function<void(const P &, double *)> get;
};

namespace detail {
template <class P>
ParamBinding<P> make_spec(uint32_t id, uint32_t type, uint32_t count, const char *key, const char *unit,
                          const char *description, double min_value, double max_value, std::vector<double> defaults,
                          uint32_t flags) {
  ParamBinding<P> s;
  s.key = key;
  s.unit = unit;
  s.description = description;
  s.defaults = std::move(defaults);
  s.desc.id = id;
  s.desc.type = type;
  s.desc.flags = flags;
  s.desc.count = count;
  s.desc.min_value = min_value;
  s.desc.max_value = max_value;
  return s;
}
}  // namespace detail

// A real parameter stored in `double P::*member`.
template <class P>
ParamBinding<P> real(uint32_t id, const char *key, double P::*member, double def, double min_value, double max_value,
                     const char *unit, const char *description, uint32_t flags = kNone) {
  auto s = detail::make_spec<P>(id, ATT_PARAM_F64, 1, key, unit, description, min_value, max_value, {def}, flags);
  s.set = [member](P &p, const double *v) { p.*member = v[0]; };
  s.get = [member](const P &p, double *v) { v[0] = p.*member; };
  return s;
}

// A real vector parameter stored in `std::array<double, N> P::*member`.
template <class P, std::size_t N>
ParamBinding<P> vector(uint32_t id, const char *key, std::array<double, N> P::*member, std::array<double, N> def,
                       double min_value, double max_value, const char *unit, const char *description,
                       uint32_t flags = kNone) {
  auto s = detail::make_spec<P>(id, ATT_PARAM_F64, static_cast<uint32_t>(N), key, unit, description, min_value,
                                max_value, std::vector<double>(def.begin(), def.end()), flags);
  s.set = [member](P &p, const double *v) {
    for (std::size_t i = 0; i < N; ++i) (p.*member)[i] = v[i];
  };
  s.get = [member](const P &p, double *v) {
    for (std::size_t i = 0; i < N; ++i) v[i] = (p.*member)[i];
  };
  return s;
}

// An integer parameter stored in `int64_t P::*member`.
template <class P>
ParamBinding<P> integer(uint32_t id, const char *key, int64_t P::*member, int64_t def, int64_t min_value,
                        int64_t max_value, const char *unit, const char *description, uint32_t flags = kNone) {
  auto s = detail::make_spec<P>(id, ATT_PARAM_I64, 1, key, unit, description, static_cast<double>(min_value),
                                static_cast<double>(max_value), {static_cast<double>(def)}, flags);
  s.set = [member](P &p, const double *v) { p.*member = static_cast<int64_t>(v[0]); };
  s.get = [member](const P &p, double *v) { v[0] = static_cast<double>(p.*member); };
  return s;
}

// A boolean parameter stored in `bool P::*member`.
template <class P>
ParamBinding<P> boolean(uint32_t id, const char *key, bool P::*member, bool def, const char *description,
                        uint32_t flags = kNone) {
  auto s = detail::make_spec<P>(id, ATT_PARAM_BOOL, 1, key, "", description, 0.0, 1.0, {def ? 1.0 : 0.0}, flags);
  s.set = [member](P &p, const double *v) { p.*member = v[0] != 0.0; };
  s.get = [member](const P &p, double *v) { v[0] = (p.*member) ? 1.0 : 0.0; };
  return s;
}

// An enumeration parameter stored in `E P::*member` (E an enum or integer type; values 0..labels-1).
template <class P, class E>
ParamBinding<P> enumeration(uint32_t id, const char *key, E P::*member, E def, std::vector<std::string> labels,
                            const char *description, uint32_t flags = kNone) {
  const auto n = static_cast<double>(labels.size());
  auto s = detail::make_spec<P>(id, ATT_PARAM_ENUM, 1, key, "", description, 0.0, n - 1.0,
                                {static_cast<double>(def)}, flags);
  s.labels_storage = std::move(labels);
  s.set = [member](P &p, const double *v) { p.*member = static_cast<E>(static_cast<int>(v[0])); };
  s.get = [member](const P &p, double *v) { v[0] = static_cast<double>(static_cast<int>(p.*member)); };
  return s;
}

template <class P>
class ParamTable {
 public:
  ParamTable(std::initializer_list<ParamBinding<P>> specs) : specs_(specs) { finalize(); }
  explicit ParamTable(std::vector<ParamBinding<P>> specs) : specs_(std::move(specs)) { finalize(); }
  ParamTable(const ParamTable &) = delete;
  ParamTable &operator=(const ParamTable &) = delete;
  ParamTable(ParamTable &&o) noexcept : specs_(std::move(o.specs_)) { finalize(); }

  const std::vector<ParamBinding<P>> &specs() const { return specs_; }
  const att_param_desc *descs() const { return descs_.empty() ? nullptr : descs_.data(); }
  uint32_t count() const { return static_cast<uint32_t>(descs_.size()); }
  const ParamBinding<P> *find(uint32_t id) const {
    for (const auto &s : specs_)
      if (s.desc.id == id) return &s;
    return nullptr;
  }
  void apply_defaults(P &p) const {
    for (const auto &s : specs_) s.set(p, s.defaults.data());
  }

 private:
  void finalize() {
    descs_.clear();
    for (auto &s : specs_) {
      s.desc.key = s.key.c_str();
      s.desc.unit = s.unit.c_str();
      s.desc.description = s.description.c_str();
      s.desc.default_value = s.defaults.data();
      s.labels.clear();
      if (s.desc.type == ATT_PARAM_ENUM) {
        for (const auto &l : s.labels_storage) s.labels.push_back(l.c_str());
        s.labels.push_back(nullptr);
        s.desc.enum_labels = s.labels.data();
      } else {
        s.desc.enum_labels = nullptr;
      }
      descs_.push_back(s.desc);
    }
  }
  std::vector<ParamBinding<P>> specs_;
  std::vector<att_param_desc> descs_;
};

// Checks one parameter value against its descriptor; returns nullptr if valid, else the reason.
inline const char *check_param_value(const att_param_desc &d, double v) {
  if (!std::isfinite(v)) return "value is not finite";
  if (v < d.min_value || v > d.max_value) return "value outside [min, max]";
  if (d.type == ATT_PARAM_I64 || d.type == ATT_PARAM_ENUM || d.type == ATT_PARAM_BOOL) {
    if (v != std::floor(v)) return "value is not an integer";
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------------
namespace detail {

template <class F, class = void>
struct has_state : std::false_type {};
template <class F>
struct has_state<F, std::void_t<decltype(std::declval<F &>().state)>>
    : std::bool_constant<std::is_trivially_copyable_v<std::decay_t<decltype(std::declval<F &>().state)>>> {};

// A non-causal filter: it has update_batch(params, samples, count, outputs) instead of update().
template <class F, class = void>
struct has_whole_batch : std::false_type {};
template <class F>
struct has_whole_batch<F, std::void_t<decltype(std::declval<F &>().update_batch(
                              std::declval<const typename F::Params &>(), std::declval<const Sample *>(),
                              std::size_t{0}, std::declval<att_output *>()))>> : std::true_type {};

inline void set_error(char (&buf)[256], const char *msg) { std::snprintf(buf, sizeof buf, "%s", msg); }

template <class F>
struct Instance {
  att_filter vt;  // first member: att_filter* <-> Instance*
  typename F::Params params{};
  F impl;
  Init init{};
  bool initialized = false;
  bool ever_initialized = false;
  bool fresh = true;  // no sample since the last initialize()
  bool have_time = false;
  int64_t t_prev = 0;
  uint32_t skip_mask = 0;  // the ATT_ST_*_SKIPPED bits of the sensors the filter uses
  char error[256] = {0};

  explicit Instance(const CreateContext &ctx) : impl(ctx) { init.world_frame = ctx.world_frame; }
};

template <class F>
struct Traits {
  static const ParamTable<typename F::Params> &table() {
    static const ParamTable<typename F::Params> t = F::param_table();
    return t;
  }
  static const att_filter_desc &desc() {
    static const att_filter_desc d = [] {
      const FilterInfo info = F::info();
      att_filter_desc x{};
      x.size = sizeof(att_filter_desc);
      x.param_count = table().count();
      x.id = info.id;
      x.name = info.name;
      x.version = info.version;
      x.vendor = info.vendor;
      x.description = info.description;
      x.capabilities = info.capabilities;
      x.params = table().descs();
      return x;
    }();
    return d;
  }
};

// State blob layout: [magic u64][size u64][sdk bookkeeping][F::state].
struct StateHeader {
  uint64_t magic;
  uint64_t state_bytes;
  int64_t t_prev;
  uint32_t have_time;
  uint32_t initialized;
};

template <class F>
class Thunks {
  using Inst = Instance<F>;
  static Inst *self_of(att_filter *f) { return static_cast<Inst *>(f->plugin_data); }
  // The "skipped" status bits of the sensors this filter uses: all of them set = nothing usable.
  static constexpr uint32_t skip_mask(uint64_t caps) {
    return ((caps & ATT_CAP_USES_GYRO) ? uint32_t{ATT_ST_GYRO_SKIPPED} : 0u) |
           ((caps & ATT_CAP_USES_ACCEL) ? uint32_t{ATT_ST_ACCEL_SKIPPED} : 0u) |
           ((caps & ATT_CAP_USES_MAG) ? uint32_t{ATT_ST_MAG_SKIPPED} : 0u);
  }

  template <class Fn>
  static att_result guarded(Inst *s, Fn &&fn) noexcept {
    try {
      return fn();
    } catch (const Error &e) {
      set_error(s->error, e.what());
      return e.code();
    } catch (const std::bad_alloc &) {
      set_error(s->error, "out of memory");
      return ATT_E_NO_MEMORY;
    } catch (const std::exception &e) {
      set_error(s->error, e.what());
      return ATT_E_INTERNAL;
    } catch (...) {
      set_error(s->error, "unknown exception inside the plugin");
      return ATT_E_INTERNAL;
    }
  }

  static att_result fail(Inst *s, att_result r, const char *msg) {
    set_error(s->error, msg);
    return r;
  }

  static bool output_ok(const att_output &o) {
    if (!(o.valid & ATT_O_ATTITUDE)) return true;
    const double n2 = o.q.w * o.q.w + o.q.x * o.q.x + o.q.y * o.q.y + o.q.z * o.q.z;
    return std::isfinite(n2) && std::fabs(n2 - 1.0) < 1e-6;
  }

  // Checks one sample and computes its step, as the next one after s->t_prev (ATT_OK or the error).
  static att_result admit(Inst *s, const att_sample *smp, int64_t t_prev, bool have_time, bool first, Sample &sample) {
    if (!smp || smp->hdr.type != ATT_T_SAMPLE || smp->hdr.size < offsetof(att_sample, device_q))
      return fail(s, ATT_E_INVALID_ARG, "bad att_sample (NULL, wrong type or size below the v1 minimum)");
    if (!s->initialized) return fail(s, ATT_E_BAD_STATE, "update before initialize");
    double dt = 0.0;
    if (have_time) {
      if (smp->t_ns <= t_prev) return fail(s, ATT_E_TIME, "sample time is not after the previous sample");
      dt = static_cast<double>(smp->t_ns - t_prev) * 1e-9;
    }
    sample = Sample{smp, dt, first, smp->hdr.size >= sizeof(att_sample) && (smp->valid & ATT_S_DEVICE_ATTITUDE) != 0};
    return ATT_OK;
  }

  // After a filter wrote `out`: the numeric guard, then the sample's code.
  static att_result finish(Inst *s, att_output &out) {
    if (!output_ok(out)) {
      s->impl.initialize(s->params, s->init);
      s->fresh = true;
      out.valid = 0;
      out.status = ATT_ST_RECOVERED | ATT_ST_UNINITIALIZED;
      return fail(s, ATT_E_NUMERIC, "the filter produced a non-finite or non-unit attitude and was re-initialised");
    }
    if (s->skip_mask != 0 && (out.status & s->skip_mask) == s->skip_mask) return ATT_W_SAMPLE_IGNORED;
    return ATT_OK;
  }

  // The per-sample path shared by update() and update_batch(). `out` is full size.
  static att_result step(Inst *s, const att_sample *smp, att_output &out) {
    if constexpr (has_whole_batch<F>::value) {
      uint32_t done = 0;
      att_result code = ATT_OK;
      const att_result r = whole(s, smp, 1, sizeof(att_sample), &out, sizeof(att_output), &done, &code);
      return r < 0 ? r : code;
    } else {
      Sample sample{};
      const att_result a = admit(s, smp, s->t_prev, s->have_time, s->fresh, sample);
      if (a != ATT_OK) return a;
      out.t_ns = smp->t_ns;
      out.valid = 0;
      out.status = 0;
      s->impl.update(s->params, sample, out);
      s->t_prev = smp->t_ns;
      s->have_time = true;
      s->fresh = false;
      return finish(s, out);
    }
  }

  // A non-causal filter's batch: the samples before the first bad one in one call of F::update_batch. `out`
  // may be NULL; *code = the last sample's code (a warning) for update().
  static att_result whole(Inst *s, const att_sample *samples, uint32_t count, uint32_t stride, att_output *outputs,
                          uint32_t ostride, uint32_t *done, att_result *code) {
    std::vector<Sample> in;
    in.reserve(count);
    int64_t t_prev = s->t_prev;
    bool have_time = s->have_time;
    att_result bad = ATT_OK;
    for (uint32_t i = 0; i < count; ++i) {
      const auto *smp = reinterpret_cast<const att_sample *>(reinterpret_cast<const char *>(samples) +
                                                             static_cast<std::size_t>(i) * stride);
      Sample sample{};
      bad = admit(s, smp, t_prev, have_time, s->fresh && i == 0, sample);
      if (bad != ATT_OK) break;
      in.push_back(sample);
      t_prev = smp->t_ns;
      have_time = true;
    }
    std::vector<att_output> out(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      out[i].hdr.type = ATT_T_OUTPUT;
      out[i].hdr.size = sizeof(att_output);
      out[i].t_ns = in[i].raw->t_ns;
    }
    if (!in.empty()) {
      if constexpr (has_whole_batch<F>::value) s->impl.update_batch(s->params, in.data(), in.size(), out.data());
      s->t_prev = t_prev;
      s->have_time = true;
      s->fresh = false;
    }
    for (std::size_t i = 0; i < in.size(); ++i) {
      out[i].t_ns = in[i].raw->t_ns;
      const att_result r = finish(s, out[i]);
      if (outputs) {
        auto *dst = reinterpret_cast<att_output *>(reinterpret_cast<char *>(outputs) + i * ostride);
        copy_out(dst, out[i]);
      }
      if (r < 0) {
        *done = static_cast<uint32_t>(i);
        return r;
      }
      *code = r;
    }
    *done = static_cast<uint32_t>(in.size());
    return bad;
  }

  static bool check_output_struct(const att_output *out) {
    return out && out->hdr.type == ATT_T_OUTPUT && out->hdr.size >= offsetof(att_output, cov);
  }
  static void copy_out(att_output *dst, const att_output &src) {
    const uint32_t n = dst->hdr.size < sizeof(att_output) ? dst->hdr.size : static_cast<uint32_t>(sizeof(att_output));
    std::memcpy(reinterpret_cast<char *>(dst) + sizeof(att_header),
                reinterpret_cast<const char *>(&src) + sizeof(att_header), n - sizeof(att_header));
  }

 public:
  static void ATT_CALL destroy(att_filter *f) noexcept { delete self_of(f); }

  static att_result ATT_CALL set_param(att_filter *f, uint32_t id, const double *v, uint32_t n) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      const auto *spec = Traits<F>::table().find(id);
      if (!spec) return fail(s, ATT_E_UNSUPPORTED, "unknown parameter id");
      if (!v || n != spec->desc.count) return fail(s, ATT_E_INVALID_ARG, "wrong value count");
      if (spec->desc.flags & ATT_PF_READONLY) return fail(s, ATT_E_BAD_STATE, "parameter is read-only");
      if (s->ever_initialized && !(spec->desc.flags & ATT_PF_RUNTIME))
        return fail(s, ATT_E_BAD_STATE, "parameter cannot change after initialize()");
      for (uint32_t i = 0; i < n; ++i) {
        if (const char *why = check_param_value(spec->desc, v[i])) {
          char msg[256];
          std::snprintf(msg, sizeof msg, "%s = %.17g: %s [%.17g, %.17g]", spec->desc.key, v[i], why,
                        spec->desc.min_value, spec->desc.max_value);
          return fail(s, ATT_E_OUT_OF_RANGE, msg);
        }
      }
      spec->set(s->params, v);
      return static_cast<att_result>(ATT_OK);
    });
  }

  static att_result ATT_CALL get_param(att_filter *f, uint32_t id, double *v, uint32_t n) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      const auto *spec = Traits<F>::table().find(id);
      if (!spec) return fail(s, ATT_E_UNSUPPORTED, "unknown parameter id");
      if (!v || n != spec->desc.count) return fail(s, ATT_E_INVALID_ARG, "wrong value count");
      spec->get(s->params, v);
      return static_cast<att_result>(ATT_OK);
    });
  }

  static att_result ATT_CALL initialize(att_filter *f, const att_init_info *in) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      Init init;
      init.world_frame = s->init.world_frame;
      if (in) {
        if (in->hdr.type != ATT_T_INIT_INFO || in->hdr.size < offsetof(att_init_info, q0))
          return fail(s, ATT_E_INVALID_ARG, "bad att_init_info (wrong type or size)");
        auto has = [&](uint32_t bit, std::size_t end) { return (in->valid & bit) && in->hdr.size >= end; };
        if (has(ATT_I_TIME, offsetof(att_init_info, q0))) {
          init.has_time = true;
          init.t_ns = in->t_ns;
        }
        if (has(ATT_I_ATTITUDE, offsetof(att_init_info, gyro_bias0))) {
          const att_quat q = in->q0;
          const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
          if (!std::isfinite(n) || std::fabs(n - 1.0) > 1e-6)
            return fail(s, ATT_E_INVALID_ARG, "initial attitude is not a finite unit quaternion");
          init.has_attitude = true;
          init.q0 = {q.w / n, q.x / n, q.y / n, q.z / n};
        }
        if (has(ATT_I_GYRO_BIAS, offsetof(att_init_info, cov0))) {
          if (!finite3(in->gyro_bias0)) return fail(s, ATT_E_INVALID_ARG, "initial gyro bias is not finite");
          init.has_gyro_bias = true;
          init.gyro_bias0 = in->gyro_bias0;
        }
        if (has(ATT_I_COVARIANCE, offsetof(att_init_info, mag_ref))) {
          for (int i = 0; i < 9; ++i) {
            if (!std::isfinite(in->cov0[i])) return fail(s, ATT_E_INVALID_ARG, "initial covariance is not finite");
            init.cov0[static_cast<std::size_t>(i)] = in->cov0[i];
          }
          init.has_covariance = true;
        }
        if (has(ATT_I_MAG_REF, offsetof(att_init_info, gravity))) {
          if (!finite3(in->mag_ref) || norm3(in->mag_ref) <= 0.0)
            return fail(s, ATT_E_INVALID_ARG, "reference magnetic field is not a finite non-zero vector");
          init.has_mag_ref = true;
          init.mag_ref = in->mag_ref;
        }
        if (has(ATT_I_GRAVITY, sizeof(att_init_info))) {
          if (!(std::isfinite(in->gravity) && in->gravity > 0.0))
            return fail(s, ATT_E_INVALID_ARG, "gravity must be finite and positive");
          init.has_gravity = true;
          init.gravity = in->gravity;
        }
      }
      s->impl.initialize(s->params, init);
      s->init = init;
      s->initialized = true;
      s->ever_initialized = true;
      s->fresh = true;
      s->have_time = init.has_time;
      s->t_prev = init.t_ns;
      return static_cast<att_result>(ATT_OK);
    });
  }

  static att_result ATT_CALL update(att_filter *f, const att_sample *smp, att_output *out) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      if (!check_output_struct(out)) return fail(s, ATT_E_INVALID_ARG, "bad att_output (NULL, wrong type or size)");
      if (out->hdr.size >= sizeof(att_output)) return step(s, smp, *out);
      att_output local{};
      local.hdr = out->hdr;
      const att_result r = step(s, smp, local);
      copy_out(out, local);
      return r;
    });
  }

  static att_result ATT_CALL update_batch(att_filter *f, const att_sample *samples, uint32_t count,
                                          uint32_t sample_stride, att_output *outputs, uint32_t output_stride,
                                          uint32_t *processed) noexcept {
    Inst *s = self_of(f);
    uint32_t done = 0;
    const att_result r = guarded(s, [&] {
      if (count == 0) return static_cast<att_result>(ATT_OK);
      if (!samples || sample_stride < offsetof(att_sample, device_q))
        return fail(s, ATT_E_INVALID_ARG, "bad sample array or stride");
      if (outputs && (!check_output_struct(outputs) || output_stride < outputs->hdr.size))
        return fail(s, ATT_E_INVALID_ARG, "bad output array or stride");
      if constexpr (has_whole_batch<F>::value) {
        att_result code = ATT_OK;
        return whole(s, samples, count, sample_stride, outputs, output_stride, &done, &code);
      }
      const char *in = reinterpret_cast<const char *>(samples);
      char *outp = reinterpret_cast<char *>(outputs);
      const bool direct = outputs && outputs->hdr.size >= sizeof(att_output);
      att_output local{};
      local.hdr.type = ATT_T_OUTPUT;
      local.hdr.size = sizeof(att_output);
      for (; done < count; ++done) {
        const auto *smp = reinterpret_cast<const att_sample *>(in + static_cast<std::size_t>(done) * sample_stride);
        att_output *dst = outputs ? reinterpret_cast<att_output *>(outp + static_cast<std::size_t>(done) * output_stride)
                                  : nullptr;
        att_output &o = direct ? *dst : local;
        const att_result rr = step(s, smp, o);
        if (dst && !direct) copy_out(dst, local);
        if (rr < 0) return rr;
      }
      return static_cast<att_result>(ATT_OK);
    });
    if (processed) *processed = done;
    return r;
  }

  static const char *ATT_CALL last_error(att_filter *f) noexcept { return self_of(f)->error; }

  static uint64_t ATT_CALL state_size(att_filter *) noexcept {
    if constexpr (has_state<F>::value) {
      return sizeof(StateHeader) + sizeof(std::declval<F &>().state);
    } else {
      return 0;
    }
  }
  static uint64_t magic() {
    // FNV-1a of the filter id and state size: a blob from another filter is refused.
    uint64_t h = 1469598103934665603ull;
    for (const char *c = F::info().id; *c; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 1099511628211ull;
    return h ^ state_size(nullptr);
  }
  static att_result ATT_CALL save(att_filter *f, void *buf, uint64_t cap, uint64_t *written) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      if constexpr (has_state<F>::value) {
        const uint64_t need = state_size(f);
        if (!buf || cap < need) return fail(s, ATT_E_INVALID_ARG, "state buffer too small");
        if (!s->initialized) return fail(s, ATT_E_BAD_STATE, "save before initialize");
        StateHeader h{magic(), sizeof(s->impl.state), s->t_prev, s->have_time ? 1u : 0u, 1u};
        std::memcpy(buf, &h, sizeof h);
        std::memcpy(static_cast<char *>(buf) + sizeof h, &s->impl.state, sizeof(s->impl.state));
        if (written) *written = need;
        return static_cast<att_result>(ATT_OK);
      } else {
        (void)buf, (void)cap, (void)written;
        return fail(s, ATT_E_UNSUPPORTED, "filter has no saveable state");
      }
    });
  }
  static att_result ATT_CALL load(att_filter *f, const void *buf, uint64_t size) noexcept {
    Inst *s = self_of(f);
    return guarded(s, [&] {
      if constexpr (has_state<F>::value) {
        StateHeader h{};
        if (!buf || size != state_size(f)) return fail(s, ATT_E_INVALID_ARG, "state blob has the wrong size");
        std::memcpy(&h, buf, sizeof h);
        if (h.magic != magic()) return fail(s, ATT_E_INVALID_ARG, "state blob is from another filter");
        std::memcpy(&s->impl.state, static_cast<const char *>(buf) + sizeof h, sizeof(s->impl.state));
        s->t_prev = h.t_prev;
        s->have_time = h.have_time != 0;
        s->initialized = true;
        s->ever_initialized = true;
        s->fresh = false;
        return static_cast<att_result>(ATT_OK);
      } else {
        (void)buf, (void)size;
        return fail(s, ATT_E_UNSUPPORTED, "filter has no saveable state");
      }
    });
  }

  static const att_ext_state *state_ext() {
    static const att_ext_state e{sizeof(att_ext_state), 0, &state_size, &save, &load};
    return &e;
  }

  static const void *ATT_CALL get_extension(att_filter *f, const char *id) noexcept {
    (void)f;
    if (id && has_state<F>::value && std::strcmp(id, ATT_EXT_STATE) == 0) return state_ext();
    return nullptr;
  }

  static att_result create(const att_create_info *info, att_filter **out, char *err, uint32_t cap) noexcept {
    auto report = [&](const char *msg) {
      if (err && cap) std::snprintf(err, cap, "%s", msg);
    };
    try {
      CreateContext ctx;
      if (info) {
        if (info->hdr.type != ATT_T_CREATE_INFO || info->hdr.size < sizeof(att_header) + 8) {
          report("bad att_create_info (wrong type or size)");
          return ATT_E_INVALID_ARG;
        }
        ctx.world_frame = info->world_frame;
        if (info->hdr.size >= offsetof(att_create_info, nominal_rate_hz) + sizeof(double))
          ctx.nominal_rate_hz = info->nominal_rate_hz;
      }
      if (ctx.world_frame != ATT_FRAME_ENU &&
          !(ctx.world_frame == ATT_FRAME_NED && (F::info().capabilities & ATT_CAP_FRAME_NED))) {
        report("world frame not supported by this filter (ENU always is; NED only with ATT_CAP_FRAME_NED)");
        return ATT_E_UNSUPPORTED;
      }
      auto inst = std::make_unique<Inst>(ctx);
      Traits<F>::table().apply_defaults(inst->params);
      inst->skip_mask = skip_mask(F::info().capabilities);
      att_filter &vt = inst->vt;
      vt.size = sizeof(att_filter);
      vt.reserved0 = 0;
      vt.desc = &Traits<F>::desc();
      vt.plugin_data = inst.get();
      vt.destroy = &destroy;
      vt.set_param = &set_param;
      vt.get_param = &get_param;
      vt.initialize = &initialize;
      vt.update = &update;
      vt.update_batch = &update_batch;
      vt.last_error = &last_error;
      vt.get_extension = &get_extension;
      *out = &inst.release()->vt;
      return ATT_OK;
    } catch (const Error &e) {
      report(e.what());
      return e.code();
    } catch (const std::bad_alloc &) {
      report("out of memory");
      return ATT_E_NO_MEMORY;
    } catch (const std::exception &e) {
      report(e.what());
      return ATT_E_INTERNAL;
    } catch (...) {
      report("unknown exception while creating the filter");
      return ATT_E_INTERNAL;
    }
  }
};

template <class... Fs>
struct Library {
  static constexpr uint32_t kCount = sizeof...(Fs);

  static const att_filter_desc *ATT_CALL get_filter(uint32_t index) noexcept {
    try {
      const att_filter_desc *table[] = {&Traits<Fs>::desc()...};
      return index < kCount ? table[index] : nullptr;
    } catch (...) {
      return nullptr;
    }
  }

  static att_result ATT_CALL create(const char *id, const att_create_info *info, att_filter **out, char *err,
                                    uint32_t cap) noexcept {
    if (!out) return ATT_E_INVALID_ARG;
    *out = nullptr;
    if (!id) return ATT_E_INVALID_ARG;
    using CreateFn = att_result (*)(const att_create_info *, att_filter **, char *, uint32_t);
    const char *ids[] = {Fs::info().id...};
    const CreateFn fns[] = {&Thunks<Fs>::create...};
    for (uint32_t i = 0; i < kCount; ++i)
      if (std::strcmp(id, ids[i]) == 0) return fns[i](info, out, err, cap);
    if (err && cap) std::snprintf(err, cap, "unknown filter '%s'", id);
    return ATT_E_UNSUPPORTED;
  }

  static const void *ATT_CALL get_extension(const char *) noexcept { return nullptr; }
  static void ATT_CALL deinit() noexcept {}

  static const att_library *library() {
    static const att_library lib{sizeof(att_library), kCount, &get_filter, &create, &get_extension, &deinit};
    return &lib;
  }

  static att_result negotiate(const att_negotiate_in *in, att_negotiate_out *out) noexcept {
    if (!in || !out || in->hdr.type != ATT_T_NEGOTIATE_IN || in->hdr.size < sizeof(att_negotiate_in) ||
        out->hdr.type != ATT_T_NEGOTIATE_OUT || out->hdr.size < sizeof(att_negotiate_out))
      return ATT_E_INVALID_ARG;
    if (in->min_version > ATT_INTERFACE_VERSION || in->max_version < 1u || in->min_version > in->max_version)
      return ATT_E_UNSUPPORTED;
    try {
      out->version = in->max_version < ATT_INTERFACE_VERSION ? in->max_version : ATT_INTERFACE_VERSION;
      out->reserved0 = 0;
      out->library = library();
      return ATT_OK;
    } catch (...) {
      return ATT_E_INTERNAL;
    }
  }
};

}  // namespace detail

// Direct (in-process, no ABI) use of a filter class, e.g. for benchmarks and unit tests of the class itself.
template <class F>
class Direct {
 public:
  explicit Direct(CreateContext ctx = {}) : impl_(ctx) { detail::Traits<F>::table().apply_defaults(params_); }
  typename F::Params &params() { return params_; }
  void initialize(const Init &init = {}) { impl_.initialize(params_, init); }
  void update(const att_sample &s, double dt, bool first, att_output &out) {
    const Sample sample{&s, dt, first, false};
    impl_.update(params_, sample, out);
  }
  F &impl() { return impl_; }

 private:
  typename F::Params params_{};
  F impl_;
};

}  // namespace attitude::sdk

// Defines the plugin's entry function for a library holding the listed filter classes.
#define ATTITUDE_PLUGIN_LIBRARY(...)                                                                    \
  extern "C" ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in,              \
                                                               att_negotiate_out *out) {                \
    return ::attitude::sdk::detail::Library<__VA_ARGS__>::negotiate(in, out);                           \
  }

#endif  // ATTITUDE_PLUGIN_SDK_HPP
