// The reference vectors of a place and date, as the smartphone benchmark gives them to the filters
// (docs/benchmark-protocol.md sections 3.1-3.2), and the declination rotation between its two earth frames.
//
// Frames. Both are ENU (x East, y North, z Up); they differ by the declination D (east positive):
// - true-north ENU: the room/mocap frame and the frame results are scored in;
// - magnetic-north ENU: y along the horizontal geomagnetic field. The benchmark's filters run in it, with
//     m_ref = [0, H, -Z] uT        (H horizontal intensity, Z the downward component, WMM)
//     a_ref = [0, 0, g] m/s^2      (specific force at rest points up).
// Magnetic north lies D east of true north, i.e. at Rz(-D) y_hat in true-north ENU, so a vector v_M in the
// magnetic frame is v_T = Rz(-D) v_M in the true frame, and an attitude q_mag (q_world_from_body, world
// = magnetic-north ENU) becomes
//     q_true = q_z(-D) (x) q_mag.
// Check: Rz(-D) [0, H, -Z] = [H sin D, H cos D, -Z] = [Y, X, -Z], the true-north ENU field. The benchmark
// writes the same rotation as q_TrueToMagnetic = dcm2quat(rotz(-D)) (its dcm2quat returns the conjugate
// of the rotation-matrix convention used here).
#pragma once

#include <attitude/core/rotation.hpp>
#include <attitude/plugin.h>
#include <attitude/sensors/gravity.hpp>
#include <attitude/sensors/wmm.hpp>

#include <string>

namespace attitude {

struct EarthReference {
  GeodeticPoint point;
  double decimal_year = 0;
  std::string model;                  // WMM model name, e.g. "WMM-2015"
  std::string model_file;             // the coefficient file it was read from (WmmModel::source)
  GeomagneticField field;             // nT (X north, Y east, Z down)
  double gravity = 0;                 // m/s^2
  double declination_rad = 0;         // D, east positive
  Vec3 mag_true_enu_uT{0, 0, 0};      // [Y, X, -Z] / 1000: the field in true-north ENU, uT
  Vec3 mag_ref_uT{0, 0, 0};           // [0, H, -Z] / 1000: the field in magnetic-north ENU, uT
  Vec3 acc_ref{0, 0, 0};              // [0, 0, g]
};

// The reference at `point` and `decimal_year` from `model` (errors of wmm_field propagate) and the gravity
// formula `gravity`.
EarthReference earth_reference(const WmmModel &model, const GeodeticPoint &point, double decimal_year,
                               GravityModel gravity = GravityModel::benchmark);

// q_z(-D): the rotation from magnetic-north ENU to true-north ENU (v_T = R v_M).
Quat true_from_magnetic(double declination_rad);
// q_true = q_z(-D) (x) q_mag, and its inverse q_mag = q_z(+D) (x) q_true. NaN quaternions stay NaN.
Quat to_true_north(const Quat &q_mag, double declination_rad);
Quat to_magnetic_north(const Quat &q_true, double declination_rad);

// An att_init_info carrying the reference field and gravity of `ref` in the magnetic-north frame
// (ATT_I_MAG_REF | ATT_I_GRAVITY), for filters that run in it.
att_init_info init_info_magnetic_frame(const EarthReference &ref);

// The benchmark's place and date: Inria Grenoble, 45.187778 N, 5.726945 E, 200 m above the ellipsoid,
// 2016-05-31 (docs/benchmark-protocol.md 3.2). The reference values published with it (X = 22774.81,
// Y = 586.47, Z = 41173.01 nT; m_ref = [0, 22.78236, -41.17301] uT) are reproduced by WMM2015 at
// t = 2016 + 151/365 = 2016.41370 (days since 1 January over a 365-day year); a calendar decimal year
// (decimal_year(2016, 5, 31) = 2016 + 151/366, as MATLAB's decyear) gives a field 0.05 nT away and a
// declination 0.0001 deg away, far below anything an attitude filter resolves. tyrex_decimal_year() is the
// former, so that the published vectors come out to their last digit.
GeodeticPoint tyrex_location();
double tyrex_decimal_year();
// earth_reference(WMM model of `wmm_folder` valid at that date, tyrex_location(), tyrex_decimal_year(),
// benchmark gravity).
EarthReference tyrex_reference(const std::string &wmm_folder);

}  // namespace attitude
