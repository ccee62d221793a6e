// Reference vectors and the declination rotation (see earth_reference.hpp for the frames and signs).
#include <attitude/core/recording.hpp>
#include <attitude/sensors/earth_reference.hpp>

#include <cmath>

namespace attitude {

EarthReference earth_reference(const WmmModel &model, const GeodeticPoint &point, double t, GravityModel gravity) {
  EarthReference r;
  r.point = point;
  r.decimal_year = t;
  r.model = model.name;
  r.model_file = model.source;
  r.field = wmm_field(model, point, t);
  r.gravity = normal_gravity(gravity, point.latitude_deg, point.height_m);
  r.declination_rad = std::atan2(r.field.y, r.field.x);
  r.mag_true_enu_uT = Vec3(r.field.y, r.field.x, -r.field.z) / 1000.0;
  r.mag_ref_uT = Vec3(0.0, r.field.h, -r.field.z) / 1000.0;
  r.acc_ref = Vec3(0.0, 0.0, r.gravity);
  return r;
}

Quat true_from_magnetic(double declination_rad) { return rot_z(-declination_rad); }

Quat to_true_north(const Quat &q_mag, double declination_rad) {
  if (!is_finite(q_mag)) return nan_quat();
  return true_from_magnetic(declination_rad) * q_mag;
}

Quat to_magnetic_north(const Quat &q_true, double declination_rad) {
  if (!is_finite(q_true)) return nan_quat();
  return rot_z(declination_rad) * q_true;
}

att_init_info init_info_magnetic_frame(const EarthReference &ref) {
  att_init_info info = make_init_info();
  info.valid = ATT_I_MAG_REF | ATT_I_GRAVITY;
  info.q0 = {1.0, 0.0, 0.0, 0.0};
  info.mag_ref = to_att(ref.mag_ref_uT);
  info.gravity = ref.gravity;
  return info;
}

GeodeticPoint tyrex_location() { return {45.187778, 5.726945, 200.0}; }

double tyrex_decimal_year() { return 2016.0 + 151.0 / 365.0; }

EarthReference tyrex_reference(const std::string &wmm_folder) {
  const double t = tyrex_decimal_year();
  return earth_reference(select_wmm_model(wmm_folder, t), tyrex_location(), t, GravityModel::benchmark);
}

}  // namespace attitude
