// An owned instance of a plugin filter, used through the C ABI only: the one owner of a plugin instance for
// the runner and the C host library (libattitude_host) alike, with one robustness policy (the v1 slots
// checked at creation, parameters checked against their descriptor, outputs checked and guarded).
#pragma once

#include <attitude/core/error.hpp>
#include <attitude/core/recording.hpp>
#include <attitude/core/sample_source.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/plugin.h>

#include <functional>
#include <string>
#include <vector>

namespace attitude {

// A failed call on a plugin instance: the message names the filter and what failed, code() is the ABI's
// result code (the plugin's own, or the one the host's check stands for).
class InstanceError : public Error {
 public:
  InstanceError(att_result code, const std::string &message) : Error(message), code_(code) {}
  att_result code() const { return code_; }

 private:
  att_result code_;
};

class FilterInstance {
 public:
  // Creates an instance; throws InstanceError "<filter id>: create failed (<code>): <plugin's message>", or
  // (ATT_E_INTERNAL) when the plugin's instance table lacks a v1 function.
  explicit FilterInstance(const FilterEntry &entry, uint32_t world_frame = ATT_FRAME_ENU, double nominal_rate_hz = 0.0);
  ~FilterInstance();
  FilterInstance(FilterInstance &&o) noexcept;
  FilterInstance &operator=(FilterInstance &&) = delete;
  FilterInstance(const FilterInstance &) = delete;
  FilterInstance &operator=(const FilterInstance &) = delete;

  const att_filter_desc &desc() const { return *entry_.desc; }
  const FilterEntry &entry() const { return entry_; }
  att_filter *raw() { return f_; }
  std::string last_error() const;

  // The descriptor of parameter `key`, or nullptr.
  const att_param_desc *param(const std::string &key) const;
  // Checks the values against the descriptor (attitude/hosting/param_text.hpp), then gives them to the plugin.
  // Throws InstanceError "<filter id>: parameter '<key>': <why>": unknown key or wrong count
  // (ATT_E_INVALID_ARG), read-only, or not a runtime parameter after the first initialize (ATT_E_BAD_STATE),
  // a value not finite, not an integer or out of range (ATT_E_OUT_OF_RANGE), or refused by the plugin (its code).
  void set_param(const std::string &key, const std::vector<double> &values);
  void set_param(const att_param_desc &p, const double *values, uint32_t count);
  // Throws InstanceError (unknown key, or the plugin's code and message).
  std::vector<double> get_param(const std::string &key);

  // init may be NULL (self-initialisation from the data). Throws InstanceError with the plugin's code and message.
  void initialize(const att_init_info *init = nullptr);

  att_result update(const att_sample &s, att_output &out);
  // update() with run()'s guards: guard bytes after the output, an exception across the interface caught. On a
  // breach, `problem` says what happened and the result is ATT_E_INTERNAL.
  att_result guarded_update(const att_sample &s, att_output &out, std::string &problem);

  // Runs the samples through update_batch in blocks of `block` samples (update() per sample if the plugin
  // has no batch slot), writing one output per sample; a non-causal filter (ATT_CAP_NON_CAUSAL) gets them all
  // in one block, whatever `block` says. The outputs are checked on the host side: an
  // attitude that is not finite and unit, or a write past an output struct's size (guard bytes after each),
  // stops the run like an error from the plugin. With timeout_s > 0 the run also stops when it has taken
  // longer (checked between blocks).
  struct RunStatus {
    bool ok = true;
    std::size_t processed = 0;  // samples done before a failure (all of them when ok)
    std::string message;        // the failure, naming the sample and time
    att_result code = ATT_OK;   // the plugin's last result (a warning when ok), or ATT_E_INTERNAL for a
                                // host-side check (bad output, overflow, exception, time limit)
  };
  RunStatus run(const std::vector<att_sample> &samples, std::vector<att_output> &outputs, std::size_t block = 4096,
                double timeout_s = 0.0);
  // run() without the whole array of outputs: the same calls, blocks and checks, each block's outputs handed
  // to `each(first, out, n)` (outputs first..first+n of the recording) once the block has passed its checks,
  // and then reused. A long recording's outputs need not fit in memory (docs/streaming.md); a non-causal
  // filter still takes every sample in one call, so its block holds them all.
  using OutputBlock = std::function<void(std::size_t first, const att_output *out, std::size_t n)>;
  RunStatus run_each(const std::vector<att_sample> &samples, const OutputBlock &each, std::size_t block = 4096,
                     double timeout_s = 0.0);
  // The same over samples read from `source` block by block (a packed recording's, attitude/core/sample_source.hpp).
  RunStatus run_each(const SampleSource &source, const OutputBlock &each, std::size_t block = 4096,
                     double timeout_s = 0.0);

  // One block of run(): samples[0, n) into out[0, n) (outputs past `processed` are unspecified), with the same
  // checks; messages number the samples from `first_index`. Allocates only on a larger block than before
  // and on failure. kBatch uses update_batch when the plugin has it; kUpdate calls update() per sample, whose
  // warnings (e.g. ATT_W_SAMPLE_IGNORED) come back in `code` (update_batch reports none).
  enum class Calls { kBatch, kUpdate };
  RunStatus run_block(const att_sample *samples, std::size_t n, att_output *out, std::size_t first_index = 0,
                      Calls calls = Calls::kBatch);

 private:
  FilterEntry entry_;
  att_filter *f_ = nullptr;
  bool initialized_once_ = false;       // non-runtime parameters are frozen after the first initialize
  std::vector<unsigned char> scratch_;  // run_block's outputs, each followed by guard bytes
  // run() and run_each(): block i..i+n of the outputs goes to out_for(i, n), then to done(i, n) once checked.
  // The samples i..i+n are written by into(i, n, to), `total` of them.
  using SamplesInto = std::function<void(std::size_t, std::size_t, att_sample *)>;
  RunStatus run_blocks(std::size_t total, const SamplesInto &into, std::size_t block, double timeout_s,
                       const std::function<att_output *(std::size_t, std::size_t)> &out_for,
                       const std::function<void(std::size_t, std::size_t)> &done);
};

// The ABI's name of a result code, e.g. "ATT_E_OUT_OF_RANGE".
const char *result_name(att_result r);

}  // namespace attitude
