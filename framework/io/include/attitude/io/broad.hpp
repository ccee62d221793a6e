// Readers for BROAD (Laidig et al., "BROAD - A Benchmark for Robust Inertial Orientation Estimation",
// Data 6(7) 72, 2021; CC BY 4.0): the native MATLAB files and the CSV + .meta.json copy.
//
// Native .mat variables: imu_gyr, imu_acc, imu_mag (N x 3, double; rad/s, m/s^2, uT), opt_quat (N x 4,
// scalar first, NaN where the markers were occluded), movement (N, 0/1), sampling_rate (scalar, Hz).
// The samples get t_ns = round(i * 1e9 / sampling_rate); every sample carries gyro, accel and mag; the
// ground truth is q_ENU_from_sensor; the score mask is the movement phase. Any missing variable, wrong
// shape or type, non-finite or non-positive rate, non-finite IMU value or unreadable file is an Error
// naming the file and the variable.
#pragma once

#include <attitude/core/recording.hpp>

#include <string>

namespace attitude {

Recording read_broad_mat(const std::string &path);
// The same recording with its samples and ground truth packed (Recording::stream; docs/streaming.md): read
// column by column, never whole. A file that is not plainly well-formed is read by read_broad_mat, so the
// errors are the same.
Recording read_broad_mat_packed(const std::string &path);

// CSV with header t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz and the sidecar <stem>.meta.json (sampling rate
// and half-open movement intervals in samples). Errors name the file and line.
Recording read_broad_csv(const std::string &path);

// Either of the above by extension (.mat or .csv).
Recording read_broad(const std::string &path);

}  // namespace attitude
