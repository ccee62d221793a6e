// Helpers shared by the calibration sources (not installed).
#pragma once

#include <attitude/core/number_text.hpp>
#include <attitude/core/stream.hpp>
#include <cstddef>
#include <string>

namespace attitude::calibration_detail {

// The stream's name, or `fallback` if it has none.
std::string stream_name(const Vec3Stream &s, const char *fallback);

// Throws Error "<name>: ..." unless t and v have the same size, at least `min_samples` samples, every time
// and value is finite, and (if `increasing`) the times strictly increase.
void check_stream(const Vec3Stream &s, const char *fallback_name, std::size_t min_samples, bool increasing = true);

// Mean sample spacing: the mean of the successive differences (MATLAB mean(diff(t))).
double mean_dt(const Vec3Stream &s);

}  // namespace attitude::calibration_detail
