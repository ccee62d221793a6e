// What the BROAD readers share (broad.cpp, broad_packed.cpp): the checks of a row and the recording's info.
#pragma once

#include <attitude/core/recording.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace attitude::broad_detail {

// An IMU's sampling rate: 1 Hz to 10 kHz; throws Error "<what>: sampling rate ...".
void check_rate(double rate, const std::string &what);
// The ground truth of one row (unit within 1 %, normalised; NaN where none); throws Error "<where>: ...".
Quat truth_of(double w, double x, double y, double z, const std::string &where);
int64_t sample_time_ns(std::size_t i, double rate);
// The dataset's info (licence, citation) and the trial's group and condition from its name.
void set_info(Recording &r);

}  // namespace attitude::broad_detail
