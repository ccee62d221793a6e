#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/param_text.hpp>
#include <attitude/hosting/plugin_call.hpp>
#include <attitude/hosting/sample_guard.hpp>
#include <chrono>
#include <cmath>
#include <cstring>

namespace attitude {

const char *result_name(att_result r) {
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
      return r < 0 ? "unknown error" : "unknown warning";
  }
}

FilterInstance::FilterInstance(const FilterEntry &entry, uint32_t world_frame, double nominal_rate_hz) : entry_(entry) {
  const std::string id = entry_.desc->id;
  if (world_frame != ATT_FRAME_ENU && world_frame != ATT_FRAME_NED)
    throw InstanceError(ATT_E_UNSUPPORTED, id + ": world frame " + std::to_string(world_frame) +
                                               " (ATT_FRAME_ENU = 0, ATT_FRAME_NED = 1)");
  if (world_frame == ATT_FRAME_NED && !(entry_.desc->capabilities & ATT_CAP_FRAME_NED))
    throw InstanceError(ATT_E_UNSUPPORTED, id + ": the filter supports ENU only (no ATT_CAP_FRAME_NED)");
  if (!std::isfinite(nominal_rate_hz) || nominal_rate_hz < 0.0)
    throw InstanceError(ATT_E_INVALID_ARG,
                        id + ": nominal_rate_hz " + format_number(nominal_rate_hz) + " (expected >= 0, 0 = unknown)");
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
    throw InstanceError(r < 0 ? r : ATT_E_INTERNAL,
                        id + ": create failed (" + result_name(r) + ")" + (err[0] ? ": " + std::string(err) : ""));
  }
  // The instance table must hold the v1 slots.
  if (f->size < sizeof(att_filter) || !f->destroy || !f->set_param || !f->get_param || !f->initialize || !f->update ||
      !f->last_error) {
    if (f->size >= offsetof(att_filter, set_param) && f->destroy) f->destroy(f);
    throw InstanceError(ATT_E_INTERNAL, id + ": create returned an instance table without the v1 functions (size " +
                                            std::to_string(f->size) + ")");
  }
  f_ = f;
}

FilterInstance::~FilterInstance() {
  if (!f_) return;
  const PluginCall call(entry_.desc->id, "destroy");
  f_->destroy(f_);
}

FilterInstance::FilterInstance(FilterInstance &&o) noexcept
    : entry_(o.entry_), f_(o.f_), initialized_once_(o.initialized_once_), scratch_(std::move(o.scratch_)) {
  o.f_ = nullptr;
}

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
  if (!p) throw InstanceError(ATT_E_INVALID_ARG, std::string(entry_.desc->id) + ": parameter '" + key + "': unknown");
  set_param(*p, values.data(), static_cast<uint32_t>(values.size()));
}

void FilterInstance::set_param(const att_param_desc &p, const double *values, uint32_t count) {
  const std::string who = std::string(entry_.desc->id) + ": parameter '" + p.key + "'";
  if (count != p.count)
    throw InstanceError(ATT_E_INVALID_ARG,
                        who + ": " + std::to_string(count) + " value(s) given, it has " + std::to_string(p.count));
  if (p.flags & ATT_PF_READONLY) throw InstanceError(ATT_E_BAD_STATE, who + ": read-only");
  if (initialized_once_ && !(p.flags & ATT_PF_RUNTIME))
    throw InstanceError(ATT_E_BAD_STATE,
                        who + ": can only be set before the first initialize (not a runtime parameter)");
  for (uint32_t i = 0; i < count; ++i) {
    const std::string why = param_value_problem(p, values[i]);
    if (!why.empty())
      throw InstanceError(ATT_E_OUT_OF_RANGE, who + (p.count > 1 ? "[" + std::to_string(i) + "]" : "") + ": " + why);
  }
  att_result r = ATT_OK;
  {
    const PluginCall call(entry_.desc->id, "set_param");
    r = f_->set_param(f_, p.id, values, p.count);
  }
  if (r != ATT_OK)
    throw InstanceError(r < 0 ? r : ATT_E_INTERNAL,
                        who + ": rejected by the plugin (" + result_name(r) + "): " + last_error());
}

