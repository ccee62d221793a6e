// Samples kept outside a Recording's vectors, read back in blocks: a long recording's samples and ground
// truth held packed (a 2-hour BROAD recording's att_sample array alone would be 280 MB; docs/streaming.md).
#pragma once

#include <attitude/plugin.h>

#include <attitude/core/rotation.hpp>
#include <cstddef>

namespace attitude {

struct Recording;

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual std::size_t size() const = 0;
  virtual bool has_truth() const = 0;
  // Samples [first, first + n) into samples[0, n) and, when truth is not null (and has_truth()), their ground
  // truth into truth[0, n): bitwise what the recording's vectors would hold. Thread-safe; first + n <= size().
  virtual void read(std::size_t first, std::size_t n, att_sample *samples, Quat *truth) const = 0;
};

// The recording with its samples and ground truth in its vectors (a copy of r when r has no source).
Recording materialized(const Recording &r);

}  // namespace attitude
