#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/core/recording.hpp>

#include <cstring>

namespace attitude {

att_sample make_sample(int64_t t_ns) {
  att_sample s;
  std::memset(&s, 0, sizeof s);
  s.hdr.type = ATT_T_SAMPLE;
  s.hdr.size = sizeof(att_sample);
  s.t_ns = t_ns;
  return s;
}

void check_recording(const Recording &r) {
  const std::size_t n = r.size();
  if (r.stream && (!r.samples.empty() || !r.truth.empty()))
    throw Error(r.name + ": samples both packed and in the recording's vectors");
  if (!r.truth.empty() && r.truth.size() != n)
    throw Error(r.name + ": " + std::to_string(r.truth.size()) + " ground-truth rows for " + std::to_string(n) +
                " samples");
  if (!r.score_mask.empty() && r.score_mask.size() != n)
    throw Error(r.name + ": score mask of " + std::to_string(r.score_mask.size()) + " for " + std::to_string(n) +
                " samples");
  if (!r.step_s.empty() && r.step_s.size() != n)
    throw Error(r.name + ": " + std::to_string(r.step_s.size()) + " step durations for " + std::to_string(n) +
                " samples");
  if (!r.truth_norm.empty() && r.truth_norm.size() != n)
    throw Error(r.name + ": " + std::to_string(r.truth_norm.size()) + " truth norms for " + std::to_string(n) +
                " samples");
  if (r.stream) {  // its times, block by block
    std::vector<att_sample> block(std::min<std::size_t>(n, 4096));
    int64_t last = 0;
    for (std::size_t i = 0; i < n; i += block.size()) {
      const std::size_t len = std::min(block.size(), n - i);
      r.stream->read(i, len, block.data(), nullptr);
      for (std::size_t k = 0; k < len; ++k) {
        if (i + k > 0 && block[k].t_ns <= last)
          throw Error(r.name + ": sample " + std::to_string(i + k) + ": time does not increase");
        last = block[k].t_ns;
      }
    }
    return;
  }
  for (std::size_t i = 1; i < n; ++i)
    if (r.samples[i].t_ns <= r.samples[i - 1].t_ns)
      throw Error(r.name + ": sample " + std::to_string(i) + ": time does not increase");
}

att_output make_output() {
  att_output o;
  std::memset(&o, 0, sizeof o);
  o.hdr.type = ATT_T_OUTPUT;
  o.hdr.size = sizeof o;
  return o;
}

att_init_info make_init_info() {
  att_init_info i;
  std::memset(&i, 0, sizeof i);
  i.hdr.type = ATT_T_INIT_INFO;
  i.hdr.size = sizeof i;
  return i;
}

}  // namespace attitude
