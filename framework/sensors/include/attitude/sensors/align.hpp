// Time alignment (remove_sign_jumps and mark_bad_interval, for quaternion streams, are in core/stream.hpp):
// sensor streams on their own clocks -> one uniform grid; ground truth -> estimate times.
//
// Conventions (every offset states its sign):
//   - A phone -> mocap time offset tau (timeAlignment.txt) means t_mocap = t_phone + tau: phone times are
//     shifted by +tau before anything is compared with the ground truth.
//   - Grids follow MATLAB's colon operator first:1/f:last: first + k/f for k = 0 .. floor((last - first) f),
//     with a tolerance of a few ulps so that an end point on the grid is kept.
#pragma once

#include <attitude/core/rotation.hpp>
#include <attitude/core/stream.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace attitude {

// The span every stream covers: from the latest first timestamp to the earliest last one. Throws Error if
// a stream is empty or the spans do not overlap.
struct Span {
  double first = 0, last = 0;
};
Span common_span(const std::vector<const Vec3Stream *> &streams);

// first, first + 1/f, ... <= last (MATLAB colon semantics).
std::vector<double> uniform_grid(double first, double last, double rate_hz);

// Zero-order hold ("previous" value, MATLAB interp1(..., 'previous')): the value of the last sample at or
// before each grid time. A grid time before the stream's first sample gets NaN, and so does one whose
// last sample is older than max_age_s (> 0; a gap in the stream, or a sensor that stopped): *stale counts them.
std::vector<Vec3> hold(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s = 0.0,
                       std::size_t *stale = nullptr);

// Per grid time, 1 where its last sample at or before it is the same sample as the previous grid time's: no
// new reading since, so hold() repeats (and extrapolate_linear() extrapolates) an older one. 0 at the first
// grid time and wherever there is no sample yet. The host passes it on as the ATT_S_*_HELD bits.
std::vector<uint8_t> held_mask(const Vec3Stream &s, const std::vector<double> &grid);

// How many grid times have a last sample older than max_age_s (> 0) in s: the samples hold() would drop.
std::size_t count_stale(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s);

// Causal linear extrapolation from the last two samples at or before each grid time (the seed paper's
// handling of the slower magnetometer); the first sample alone is held. max_age_s and stale as hold().
std::vector<Vec3> extrapolate_linear(const Vec3Stream &s, const std::vector<double> &grid, double max_age_s = 0.0,
                                     std::size_t *stale = nullptr);

// Ground truth at arbitrary times by slerp between consecutive frames (t_ref strictly increasing, NaN
// quaternions = bad frames). A time beyond the last frame (or before the first) extrapolates the last (first)
// segment by at most max_extrapolation_s; further out it gets NaN (< 0: the length of that segment, i.e.
// one frame period; the benchmark's window ends one such period after its last frame). A time within
// (t_ref[k-1], t_ref[k+1]) of a bad frame k gets NaN, as does any time when fewer than two frames exist.
std::vector<Quat> slerp_truth(const QuatStream &truth, const std::vector<double> &times, double max_extrapolation_s = -1.0);

}  // namespace attitude
