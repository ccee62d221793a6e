#include <attitude/core/recording.hpp>
#include <attitude/core/sample_source.hpp>

namespace attitude {

Recording materialized(const Recording &r) {
  Recording m = r;
  if (!r.stream) return m;
  m.stream.reset();
  m.samples.resize(r.size());
  if (r.has_truth()) m.truth.resize(r.size());
  r.stream->read(0, r.size(), m.samples.data(), r.has_truth() ? m.truth.data() : nullptr);
  return m;
}

}  // namespace attitude
