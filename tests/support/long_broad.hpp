// A long BROAD recording for the memory benchmark and test: a real trial's samples tiled end to end,
// written as a compressed MATLAB level-5 file of BROAD's layout (the variables the BROAD reader reads).
//
// The data is BROAD's (D. Laidig, M. Caruso, A. Cereatti, T. Seel, "BROAD - A Benchmark for Robust Inertial
// Orientation Estimation", Data 6(7), 72, 2021, https://doi.org/10.3390/data6070072), licensed CC BY 4.0:
// the file written gets a README beside it that says so and what was changed.
#pragma once

#include <cstddef>
#include <string>

namespace attitude::bench {

// Writes `out` (.mat, zlib-compressed) holding the trial at `source` repeated `repeats` times: imu_gyr,
// imu_acc, imu_mag, opt_quat and movement tiled, sampling_rate kept; and `out` with the extension
// .README.txt beside it (the citation, the licence, what was changed). Returns the number of samples.
// Throws attitude::Error naming the file on failure.
std::size_t write_long_broad(const std::string &source, const std::string &out, std::size_t repeats);

// The repeats that make `source` last at least `seconds`.
std::size_t repeats_for(const std::string &source, double seconds);

}  // namespace attitude::bench