std::vector<double> FilterInstance::get_param(const std::string &key) {
  const att_param_desc *p = param(key);
  const std::string who = std::string(entry_.desc->id) + ": parameter '" + key + "'";
  if (!p) throw InstanceError(ATT_E_INVALID_ARG, who + ": unknown");
  std::vector<double> v(p->count);
  att_result r = ATT_OK;
  {
    const PluginCall call(entry_.desc->id, "get_param");
    r = f_->get_param(f_, p->id, v.data(), p->count);
  }
  if (r != ATT_OK)
    throw InstanceError(r < 0 ? r : ATT_E_INTERNAL, who + ": get failed (" + result_name(r) + "): " + last_error());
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
    throw InstanceError(r < 0 ? r : ATT_E_INTERNAL,
                        std::string(entry_.desc->id) + ": initialize failed (" + result_name(r) + "): " + last_error());
  initialized_once_ = true;
}

att_result FilterInstance::update(const att_sample &s, att_output &out) {
  const PluginCall call(entry_.desc->id, "update");
  return f_->update(f_, &s, &out);
}

namespace {

bool output_valid(const att_output &o) {
  if (!(o.valid & ATT_O_ATTITUDE)) return true;
  const double n = std::sqrt(o.q.w * o.q.w + o.q.x * o.q.x + o.q.y * o.q.y + o.q.z * o.q.z);
  return std::isfinite(n) && std::fabs(n - 1.0) <= 1e-6;
}

std::string at_sample(std::size_t index, const att_sample &s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "sample %zu (t = %.6f s)", index, static_cast<double>(s.t_ns) * 1e-9);
  return buf;
}

// The plugin writes into a scratch array whose entries are followed by guard bytes: a plugin that writes
// past the size it was given is caught instead of silently corrupting the next output.
constexpr std::size_t kGuard = 256;
constexpr unsigned char kPattern = 0xA5;
constexpr std::size_t kStride = sizeof(att_output) + kGuard;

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

FilterInstance::RunStatus FilterInstance::run_block(const att_sample *samples, std::size_t n, att_output *out,
                                                    std::size_t first_index, Calls calls) {
  RunStatus st;
  if (n == 0) return st;
  // Messages are built only on failure: the per-sample path of the C host API does not allocate.
  auto failed = [&](std::size_t k, att_result code, const std::string &what) {
    st.ok = false;
    st.processed = k;
    st.code = code;
    const std::size_t at = std::min(k, n - 1);
    st.message = std::string(entry_.desc->id) + ": " + at_sample(first_index + at, samples[at]) + ": " + what;
    return st;
  };
  const bool batch =
      calls == Calls::kBatch && f_->size >= offsetof(att_filter, update_batch) + sizeof(void *) && f_->update_batch;
  if (scratch_.size() < kStride * n + kGuard) scratch_.resize(kStride * n + kGuard);
  std::fill(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(kStride * n + kGuard), kPattern);
  auto out_at = [&](std::size_t k) { return reinterpret_cast<att_output *>(scratch_.data() + k * kStride); };
  for (std::size_t k = 0; k < n; ++k) {
    const att_output o = make_output();
    std::memcpy(out_at(k), &o, sizeof o);
  }
  uint32_t done = 0;
  att_result r = ATT_OK;
  try {
    const PluginCall call(entry_.desc->id, batch ? "update_batch" : "update");
    if (batch) {
      r = f_->update_batch(f_, samples, static_cast<uint32_t>(n), sizeof(att_sample), out_at(0),
                           static_cast<uint32_t>(kStride), &done);
      if (done > n) done = static_cast<uint32_t>(n);  // never trust a count beyond what was asked
    } else {
      for (; done < n; ++done) {
        r = f_->update(f_, &samples[done], out_at(done));
        if (r < 0) break;
      }
    }
  } catch (const std::exception &e) {  // undefined across a C ABI; caught when the unwinder gets here
    return failed(0, ATT_E_INTERNAL,
                  std::string("a C++ exception crossed the plugin's C interface (a bug in the plugin): ") + e.what());
  } catch (...) {
    return failed(0, ATT_E_INTERNAL, "an exception crossed the plugin's C interface (a bug in the plugin)");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const unsigned char *g = scratch_.data() + k * kStride + sizeof(att_output);
    for (std::size_t b = 0; b < kGuard; ++b)
      if (g[b] != kPattern)
        return failed(k, ATT_E_INTERNAL,
                      "wrote past the end of its output struct (" + std::to_string(sizeof(att_output)) + " bytes)");
  }
  for (std::size_t k = 0; k < done; ++k) {
    std::memcpy(&out[k], out_at(k), sizeof(att_output));
    if (!output_valid(out[k])) {
      out[k].valid = 0;
      return failed(k, ATT_E_INTERNAL, "non-finite or non-unit attitude");
    }
  }
  if (r < 0) return failed(done, r, std::string(result_name(r)) + ": " + last_error());
  if (done != n) {
    st.ok = false;
    st.processed = done;
    st.code = ATT_E_INTERNAL;
    st.message = std::string(entry_.desc->id) + ": update_batch reported " + std::to_string(done) + " of " +
                 std::to_string(n) + " samples processed without an error";
    return st;
  }
  st.processed = n;
  st.code = r;
  return st;
}

