// An owned instance of a plugin filter, used through the C ABI only.
#pragma once

#include <attitude/core/recording.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/plugin.h>

#include <string>
#include <vector>

namespace attitude {

class FilterInstance {
 public:
  // Creates an instance; throws Error "<filter id>: create: <plugin's message>".
  explicit FilterInstance(const FilterEntry &entry, uint32_t world_frame = ATT_FRAME_ENU, double nominal_rate_hz = 0.0);
  ~FilterInstance();
  FilterInstance(FilterInstance &&o) noexcept;
  FilterInstance &operator=(FilterInstance &&) = delete;
  FilterInstance(const FilterInstance &) = delete;
  FilterInstance &operator=(const FilterInstance &) = delete;

  const att_filter_desc &desc() const { return *entry_.desc; }
  att_filter *raw() { return f_; }
  std::string last_error() const;

  // The descriptor of parameter `key`, or nullptr.
  const att_param_desc *param(const std::string &key) const;
  // Throws Error "<filter id>: parameter '<key>': <why>" (unknown key, wrong count, rejected value).
  void set_param(const std::string &key, const std::vector<double> &values);
  std::vector<double> get_param(const std::string &key);

  // init may be NULL (self-initialisation from the data). Throws Error with the plugin's message.
  void initialize(const att_init_info *init = nullptr);

  att_result update(const att_sample &s, att_output &out);
  // update() with run()'s guards: guard bytes after the output, an exception across the interface caught. On a
  // breach, `problem` says what happened and the result is ATT_E_INTERNAL.
  att_result guarded_update(const att_sample &s, att_output &out, std::string &problem);

  // Runs the samples through update_batch in blocks of `block` samples (update() per sample if the plugin
  // has no batch slot), writing one output per sample. The outputs are checked on the host side: an
  // attitude that is not finite and unit, or a write past an output struct's size (guard bytes after each),
  // stops the run like an error from the plugin. With timeout_s > 0 the run also stops when it has taken
  // longer (checked between blocks).
  struct RunStatus {
    bool ok = true;
    std::size_t processed = 0;  // samples done before a failure (all of them when ok)
    std::string message;        // the failure, naming the sample and time
  };
  RunStatus run(const std::vector<att_sample> &samples, std::vector<att_output> &outputs, std::size_t block = 4096,
                double timeout_s = 0.0);

 private:
  FilterEntry entry_;
  att_filter *f_ = nullptr;
};

// The ABI's name of a result code, e.g. "ATT_E_OUT_OF_RANGE".
const char *result_name(att_result r);

}  // namespace attitude
