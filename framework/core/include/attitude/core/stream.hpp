// A sensor stream on its own clock: what readers produce before alignment onto a common grid.
#pragma once

#include <attitude/core/rotation.hpp>

#include <string>
#include <vector>

namespace attitude {

// Samples of a 3-axis sensor: t[i] in seconds (strictly increasing), v[i] in the sensor's unit.
struct Vec3Stream {
  std::string name;  // e.g. "accelerometer" (used in messages)
  std::vector<double> t;
  std::vector<Vec3> v;
  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
};

// Attitude samples (e.g. the phone's own attitude, or motion capture): q[i] = q_world_from_body, NaN
// components where the value is unknown.
struct QuatStream {
  std::string name;
  std::vector<double> t;
  std::vector<Quat> q;
  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
};

// Makes consecutive quaternions lie in the same hemisphere (q and -q are the same attitude): flips q_i when
// |q_i - q_{i-1}| > 1, as the benchmark does. NaN entries are kept and do not break the chain.
void remove_sign_jumps(std::vector<Quat> &q);

// Marks as bad (sets to NaN) every frame from the first with t >= start to the first with t >= end,
// inclusive (the benchmark's hand-listed bad intervals).
void mark_bad_interval(QuatStream &truth, double start, double end);

}  // namespace attitude
