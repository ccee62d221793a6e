#include <attitude/core/error.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/plugin_call.hpp>
#include <attitude/hosting/sample_guard.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace attitude {

const char *result_name(att_result r) {
  switch (r) {
    case ATT_OK: return "ATT_OK";
    case ATT_W_SAMPLE_IGNORED: return "ATT_W_SAMPLE_IGNORED";
    case ATT_E_INVALID_ARG: return "ATT_E_INVALID_ARG";
    case ATT_E_UNSUPPORTED: return "ATT_E_UNSUPPORTED";
    case ATT_E_BAD_STATE: return "ATT_E_BAD_STATE";
    case ATT_E_OUT_OF_RANGE: return "ATT_E_OUT_OF_RANGE";
    case ATT_E_NUMERIC: return "ATT_E_NUMERIC";
    case ATT_E_NO_MEMORY: return "ATT_E_NO_MEMORY";
    case ATT_E_INTERNAL: return "ATT_E_INTERNAL";
    case ATT_E_TIME: return "ATT_E_TIME";
    default: return r < 0 ? "unknown error" : "unknown warning";
  }
}

FilterInstance::FilterInstance(const FilterEntry &entry, uint32_t world_frame, double nominal_rate_hz) : entry_(entry) {
  att_create_info ci;
  std::memset(&ci, 0, sizeof ci);
  ci.hdr.type = ATT_T_CREATE_INFO;
  ci.hdr.size = sizeof ci;
  ci.world_frame = world_frame;
  ci.nominal_rate_hz = nominal_rate_hz;
  char err[512] = "";
  att_filter *f = nullptr;
  const att_library &lib = entry_points(*entry_.library);
  const PluginCall call(entry_.desc->id, "create");
  const att_result r = lib.create(entry_.desc->id, &ci, &f, err, sizeof err);
  err[sizeof err - 1] = '\0';
  if (r != ATT_OK || !f) {
    throw Error(std::string(entry_.desc->id) + ": create failed (" + result_name(r) + ")" + (err[0] ? ": " + std::string(err) : ""));
  }
  // The instance table must hold the v1 slots.
  if (f->size < sizeof(att_filter) || !f->destroy || !f->set_param || !f->get_param || !f->initialize || !f->update ||
      !f->last_error) {
    if (f->size >= offsetof(att_filter, set_param) && f->destroy) f->destroy(f);
    throw Error(std::string(entry_.desc->id) + ": create returned an instance table without the v1 functions (size " +
                std::to_string(f->size) + ")");
  }
  f_ = f;
}

FilterInstance::~FilterInstance() {
  if (!f_) return;
  const PluginCall call(entry_.desc->id, "destroy");
  f_->destroy(f_);
}

FilterInstance::FilterInstance(FilterInstance &&o) noexcept : entry_(o.entry_), f_(o.f_) { o.f_ = nullptr; }

std::string FilterInstance::last_error() const {
  const PluginCall call(entry_.desc->id, "last_error");
  const char *e = f_->last_error(f_);
  if (!e) return {};
  return std::string(e, strnlen(e, 1024));
}

const att_param_desc *FilterInstance::param(const std::string &key) const {
  for (uint32_t i = 0; i < entry_.desc->param_count; ++i)
    if (key == entry_.desc->params[i].key) return &entry_.desc->params[i];
  return nullptr;
}

void FilterInstance::set_param(const std::string &key, const std::vector<double> &values) {
  const att_param_desc *p = param(key);
  const std::string who = std::string(entry_.desc->id) + ": parameter '" + key + "'";
  if (!p) throw Error(who + ": unknown");
  if (values.size() != p->count)
    throw Error(who + ": " + std::to_string(values.size()) + " values, expected " + std::to_string(p->count));
  att_result r = ATT_OK;
  {
    const PluginCall call(entry_.desc->id, "set_param");
    r = f_->set_param(f_, p->id, values.data(), p->count);
  }
  if (r != ATT_OK) throw Error(who + ": rejected (" + result_name(r) + "): " + last_error());
}

std::vector<double> FilterInstance::get_param(const std::string &key) {
  const att_param_desc *p = param(key);
  if (!p) throw Error(std::string(entry_.desc->id) + ": parameter '" + key + "': unknown");
  std::vector<double> v(p->count);
  att_result r = ATT_OK;
  {
    const PluginCall call(entry_.desc->id, "get_param");
    r = f_->get_param(f_, p->id, v.data(), p->count);
  }
  if (r != ATT_OK) throw Error(std::string(entry_.desc->id) + ": get parameter '" + key + "': " + last_error());
  return v;
}

void FilterInstance::initialize(const att_init_info *init) {
  att_init_info none = make_init_info();
  att_result r = ATT_OK;
  {
    const PluginCall call(entry_.desc->id, "initialize");
    r = f_->initialize(f_, init ? init : &none);
  }
  if (r != ATT_OK)
    throw Error(std::string(entry_.desc->id) + ": initialize failed (" + result_name(r) + "): " + last_error());
}

att_result FilterInstance::update(const att_sample &s, att_output &out) {
  const PluginCall call(entry_.desc->id, "update");
  return f_->update(f_, &s, &out);
}

namespace {

// The plugin writes into scratch outputs each followed by guard bytes: a plugin that writes past the size it
// was given is caught instead of silently corrupting the next output.
constexpr std::size_t kGuard = 256;
constexpr unsigned char kPattern = 0xA5;

bool output_valid(const att_output &o) {
  if (!(o.valid & ATT_O_ATTITUDE)) return true;
  const double n = std::sqrt(o.q.w * o.q.w + o.q.x * o.q.x + o.q.y * o.q.y + o.q.z * o.q.z);
  return std::isfinite(n) && std::fabs(n - 1.0) <= 1e-6;
}

std::string at_sample(const std::vector<att_sample> &samples, std::size_t i) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "sample %zu (t = %.6f s)", i, static_cast<double>(samples[i].t_ns) * 1e-9);
  return buf;
}

}  // namespace

