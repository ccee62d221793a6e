// The hostile sample kinds of the hostile-inputs and realtime checks: each alters one normal sample.
#pragma once

#include <attitude/plugin.h>

#include <limits>

namespace attitude::check_detail {

struct Hostile {
  const char *name;
  void (*apply)(att_sample &s);
};
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline const Hostile kHostile[] = {
    {"gyro.x NaN", [](att_sample &s) { s.gyro.x = kNaN; }},
    {"gyro +Inf",
     [](att_sample &s) {
       s.gyro = {kInf, kInf, kInf};
     }},
    {"gyro 1e300",
     [](att_sample &s) {
       s.gyro = {1e300, -1e300, 1e300};
     }},
    {"gyro 1e150",
     [](att_sample &s) {
       s.gyro = {-1e150, 1e150, 1e150};
     }},
    {"gyro 1e6 rad/s",
     [](att_sample &s) {
       s.gyro = {0.0, 0.0, 1e6};
     }},
    {"gyro subnormal",
     [](att_sample &s) {
       s.gyro = {4.9e-324, -4.9e-324, 1e-310};
     }},
    {"accel.y NaN", [](att_sample &s) { s.accel.y = kNaN; }},
    {"accel -Inf",
     [](att_sample &s) {
       s.accel = {-kInf, -kInf, -kInf};
     }},
    {"accel zero",
     [](att_sample &s) {
       s.accel = {0.0, 0.0, 0.0};
     }},
    {"accel 1e300",
     [](att_sample &s) {
       s.accel = {1e300, 1e300, -1e300};
     }},
    {"accel 1e150",
     [](att_sample &s) {
       s.accel = {1e150, -1e150, 1e150};
     }},
    {"accel 1e-300",
     [](att_sample &s) {
       s.accel = {1e-300, 0.0, 1e-300};
     }},
    {"accel subnormal",
     [](att_sample &s) {
       s.accel = {0.0, 0.0, 4.9e-324};
     }},
    {"mag.z NaN", [](att_sample &s) { s.mag.z = kNaN; }},
    {"mag +Inf",
     [](att_sample &s) {
       s.mag = {kInf, 0.0, 0.0};
     }},
    {"mag zero",
     [](att_sample &s) {
       s.mag = {0.0, 0.0, 0.0};
     }},
    {"mag 1e300",
     [](att_sample &s) {
       s.mag = {-1e300, 1e300, 1e300};
     }},
    {"mag 1e-300",
     [](att_sample &s) {
       s.mag = {0.0, 1e-300, 0.0};
     }},
    {"mag parallel to accel",
     [](att_sample &s) {
       s.mag = {s.accel.x * 5.0, s.accel.y * 5.0, s.accel.z * 5.0};
     }},
    {"all sensors NaN",
     [](att_sample &s) {
       s.gyro = s.accel = s.mag = {kNaN, kNaN, kNaN};
     }},
    {"all sensors zero",
     [](att_sample &s) {
       s.gyro = s.accel = s.mag = {0.0, 0.0, 0.0};
     }},
    {"nothing flagged, NaN fields",
     [](att_sample &s) {
       s.valid = 0;
       s.gyro = s.accel = s.mag = {kNaN, kNaN, kNaN};
       s.device_q = {kNaN, kNaN, kNaN, kNaN};
     }},
    {"gyro only, NaN in unflagged fields",
     [](att_sample &s) {
       s.valid = ATT_S_GYRO;
       s.accel = s.mag = {kNaN, kNaN, kNaN};
       s.device_q = {kNaN, 0.0, 0.0, 0.0};
     }},
    {"device attitude NaN",
     [](att_sample &s) {
       s.device_q = {kNaN, kNaN, kNaN, kNaN};
     }},
    {"device attitude zero",
     [](att_sample &s) {
       s.device_q = {0.0, 0.0, 0.0, 0.0};
     }},
    {"device attitude not unit",
     [](att_sample &s) {
       s.device_q = {2.0, 0.0, 0.0, 0.0};
     }},
    {"device attitude 1e300",
     [](att_sample &s) {
       s.device_q = {1e300, 1e300, 0.0, 0.0};
     }},
    {"QSF flags on a NaN sample",
     [](att_sample &s) {
       s.valid |= ATT_S_QSF_KNOWN | ATT_S_QSF_ACC | ATT_S_QSF_MAG;
       s.accel = s.mag = {kNaN, kNaN, kNaN};
     }},
    {"time step 1e6 s", [](att_sample &s) { s.t_ns += 1000000000000000LL; }},
    {"time step 1 ns", [](att_sample &) {}},  // handled by the caller (placed 1 ns after the previous sample)
};

}  // namespace attitude::check_detail
