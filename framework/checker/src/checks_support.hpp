// What the checks of `attitude check-plugin` share: loading a plugin through the C ABI alone, owning a raw
// instance, the synthetic recordings every check runs, running and comparing runs, and the ABI's promises
// about an output.
//
// A check throws Fail("why") or Skip("why"); returning normally is a pass, with a short summary of what
// was verified. Everything goes through the C ABI only (attitude/plugin.h): the plugin is dlopen'ed here,
// never through the framework's FilterInstance, so the checker judges the raw tables a plugin returns.
//
// Comparisons of two runs are bitwise (every byte of q, and of cov / gyro_bias when flagged, plus valid,
// status and t_ns) when the filter declares ATT_CAP_DETERMINISTIC, else within 1e-9 per component.
#pragma once

#include <attitude/plugin.h>

#include <attitude/core/recording.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "plugin_check_internal.hpp"

namespace attitude::check_detail {

struct Fail {
  std::string why;
};
struct Skip {
  std::string why;
};
[[noreturn]] void fail(const std::string &why);

// Text for messages: a quaternion with 17 digits, a result code's ABI name, "sample i (t = ... s)".
std::string quat_text(const att_quat &q);
std::string code(att_result r);
std::string at(const att_sample &s, std::size_t i);

// --- Loading -------------------------------------------------------------------------------------------

// The host table given to negotiate (plugin logs at warning level and above go to stderr).
extern const att_host_api kHost;

struct Library {
  void *handle = nullptr;
  att_negotiate_fn negotiate = nullptr;
  const att_library *lib = nullptr;
  uint32_t version = 0;
  std::string path;
};

// dlopen and dlsym of the entry point; fails with dlerror's text.
Library open_library(const std::string &path);
att_result negotiate(const Library &L, uint32_t min_v, uint32_t max_v, const att_host_api *host,
                     att_negotiate_out &out);
// Loaded and negotiated at [kMinInterfaceVersion, ATT_INTERFACE_VERSION], library table validated.
Library load_negotiated(const std::string &path);
const att_filter_desc *find_desc(const Library &L, const std::string &id);

// --- Instances -------------------------------------------------------------------------------------------

att_create_info create_info(uint32_t frame);
std::string safe_text(const char *s);
// The v1 slots an instance table must hold (update_batch and get_extension may be absent).
std::string table_problem(const att_filter *f, const att_filter_desc *d);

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
    const att_init_info none = make_init_info();
    const att_result r = f_->initialize(f_, in ? in : &none);
    if (r != ATT_OK) fail("initialize returned " + code(r) + ": " + error());
  }
  att_result update(const att_sample &s, att_output &o) { return f_->update(f_, &s, &o); }

 private:
  const att_filter_desc *d_;
  att_filter *f_ = nullptr;
};

// --- Data ------------------------------------------------------------------------------------------------

// Two synthetic recordings with every sensor, plus the true attitude as the "device attitude" and QSF flags
// (known; quasi-static in the static segments), so filters of every kind have what they use.
const Recording &data();
const Recording &other_data();

// --- Runs and their comparison ---------------------------------------------------------------------------

struct Run {
  std::vector<att_output> out;
  std::vector<att_result> rc;
};

Run run_updates(Instance &f, const std::vector<att_sample> &s, std::size_t begin = 0, std::size_t end = SIZE_MAX);
bool same_bits(const void *a, const void *b, std::size_t n);
bool close(double a, double b);
// "" if outputs a and b agree (see the file comment), else the first difference.
std::string differ(const att_output &a, const att_output &b, bool bitwise);
// Fails if two runs over samples[offset..] differ; `what` names the comparison.
void require_same(const Run &a, const Run &b, const std::vector<att_sample> &s, std::size_t offset, bool bitwise,
                  const std::string &what);
bool unit_finite(const att_quat &q);
// "" if an output returned with code rc >= 0 keeps the ABI's promises, else what is wrong.
std::string output_problem(const att_output &o, const att_sample &s, uint64_t caps);
bool deterministic(const att_filter_desc &d);

// --- The checks ----------------------------------------------------------------------------------------

// Library checks (checks_library.cpp).
std::string check_load(const std::string &path);
std::string check_negotiate(const std::string &path);
Outcome check_descriptors(const std::string &path);

// A filter check's context: the negotiated library and the filter's descriptor.
struct Ctx {
  Library L;
  const att_filter_desc *d;
};

// checks_parameters.cpp
std::string check_create(Ctx &c);
std::string check_parameters(Ctx &c);
std::string check_parameter_ranges(Ctx &c);
std::string check_runtime_parameters(Ctx &c);
// checks_lifecycle.cpp
std::string check_update_before_initialize(Ctx &c);
std::string check_time_order(Ctx &c);
std::string check_reinitialize(Ctx &c);
std::string check_state(Ctx &c);
// checks_hostile.cpp
std::string check_hostile_inputs(Ctx &c);
std::string check_output_fields(Ctx &c);
// checks_conventions.cpp
std::string check_conventions(Ctx &c);
std::string check_determinism(Ctx &c);
std::string check_synthetic(Ctx &c);
// checks_update_batch.cpp
std::string check_update_batch(Ctx &c);
// checks_realtime.cpp
std::string check_realtime(Ctx &c);

}  // namespace attitude::check_detail