att_result FilterInstance::guarded_update(const att_sample &s, att_output &out, std::string &problem) {
  alignas(att_output) unsigned char scratch[sizeof(att_output) + kGuard];
  std::memset(scratch, kPattern, sizeof scratch);
  const att_output init = make_output();
  std::memcpy(scratch, &init, sizeof init);
  att_result r = ATT_OK;
  try {
    const PluginCall call(entry_.desc->id, "update");
    r = f_->update(f_, &s, reinterpret_cast<att_output *>(scratch));
  } catch (const std::exception &e) {
    problem = std::string("a C++ exception crossed the plugin's C interface (a bug in the plugin): ") + e.what();
    return ATT_E_INTERNAL;
  } catch (...) {
    problem = "an exception crossed the plugin's C interface (a bug in the plugin)";
    return ATT_E_INTERNAL;
  }
  for (std::size_t b = sizeof(att_output); b < sizeof scratch; ++b)
    if (scratch[b] != kPattern) {
      problem = "wrote past the end of its output struct (" + std::to_string(sizeof(att_output)) + " bytes)";
      return ATT_E_INTERNAL;
    }
  std::memcpy(&out, scratch, sizeof out);
  return r;
}

FilterInstance::RunStatus FilterInstance::run(const std::vector<att_sample> &samples, std::vector<att_output> &outputs,
                                              std::size_t block, double timeout_s) {
  RunStatus st;
  outputs.assign(samples.size(), make_output());
  const bool batch = f_->size >= offsetof(att_filter, update_batch) + sizeof(void *) && f_->update_batch;
  if (block == 0) block = 1;
  const std::size_t stride = sizeof(att_output) + kGuard;
  const std::size_t n_block = std::min(block, std::max<std::size_t>(samples.size(), 1));
  std::vector<unsigned char> scratch(stride * n_block + kGuard);
  ReadOnlySamples input(n_block);  // the plugin reads each block from a read-only copy
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t i = 0;
  while (i < samples.size()) {
    const std::size_t n = std::min(block, samples.size() - i);
    std::fill(scratch.begin(), scratch.end(), kPattern);
    for (std::size_t k = 0; k < n; ++k) {
      const att_output o = make_output();
      std::memcpy(scratch.data() + k * stride, &o, sizeof o);
    }
    auto out_at = [&](std::size_t k) { return reinterpret_cast<att_output *>(scratch.data() + k * stride); };
    uint32_t done = 0;
    att_result r = ATT_OK;
    const att_sample *in = input.load(&samples[i], n, entry_.desc->id);
    try {
      const PluginCall call(entry_.desc->id, batch ? "update_batch" : "update");
      if (batch) {
        r = f_->update_batch(f_, in, static_cast<uint32_t>(n), sizeof(att_sample), out_at(0),
                             static_cast<uint32_t>(stride), &done);
        if (done > n) done = static_cast<uint32_t>(n);  // never trust a count beyond what was asked
      } else {
        for (; done < n; ++done) {
          r = f_->update(f_, &in[done], out_at(done));
          if (r < 0) break;
        }
      }
    } catch (const std::exception &e) {  // undefined across a C ABI; caught when the unwinder gets here
      st.ok = false;
      st.processed = i;
      st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, i) +
                   ": a C++ exception crossed the plugin's C interface (a bug in the plugin): " + e.what();
      return st;
    } catch (...) {
      st.ok = false;
      st.processed = i;
      st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, i) +
                   ": an exception crossed the plugin's C interface (a bug in the plugin)";
      return st;
    }
    input.done();
    for (std::size_t k = 0; k < n; ++k) {
      const unsigned char *g = scratch.data() + k * stride + sizeof(att_output);
      for (std::size_t b = 0; b < kGuard; ++b)
        if (g[b] != kPattern) {
          st.ok = false;
          st.processed = i + k;
          st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, i + k) +
                       ": wrote past the end of its output struct (" + std::to_string(sizeof(att_output)) + " bytes)";
          return st;
        }
    }
    for (std::size_t k = 0; k < done; ++k) {
      std::memcpy(&outputs[i + k], out_at(k), sizeof(att_output));
      if (!output_valid(outputs[i + k])) {
        st.ok = false;
        st.processed = i + k;
        st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, i + k) + ": non-finite or non-unit attitude";
        outputs[i + k].valid = 0;
        return st;
      }
    }
    if (r < 0) {
      st.ok = false;
      st.processed = i + done;
      const std::size_t at = std::min(i + done, samples.size() - 1);
      st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, at) + ": " + result_name(r) + ": " + last_error();
      return st;
    }
    if (done != n) {
      st.ok = false;
      st.processed = i + done;
      st.message = std::string(entry_.desc->id) + ": update_batch reported " + std::to_string(done) + " of " +
                   std::to_string(n) + " samples processed without an error";
      return st;
    }
    i += n;
    if (timeout_s > 0 && i < samples.size() &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      st.ok = false;
      st.processed = i;
      st.message = std::string(entry_.desc->id) + ": " + at_sample(samples, i) + ": exceeded the time limit of " +
                   std::to_string(timeout_s) + " s";
      return st;
    }
  }
  st.processed = samples.size();
  return st;
}

}  // namespace attitude