namespace {

// The samples of a vector, copied into a block.
std::function<void(std::size_t, std::size_t, att_sample *)> copy_from(const std::vector<att_sample> &samples) {
  return [&samples](std::size_t i, std::size_t n, att_sample *to) {
    std::memcpy(to, &samples[i], n * sizeof(att_sample));
  };
}

}  // namespace

FilterInstance::RunStatus FilterInstance::run(const std::vector<att_sample> &samples, std::vector<att_output> &outputs,
                                              std::size_t block, double timeout_s) {
  outputs.assign(samples.size(), make_output());
  return run_blocks(
      samples.size(), copy_from(samples), block, timeout_s, [&](std::size_t i, std::size_t) { return &outputs[i]; },
      [](std::size_t, std::size_t) {});
}

namespace {

// run_each's outputs: one block's, reused.
struct OutputBuffer {
  std::vector<att_output> out;
  att_output *block(std::size_t n) {
    if (out.size() < n) out.resize(n);
    std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n), make_output());
    return out.data();
  }
};

}  // namespace

FilterInstance::RunStatus FilterInstance::run_each(const std::vector<att_sample> &samples, const OutputBlock &each,
                                                   std::size_t block, double timeout_s) {
  OutputBuffer buffer;
  return run_blocks(
      samples.size(), copy_from(samples), block, timeout_s, [&](std::size_t, std::size_t n) { return buffer.block(n); },
      [&](std::size_t i, std::size_t n) { each(i, buffer.out.data(), n); });
}

FilterInstance::RunStatus FilterInstance::run_each(const SampleSource &source, const OutputBlock &each,
                                                   std::size_t block, double timeout_s) {
  OutputBuffer buffer;  // the samples are unpacked into the read-only block itself
  return run_blocks(
      source.size(), [&](std::size_t i, std::size_t n, att_sample *to) { source.read(i, n, to, nullptr); }, block,
      timeout_s, [&](std::size_t, std::size_t n) { return buffer.block(n); },
      [&](std::size_t i, std::size_t n) { each(i, buffer.out.data(), n); });
}

FilterInstance::RunStatus FilterInstance::run_blocks(
    std::size_t total, const SamplesInto &into, std::size_t block, double timeout_s,
    const std::function<att_output *(std::size_t, std::size_t)> &out_for,
    const std::function<void(std::size_t, std::size_t)> &done) {
  if (block == 0) block = 1;
  // A non-causal filter's output depends on the later samples of its call: it gets them all in one.
  if (entry_.desc->capabilities & ATT_CAP_NON_CAUSAL) {
    if (total > UINT32_MAX) {
      RunStatus st;
      st.ok = false;
      st.code = ATT_E_INVALID_ARG;
      st.message = std::string(entry_.desc->id) + ": a non-causal filter takes the recording in one call, and " +
                   std::to_string(total) + " samples are more than one update_batch() call can hold";
      return st;
    }
    block = std::max<std::size_t>(total, 1);
  }
  const std::size_t n_block = std::min(block, std::max<std::size_t>(total, 1));
  ReadOnlySamples input(n_block);  // the plugin reads each block from a read-only copy
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t i = 0;
  RunStatus st;
  while (i < total) {
    const std::size_t n = std::min(block, total - i);
    const att_sample *in = input.load_with(n, entry_.desc->id, [&](att_sample *to) { into(i, n, to); });
    st = run_block(in, n, out_for(i, n), i);
    input.done();
    st.processed += i;
    if (!st.ok) return st;
    done(i, n);
    i += n;
    if (timeout_s > 0 && i < total &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      st.ok = false;
      st.processed = i;
      st.code = ATT_E_INTERNAL;
      att_sample next = make_sample(0);
      into(i, 1, &next);
      st.message = std::string(entry_.desc->id) + ": " + at_sample(i, next) + ": exceeded the time limit of " +
                   std::to_string(timeout_s) + " s";
      return st;
    }
  }
  st.processed = total;
  return st;
}

}  // namespace attitude
