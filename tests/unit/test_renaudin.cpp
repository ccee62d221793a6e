// Renaudin (MAGYQ) through the ABI on synthetic data with exactly known attitude.
//
// Several bounds below come from the steady-state Kalman loop of the attitude part of the filter, which the
// plugin's equations make exact: in world axes the error dphi (q_true = exp(dphi/2) (x) q) is a random walk
// with per-step variance q = 4 sin^2(sigma_g dt / 2) (the gyro-quaternion noise Q_w mapped by M(q)), observed
// per sample by the unit gravity u = e_z with noise sigma_a and the unit field m with noise sigma_m through
// H = -[v]x, i.e. information L = (I - u u^T)/sigma_a^2 + (I - m m^T)/sigma_m^2. attitude_loop() iterates that
// 3x3 Riccati recursion (P- = P + q I, P+ = (P-^-1 + L)^-1) to its steady state; the error then decays per
// sample by A = P+ (P-)^-1, whose largest eigenvalue gives the slowest time constant tau.
#include <Eigen/Eigenvalues>
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <deque>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Vec3 kMagWorld(0.0, 22.78236, -41.17301);  // SyntheticSpec's default field, uT (ENU)

Quat axis_angle(double deg, const Vec3 &axis) {
  return Quat(Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()));
}

double t_of(const Recording &r, std::size_t i) {
  return static_cast<double>(r.samples[i].t_ns) * 1e-9;
}

// First time (s) after which the error stays below `deg` until the end; infinity if never.
double settle_time(const std::vector<Quat> &est, const Recording &r, double deg) {
  double t = 0.0;
  bool inside = false;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const bool ok = angle_deg(est[i], r.truth[i]) < deg;
    if (ok && !inside) t = t_of(r, i);
    inside = ok;
  }
  return inside ? t : INFINITY;
}

double max_error_after(const std::vector<Quat> &est, const Recording &r, double t0) {
  double m = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    if (t_of(r, i) >= t0) m = std::max(m, angle_deg(est[i], r.truth[i]));
  return m;
}

// Distance between two attitudes as unit quaternions, min(|q1 - q2|, |q1 + q2|): half the angle for small
// angles, and unlike the QAD's acos it resolves differences down to rounding (acos(1 - e) loses half the digits).
double qdist(const Quat &a, const Quat &b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

att_init_info init_mag_ref(const Vec3 &m) {
  att_init_info i = make_init_info();
  i.valid = ATT_I_MAG_REF;
  i.mag_ref = to_att(m);
  return i;
}

struct Loop {
  Mat3 P_minus, P_plus, A;
  double tau;  // s, slowest error time constant
};

// The steady-state attitude loop described at the top of the file.
Loop attitude_loop(double sa, double sm, double sg, double dt) {
  const Vec3 u = Vec3::UnitZ(), m = kMagWorld.normalized();
  const Mat3 I = Mat3::Identity();
  const Mat3 L = (I - u * u.transpose()) / (sa * sa) + (I - m * m.transpose()) / (sm * sm);
  const double q = 4 * std::pow(std::sin(0.5 * sg * dt), 2);
  Loop l;
  Mat3 P = 0.04 * I;
  for (int k = 0; k < 1000000; ++k) {
    l.P_minus = P + q * I;
    l.P_plus = (l.P_minus.inverse() + L).inverse();
    const double change = (l.P_plus - P).norm();
    P = l.P_plus;
    if (change < 1e-16) break;
  }
  l.A = l.P_plus * l.P_minus.inverse();
  const double lmax = Eigen::EigenSolver<Mat3>(l.A).eigenvalues().real().maxCoeff();
  l.tau = -dt / std::log(lmax);
  return l;
}

// 3-D RMS attitude error of that loop driven by white sensor noise: gyro sd (rad/s) as a random walk of
// (sd dt)^2 per step, accelerometer sd (m/s^2) and magnetometer sd (uT) as tangent noise of the unit
// vectors, (sd/|v|)^2 (I - v v^T), through the gain K = P+ H^T R^-1: e+ = A (e + w) + P+ sum_j [v_j]x n_j / s_j^2.
double noise_rms(const Loop &l, double sa, double sm, double dt, double gyro_sd, double acc_sd, double mag_sd) {
  const Vec3 u = Vec3::UnitZ(), m = kMagWorld.normalized();
  const Mat3 I = Mat3::Identity();
  const double ea = acc_sd / 9.80665, em = mag_sd / kMagWorld.norm();
  const Mat3 N =
      l.P_plus *
      ((I - u * u.transpose()) * (ea * ea) / std::pow(sa, 4) + (I - m * m.transpose()) * (em * em) / std::pow(sm, 4)) *
      l.P_plus;
  const Mat3 Qa = std::pow(gyro_sd * dt, 2) * I;
  Mat3 C = Mat3::Zero();
  for (int k = 0; k < 200000; ++k) C = l.A * (C + Qa) * l.A.transpose() + N;
  return std::sqrt(C.trace());
}

// The paper model's default noises (Choukroun's, seed paper section IV) and the benchmark model's.
constexpr double kPaperSa = 0.3, kPaperSm = 0.3, kPaperSg = 0.5;
constexpr double kBenchSa = 0.5, kBenchSm = 0.8, kBenchSg = 0.3;

}  // namespace

// Static convergence from 90° wrong starts, for the attitude loop alone (bias states off, so the loop is the
// first-order one above). At a large error theta the gravity/field residual turns the estimate at a rate
// proportional to sin(theta) (the residual's component across the reference), so theta' = -sin(theta)/tau and
// tan(theta/2) = tan(theta0/2) exp(-t/tau): 90° -> 1° takes ln(tan 45° / tan 0.5°) tau = 4.74 tau. P starts at
// P0 = 0.01 I4 (0.04 rad^2, above the steady state) and only decreases towards it, so the gain is never below the
// steady-state one and 4.74 tau is an upper bound: 8.1 s for the paper's noises (tau = 1.70 s, the slowest mode
// being the heading, seen only through the field's horizontal part), 30 s for the benchmark's (tau = 6.3 s).
// Noise-free data: once there, the error keeps decreasing (below 0.01° ten tau later).
TEST_CASE("renaudin converges from 90 degree wrong starts on static data within 4.74 tau", "[renaudin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.4, 0.1, -0.2);
  spec.duration_s = 100;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  struct Case {
    const char *model;
    double sa, sm, sg;
  };
  for (const Case &c : {Case{"paper", kPaperSa, kPaperSm, kPaperSg}, Case{"benchmark", kBenchSa, kBenchSm, kBenchSg}}) {
    const Loop l = attitude_loop(c.sa, c.sm, c.sg, dt);
    const double bound = std::log(1.0 / std::tan(0.5 * kPi / 180)) * l.tau;
    for (const Vec3 &axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitZ(), Vec3(1, 1, 1)}) {
      INFO(c.model << " model, initial error 90 degrees about body axis " << axis.transpose());
      FilterInstance f = make_filter("renaudin", {{"gyro_bias_sigma0", 0.0}, {"acc_bias_sigma0", 0.0}});
      f.set_param("model", {std::string(c.model) == "paper" ? 0.0 : 1.0});
      const att_init_info init = init_with_attitude(r.truth[0] * axis_angle(90, axis));
      const auto est = run_filter(f, r, &init);
      const double t = settle_time(est, r, 1.0);
      INFO("below 1 degree after " << t << " s (tau " << l.tau << " s, bound " << bound << " s)");
      CHECK(t < bound);
      CHECK(max_error_after(est, r, bound + 10 * l.tau) < 0.01);
    }
  }
}

// With the paper's bias states (defaults) the loop has a second integrator. A 90° error is far outside the
// default P0 (0.01 I4, i.e. 11° per axis); given with a covariance that says so, (90°)^2 I, the first updates
// remove most of it at once (the gain is then near 1 along the error), and the part the bias state takes during
// the transient is unlearnt as the bias estimate converges: the error is below 1° within the attitude bound
// above plus the bias loop's 10% time T10 (4.4 s, see the bias test), and keeps decreasing (noise-free data: in
// the last second it is below a third of its largest value after that time, the bias error decaying as 1/t).
TEST_CASE("renaudin with the paper's defaults converges from a 90 degree wrong start", "[renaudin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-0.6, 0.1, 0.2);
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const Loop l = attitude_loop(kPaperSa, kPaperSm, kPaperSg, dt);
  const double p_ss = Eigen::SelfAdjointEigenSolver<Mat3>(l.P_minus).eigenvalues().maxCoeff();
  const double sb0 = 0.1;  // gyro_bias_sigma0 default
  const double a = 0.1 * sb0 * sb0, b = kPaperSg * kPaperSg * dt, c = 2 * p_ss;
  const double t10 = (b + std::sqrt(b * b + 4 * a * c)) / (2 * a);
  const double bound = std::log(1.0 / std::tan(0.5 * kPi / 180)) * l.tau + t10;
  for (const Vec3 &axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitZ(), Vec3(1, 1, 1)}) {
    INFO("initial error 90 degrees about body axis " << axis.transpose());
    FilterInstance f = make_filter("renaudin");
    att_init_info init = init_with_attitude(r.truth[0] * axis_angle(90, axis));
    init.valid |= ATT_I_COVARIANCE;
    const double v = std::pow(kPi / 2, 2);
    const double cov[9] = {v, 0, 0, 0, v, 0, 0, 0, v};
    std::copy(cov, cov + 9, init.cov0);
    const auto est = run_filter(f, r, &init);
    const double t = settle_time(est, r, 1.0);
    const double after = max_error_after(est, r, bound), last = max_error_after(est, r, spec.duration_s - 1);
    INFO("below 1 degree after " << t << " s (bound " << bound << " s); largest error after the bound " << after
                                 << " deg, in the last second " << last << " deg");
    CHECK(t < bound);
    CHECK(last < after / 3);
  }
}

// Noisy constant-rate and piecewise rotations, self-initialised (TRIAD from the first sample), with the field
// reference given. In world axes the information is the same whatever the body does, so the steady-state loop
// holds during any rotation; noise_rms() gives the 3-D RMS error the loop leaves from this data's noise (gyro
// 0.01 rad/s, accel 0.05 m/s^2, mag 0.5 uT at 100 Hz): 0.11° for the paper's noises. After the TRIAD start has
// settled (5 tau) the largest error must stay within 4 RMS (a 3-D Gaussian exceeds 4 RMS with probability
// 1e-10 per sample): the rotations add no error of their own (the gyro quaternion is exact for a rate held over
// the step). The default filter (bias states on) is held to the same bound: the estimated biases only add the
// bias estimate's own noise.
TEST_CASE("renaudin tracks noisy constant-rate and piecewise rotations", "[renaudin][filter]") {
  const double gsd = 0.01, asd = 0.05, msd = 0.5;
  std::vector<std::vector<RateSegment>> motions = {{{5, Vec3::Zero()}, {60, Vec3(0.3, -0.5, 0.8)}},
                                                   {{5, Vec3::Zero()},
                                                    {10, Vec3(0.3, -0.5, 0.8)},
                                                    {10, Vec3(-1.0, 0.4, 0.2)},
                                                    {5, Vec3::Zero()},
                                                    {10, Vec3(0.0, 0.0, 2.0)},
                                                    {10, Vec3(1.5, -1.0, 0.0)},
                                                    {10, Vec3(-0.2, 2.5, 0.4)}}};
  for (std::size_t k = 0; k < motions.size(); ++k) {
    SyntheticSpec spec;
    spec.q0 = from_euler_zyx(1.0, 0.3, 0.2);
    spec.segments = motions[k];
    spec.gyro_noise = gsd;
    spec.accel_noise = asd;
    spec.mag_noise = msd;
    spec.seed = 7 + k;
    const Recording r = synthesize(spec);
    const double dt = 1.0 / spec.rate_hz;
    const Loop l = attitude_loop(kPaperSa, kPaperSm, kPaperSg, dt);
    const double rms = noise_rms(l, kPaperSa, kPaperSm, dt, gsd, asd, msd) * kDeg;
    const att_init_info init = init_mag_ref(spec.mag_world);
    for (bool biases : {false, true}) {
      INFO("motion " << k << (biases ? ", default filter (bias states on)" : ", bias states off"));
      FilterInstance f = biases ? make_filter("renaudin")
                                : make_filter("renaudin", {{"gyro_bias_sigma0", 0.0}, {"acc_bias_sigma0", 0.0}});
      const auto est = run_filter(f, r, &init);
      const double e = max_error_after(est, r, 5 * l.tau);
      INFO("max error " << e << " deg after " << 5 * l.tau << " s; predicted RMS " << rms << " deg");
      CHECK(e < 4 * rms);
    }
  }
}

// Gyro-bias recovery. The bias error left at time T is the prior's share of the posterior mean,
// e_b(T)/e_b(0) = s_b(T)^2 / s_b0^2, where s_b0 = 0.1 rad/s is the prior (gyro_bias_sigma0) and s_b(T)^2 the
// variance of a drift read from T seconds of the filter's attitude fixes: against the model's attitude random
// walk (sigma_g^2 dt / T) and the steady-state attitude uncertainty at both ends (2 P_ss / T^2, P_ss the weakest
// axis of P-). 10% is reached at T10 = 4.4 s (the root of 0.1 s_b0^2 T^2 - sigma_g^2 dt T - 2 P_ss = 0). A
// constant 0.05 rad/s bias on each axis, noisy static data: the reported bias is within 10% from T10 on. The
// gyro noise (0.002 rad/s) adds a random error of about 0.002 sqrt(3 / T) rad/s to the estimate (the drift read
// from a random walk), 1.9% of |b| at T10.
TEST_CASE("renaudin recovers a constant gyro bias", "[renaudin][filter][bias]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.2, 0.1, 0.3);
  spec.gyro_bias = Vec3(0.05, -0.05, 0.05);
  spec.gyro_noise = 0.002;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  spec.duration_s = 60;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const Loop l = attitude_loop(kPaperSa, kPaperSm, kPaperSg, dt);
  const double p_ss = Eigen::SelfAdjointEigenSolver<Mat3>(l.P_minus).eigenvalues().maxCoeff();
  const double sb0 = 0.1;
  const double a = 0.1 * sb0 * sb0, b = kPaperSg * kPaperSg * dt, c = 2 * p_ss;
  const double t10 = (b + std::sqrt(b * b + 4 * a * c)) / (2 * a);
  FilterInstance f = make_filter("renaudin");
  std::vector<att_output> outs;
  const att_init_info init = init_mag_ref(spec.mag_world);
  run_filter(f, r, &init, &outs);
  double worst_after = 0;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (t_of(r, i) < t10) continue;
    REQUIRE((outs[i].valid & ATT_O_GYRO_BIAS));
    worst_after = std::max(worst_after, (to_vec(outs[i].gyro_bias) - spec.gyro_bias).norm() / spec.gyro_bias.norm());
    ++checked;
  }
  INFO("T10 = " << t10 << " s; largest relative bias error after it " << worst_after << "; final estimate "
                << to_vec(outs.back().gyro_bias).transpose());
  CHECK(checked > 0);
  CHECK(worst_after < 0.1);
}

namespace {

// A magnet near a static phone (seed paper Fig. 11 / Table VII): from 20 s to 26 s a world-frame disturbance
// whose size ramps up in 0.5 s to 200 uT along a direction d that adds to the Earth field (which has 37 uT along
// d: |m| about 240 uT) and fluctuates by +-25 uT (1.3 Hz) and +-15 uT (4.1 Hz) with a +-10 uT component across d
// (2.9 Hz), so |m| stays below 200 + 25 + 15 + 37 + 1 = 278 uT; then it ramps down.
Vec3 magnet(double t) {
  const double t0 = 20.0, t1 = 26.0, ramp = 0.5;
  if (t <= t0 || t >= t1) return Vec3::Zero();
  const double x = std::min({1.0, (t - t0) / ramp, (t1 - t) / ramp});
  const double w = 0.5 - 0.5 * std::cos(kPi * x);
  const Vec3 d = Vec3(0.6, 0.3, -0.74).normalized(), e = d.cross(Vec3::UnitZ()).normalized();
  const double tau = t - t0;
  const double size = 200 + 25 * std::sin(2 * kPi * 1.3 * tau) + 15 * std::sin(2 * kPi * 4.1 * tau);
  return w * (size * d + 10 * std::sin(2 * kPi * 2.9 * tau) * e);
}

// Largest |yaw - yaw before the magnet| (deg) from 20 s to the end; the reference is the mean yaw over 15-20 s.
double yaw_excursion(const std::vector<Quat> &est, const Recording &r) {
  double s = 0;
  int n = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    if (t_of(r, i) >= 15 && t_of(r, i) < 20) s += euler_zyx(est[i]).yaw, ++n;
  const double ref = s / n;
  double m = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    if (t_of(r, i) >= 20) m = std::max(m, std::fabs(wrap_pi(euler_zyx(est[i]).yaw - ref)) * kDeg);
  return m;
}

}  // namespace

// The paper reports a yaw change of about 0.5° for this filter under the magnet, because its QSF detector sees
// the field's norm vary and drops the magnetometer. Here the norm varies by tens of uT within every 10-sample
// window, so var(|m|) is far above 6 uT^2 and (default) |m| is far from the Earth's 47 uT: no magnetometer update
// runs during the disturbance and the yaw only follows the gyro. Its change is then the gyro noise integrated
// over 6 s (0.003 rad/s white: 0.003 sqrt(0.01 * 6) rad = 0.04°) plus the bias estimate's error times 6 s: far
// below the 1° asked. The benchmark's base EKF, which has no QSF gating, is turned by the magnet by more than
// 10° (so the disturbance is real). The QSF detectors alone (mag_earth_gate off: the authors' benchmark's gating)
// reject the magnetometer on at least 95% of the plateau, but the few windows that look quasi-static (at the
// fluctuation's turning points, and at the slow ends of the ramps) are enough to turn the yaw by several
// degrees with a 240 uT field (about 10° here): hence the Earth-field check of the field update.
TEST_CASE("renaudin ignores a magnet near the static device", "[renaudin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, -0.1, 0.15);
  spec.duration_s = 40;
  spec.gyro_noise = 0.003;
  spec.accel_noise = 0.02;
  spec.mag_noise = 0.3;
  spec.mag_disturbance = magnet;
  const Recording r = synthesize(spec);
  double peak = 0;
  for (const auto &s : r.samples) peak = std::max(peak, to_vec(s.mag).norm());
  INFO("largest |m| " << peak << " uT");
  CHECK(peak > 230);
  CHECK(peak < 280);  // plus noise: the sanity of the disturbance above

  FilterInstance f = make_filter("renaudin");
  std::vector<att_output> outs;
  const auto est = run_filter(f, r, nullptr, &outs);
  const double yaw = yaw_excursion(est, r);
  std::size_t plateau = 0, rejected = 0;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (t_of(r, i) < 20.5 || t_of(r, i) > 25.5) continue;
    ++plateau;
    rejected += (outs[i].status & ATT_ST_MAG_REJECTED) ? 1 : 0;
  }
  INFO("yaw excursion " << yaw << " deg; magnetometer rejected on " << rejected << " of " << plateau << " samples");
  CHECK(yaw < 1.0);
  CHECK(rejected == plateau);

  FilterInstance g = make_filter("renaudin", {{"mag_earth_gate", 0.0}});
  std::vector<att_output> outs_g;
  const double yaw_qsf = yaw_excursion(run_filter(g, r, nullptr, &outs_g), r);
  std::size_t rejected_g = 0;
  for (std::size_t i = 0; i < outs_g.size(); ++i)
    if (t_of(r, i) >= 20.5 && t_of(r, i) <= 25.5) rejected_g += (outs_g[i].status & ATT_ST_MAG_REJECTED) ? 1 : 0;
  INFO("with the QSF detectors alone: yaw excursion " << yaw_qsf << " deg, rejected on " << rejected_g);
  CHECK(static_cast<double>(rejected_g) >= 0.95 * static_cast<double>(plateau));

  FilterInstance b = make_filter("renaudin");
  b.set_param("model", {1.0});
  const double yaw_bench = yaw_excursion(run_filter(b, r), r);
  INFO("benchmark model (no QSF): yaw excursion " << yaw_bench << " deg");
  CHECK(yaw_bench > 10.0);
}

namespace {

// An independent statement of the benchmark's Renaudin QSF detectors (docs/benchmark-protocol.md section 5):
// windows of the last 10 norms (including the current one); QSF_acc when the window is full and
// var(|a|) < 3.92; QSF_mag when var(|m|) < 6 and | |m_k| - mean | <= 8 (sample variances).
struct Detector {
  std::deque<double> a, m;
  static double mean(const std::deque<double> &w) {
    double s = 0;
    for (double x : w) s += x;
    return s / static_cast<double>(w.size());
  }
  static double var(const std::deque<double> &w) {
    if (w.size() < 2) return 0;
    const double mu = mean(w);
    double s = 0;
    for (double x : w) s += (x - mu) * (x - mu);
    return s / static_cast<double>(w.size() - 1);
  }
  uint32_t flags(const att_sample &s) {
    const double na = to_vec(s.accel).norm(), nm = to_vec(s.mag).norm();
    a.push_back(na);
    m.push_back(nm);
    if (a.size() > 10) a.pop_front();
    if (m.size() > 10) m.pop_front();
    uint32_t f = ATT_S_QSF_KNOWN;
    if (a.size() == 10 && var(a) < 3.92) f |= ATT_S_QSF_ACC;
    if (var(m) < 6.0 && std::fabs(nm - mean(m)) <= 8.0) f |= ATT_S_QSF_MAG;
    return f;
  }
};

// Rotations with bursts of shaking (external acceleration) and of a magnetic disturbance, so that both QSF
// flags change many times.
Recording qsf_recording() {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.3, 0.2, -0.1);
  spec.segments = {
      {4, Vec3::Zero()}, {8, Vec3(0.2, -0.3, 0.5)}, {6, Vec3::Zero()}, {8, Vec3(-0.4, 0.1, -0.3)}, {4, Vec3::Zero()}};
  spec.gyro_noise = 0.005;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.4;
  spec.external_accel = [](double t) {
    if (t > 6 && t < 10 && std::fmod(t, 0.5) < 0.25)  // on and off every 0.25 s
      return Vec3(3 * std::sin(2 * kPi * 2.3 * t), 0.0, 8 * std::sin(2 * kPi * 3 * t));
    if (t > 20 && t < 22) return Vec3(0.0, 0.0, 9 * std::sin(2 * kPi * 4 * t));
    return Vec3(Vec3::Zero());
  };
  spec.mag_disturbance = [](double t) {
    if (t > 11 && t < 14) return Vec3(30 * std::sin(2 * kPi * 2 * t), 0.0, 20 * std::cos(2 * kPi * 3.1 * t));
    return Vec3(Vec3::Zero());
  };
  return synthesize(spec);
}

}  // namespace

// Host QSF flags against the internal detectors: flags computed by an independent statement of the
// benchmark's detectors give bitwise the same estimates as the plugin's own detectors (so the internal ones
// are those detectors), on data where both flags change many times, and the filter converges with either.
TEST_CASE("renaudin honours host QSF flags and its internal detectors agree with them", "[renaudin][filter][qsf]") {
  const Recording r = qsf_recording();
  Recording flagged = r;
  Detector det;
  std::size_t acc_off = 0, mag_off = 0, acc_toggles = 0, mag_toggles = 0;
  uint32_t prev = 0;
  for (std::size_t i = 0; i < flagged.size(); ++i) {
    const uint32_t f = det.flags(flagged.samples[i]);
    flagged.samples[i].valid |= f;
    acc_off += (f & ATT_S_QSF_ACC) ? 0 : 1;
    mag_off += (f & ATT_S_QSF_MAG) ? 0 : 1;
    if (i > 0) {
      acc_toggles += ((f ^ prev) & ATT_S_QSF_ACC) ? 1 : 0;
      mag_toggles += ((f ^ prev) & ATT_S_QSF_MAG) ? 1 : 0;
    }
    prev = f;
  }
  INFO("not QSF_acc on " << acc_off << " samples (" << acc_toggles << " changes), not QSF_mag on " << mag_off << " ("
                         << mag_toggles << " changes) of " << r.size());
  REQUIRE(acc_toggles > 10);
  REQUIRE(mag_toggles > 10);

  FilterInstance internal = make_filter("renaudin");  // qsf: auto, no flags -> internal detectors
  std::vector<att_output> out_i, out_h;
  const auto est_i = run_filter(internal, r, nullptr, &out_i);
  FilterInstance host = make_filter("renaudin");  // qsf: auto, flags present -> the host's
  const auto est_h = run_filter(host, flagged, nullptr, &out_h);
  double worst = 0;
  std::size_t status_diff = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    worst = std::max(worst, qdist(est_i[i], est_h[i]));
    status_diff += out_i[i].status != out_h[i].status;
  }
  INFO("largest quaternion difference internal vs host flags " << worst << ", status differs on " << status_diff);
  CHECK(worst == 0.0);
  CHECK(status_diff == 0);
  // qsf: internal ignores the host's flags; qsf: host with the same flags is the auto run.
  FilterInstance forced = make_filter("renaudin", {{"qsf", 1.0}});
  const auto est_f = run_filter(forced, flagged);
  double worst_f = 0;
  for (std::size_t i = 0; i < r.size(); ++i) worst_f = std::max(worst_f, qdist(est_i[i], est_f[i]));
  CHECK(worst_f == 0.0);
  // Both converge: below 1° in the last 4 s (static, undisturbed).
  CHECK(max_error_after(est_i, r, 26) < 1.0);
  CHECK(max_error_after(est_h, r, 26) < 1.0);
}

// Host flags saying "not quasi-static" on every sample: no correction at all, the estimate is the gyro's
// integration from the initial attitude, q_k = q_(k-1) (x) exp(omega_k dt / 2) (bias estimate zero, never
// updated), computed here independently, to rounding; a 20° initial error therefore stays. The statuses say
// both sensors were gated out.
TEST_CASE("renaudin with host flags saying not QSF follows the gyro alone", "[renaudin][filter][qsf]") {
  Recording r = qsf_recording();
  for (auto &s : r.samples) s.valid |= ATT_S_QSF_KNOWN;
  const Quat q0 = r.truth[0] * axis_angle(20, Vec3(1, -2, 0.5));
  for (double qsf : {0.0, 2.0}) {  // auto (flags present) and host
    INFO("qsf parameter " << qsf);
    FilterInstance f = make_filter("renaudin", {{"qsf", qsf}});
    std::vector<att_output> outs;
    const att_init_info init = init_with_attitude(q0);
    const auto est = run_filter(f, r, &init, &outs);
    Quat q = q0;
    double worst = 0;
    bool statuses = true;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i > 0) {
        const double dt = t_of(r, i) - t_of(r, i - 1);
        const Vec3 w = to_vec(r.samples[i].gyro);
        q = (q * Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized()))).normalized();
        statuses = statuses && (outs[i].status & ATT_ST_ACCEL_REJECTED) && (outs[i].status & ATT_ST_MAG_REJECTED);
      }
      worst = std::max(worst, qdist(q, est[i]));
    }
    INFO("largest quaternion difference from gyro integration " << worst);
    CHECK(worst < 1e-12);
    CHECK(statuses);
    CHECK(angle_deg(est.back(), r.truth.back()) > 15.0);
  }
  // Flags saying quasi-static on every sample, on the same motion without the disturbances (so that they are
  // true), from the same start: it converges.
  SyntheticSpec quiet;
  quiet.q0 = from_euler_zyx(0.3, 0.2, -0.1);
  quiet.segments = {
      {4, Vec3::Zero()}, {8, Vec3(0.2, -0.3, 0.5)}, {6, Vec3::Zero()}, {8, Vec3(-0.4, 0.1, -0.3)}, {4, Vec3::Zero()}};
  Recording clean = synthesize(quiet);
  for (auto &s : clean.samples) s.valid |= ATT_S_QSF_KNOWN | ATT_S_QSF_ACC | ATT_S_QSF_MAG;
  FilterInstance g = make_filter("renaudin");
  const att_init_info init = init_with_attitude(q0);
  const auto est = run_filter(g, clean, &init);
  CHECK(max_error_after(est, clean, 20) < 1.0);
}

// The covariance out is the world-frame small-angle covariance of the attitude: with the bias states off and
// every update on every sample (qsf: off), on noise-free static data from the exact attitude and field reference
// (so every residual direction is exact), it must follow the
// 3x3 Riccati recursion of the top of this file step by step, from P0 = 0.01 I4 (0.04 I rad^2): to 1e-9
// relative, for both models. And an initial covariance given at initialize() comes back out (plus one step of
// process noise), in ENU and in NED axes.
TEST_CASE("renaudin reports the world-frame attitude covariance of its Kalman recursion", "[renaudin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.9, -0.3, 0.25);
  spec.duration_s = 20;
  const Recording r = synthesize(spec);
  const double dt = 1.0 / spec.rate_hz;
  const Vec3 u = Vec3::UnitZ(), m = kMagWorld.normalized();
  const Mat3 I = Mat3::Identity();
  struct Case {
    double model, sa, sm, sg;
  };
  for (const Case &c : {Case{0, kPaperSa, kPaperSm, kPaperSg}, Case{1, kBenchSa, kBenchSm, kBenchSg}}) {
    INFO("model " << c.model);
    FilterInstance f = make_filter(
        "renaudin", {{"model", c.model}, {"qsf", 3.0}, {"gyro_bias_sigma0", 0.0}, {"acc_bias_sigma0", 0.0}});
    std::vector<att_output> outs;
    att_init_info init = init_with_attitude(r.truth[0]);
    init.valid |= ATT_I_MAG_REF;
    init.mag_ref = to_att(spec.mag_world);
    run_filter(f, r, &init, &outs);
    const Mat3 L = (I - u * u.transpose()) / (c.sa * c.sa) + (I - m * m.transpose()) / (c.sm * c.sm);
    const double q = 4 * std::pow(std::sin(0.5 * c.sg * dt), 2);
    Mat3 P = 0.04 * I;
    double worst = 0;
    for (std::size_t k = 0; k < outs.size(); ++k) {
      if (k > 0) P += q * I;  // the first sample has no time step
      P = (P.inverse() + L).inverse();
      REQUIRE((outs[k].valid & ATT_O_COVARIANCE));
      const Mat3 got = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(outs[k].cov);
      worst = std::max(worst, (got - P).norm() / P.norm());
    }
    INFO("largest relative difference " << worst << "; final heading sd " << std::sqrt(outs.back().cov[8]) * kDeg
                                        << " deg");
    CHECK(worst < 1e-9);
  }
  // An initial covariance round trip: with host flags "not QSF" nothing updates it, so after the first
  // sample it is cov0 itself and after the second cov0 + (q + (s_b0 dt)^2) I: the process noise and the gyro
  // bias's prior (s_b0 = 0.1 rad/s, the default) acting over one step through F = [C(q_w), -M(q)].
  for (uint32_t frame : {uint32_t{ATT_FRAME_ENU}, uint32_t{ATT_FRAME_NED}}) {
    INFO("frame " << frame);
    Recording rr = r;
    for (auto &s : rr.samples) s.valid |= ATT_S_QSF_KNOWN;
    FilterInstance f = make_filter("renaudin", {}, frame);
    att_init_info init = init_with_attitude(
        frame == ATT_FRAME_NED ? Quat(0, std::sqrt(0.5), std::sqrt(0.5), 0) * r.truth[0] : r.truth[0]);
    const double cov0[9] = {4e-4, 1e-4, -2e-4, 1e-4, 9e-4, 3e-4, -2e-4, 3e-4, 2.5e-3};
    init.valid |= ATT_I_COVARIANCE;
    std::copy(cov0, cov0 + 9, init.cov0);
    f.initialize(&init);
    att_output o1 = make_output(), o2 = make_output();
    f.update(rr.samples[0], o1);
    f.update(rr.samples[1], o2);
    const double q = 4 * std::pow(std::sin(0.5 * kPaperSg * dt), 2) + std::pow(0.1 * dt, 2);
    double d1 = 0, d2 = 0;
    for (int i = 0; i < 9; ++i) {
      d1 = std::max(d1, std::fabs(o1.cov[i] - cov0[i]));
      d2 = std::max(d2, std::fabs(o2.cov[i] - cov0[i] - (i % 4 == 0 ? q : 0.0)));
    }
    CHECK(d1 < 1e-15);
    CHECK(d2 < 1e-15);
  }
}

// NED output is the ENU estimate turned by q_ned_from_enu (the filter runs in ENU inside); the reported gyro
// bias is body-frame and the same.
TEST_CASE("renaudin in NED gives the ENU estimate in NED axes", "[renaudin][filter]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.5, 0.2, -0.3);
  spec.segments = {{3, Vec3::Zero()}, {10, Vec3(0.3, 0.4, -0.6)}};
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording r = synthesize(spec);
  FilterInstance enu = make_filter("renaudin");
  FilterInstance ned = make_filter("renaudin", {}, ATT_FRAME_NED);
  std::vector<att_output> oe, on;
  const auto qe = run_filter(enu, r, nullptr, &oe);
  const auto qn = run_filter(ned, r, nullptr, &on);
  const Quat ned_from_enu(0, std::sqrt(0.5), std::sqrt(0.5), 0);
  double worst = 0, worst_b = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    worst = std::max(worst, qdist(ned_from_enu * qe[i], qn[i]));
    worst_b = std::max(worst_b, (to_vec(oe[i].gyro_bias) - to_vec(on[i].gyro_bias)).norm());
  }
  CHECK(worst < 1e-12);
  CHECK(worst_b < 1e-12);
}

// Garbage in: NaN, infinite, huge and zero vectors, missing sensors, a long time gap, before and after
// initialisation. Every output with an attitude is finite and unit, the skipped sensors are flagged, and the
// filter still converges on the good data that follows.
TEST_CASE("renaudin survives garbage input", "[renaudin][filter][robustness]") {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(-1.2, 0.3, 0.1);
  spec.duration_s = 60;
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.05;
  spec.mag_noise = 0.5;
  const Recording good = synthesize(spec);
  const double nan = std::nan(""), inf = INFINITY;
  for (double model : {0.0, 1.0}) {
    INFO("model " << model);
    FilterInstance f = make_filter("renaudin", {{"model", model}});
    f.initialize();
    auto check = [&](const att_sample &s, uint32_t expect_status, bool expect_attitude) {
      att_output o = make_output();
      const att_result res = f.update(s, o);
      CHECK(res >= 0);
      CHECK(((o.valid & ATT_O_ATTITUDE) != 0) == expect_attitude);
      if (o.valid & ATT_O_ATTITUDE) CHECK(is_unit(to_quat(o.q), 1e-9));
      if (o.valid & ATT_O_COVARIANCE)
        for (double c : o.cov) CHECK(std::isfinite(c));
      if (o.valid & ATT_O_GYRO_BIAS) CHECK(std::isfinite(to_vec(o.gyro_bias).norm()));
      CHECK((o.status & expect_status) == expect_status);
      return o;
    };
    int64_t t = 0;
    auto at = [&](att_sample s) {
      t += 10000000;
      s.t_ns = t;
      return s;
    };
    att_sample s = good.samples[0];
    // Before initialisation: nothing usable, then garbage, then a and m parallel (no TRIAD): no attitude
    // yet; then a good sample starts the filter.
    att_sample empty = s;
    empty.valid = 0;
    check(at(empty), ATT_ST_UNINITIALIZED | ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED, false);
    att_sample bad = s;
    bad.accel = {nan, 0, 0};
    bad.mag = {0, 0, 0};
    check(at(bad), ATT_ST_UNINITIALIZED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED, false);
    att_sample parallel = s;  // a and m parallel: no TRIAD
    parallel.mag = parallel.accel;
    check(at(parallel), ATT_ST_UNINITIALIZED, false);
    check(at(s), 0, true);
    // One second of good data: the default field reference is learnt from its first 50 quasi-static samples.
    for (int i = 1; i <= 100; ++i) check(at(good.samples[static_cast<std::size_t>(i)]), 0, true);
    // After initialisation.
    std::vector<std::pair<att_sample, uint32_t>> cases;
    att_sample x = s;
    x.gyro = {nan, 0, 0};
    cases.push_back({x, ATT_ST_GYRO_SKIPPED});
    x = s;
    x.accel = {inf, 1, 0};
    cases.push_back({x, ATT_ST_ACCEL_SKIPPED});
    x = s;
    x.mag = {0, 0, 0};
    cases.push_back({x, ATT_ST_MAG_SKIPPED});
    x = s;
    x.valid &= ~uint32_t{ATT_S_ACCEL};
    cases.push_back({x, ATT_ST_ACCEL_SKIPPED});
    x = s;
    x.valid = 0;
    cases.push_back({x, ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED});
    x = s;
    x.accel = {1e300, -1e300, 1e300};
    x.mag = {1e300, 1e300, -1e300};
    x.gyro = {1e300, 0, 0};
    cases.push_back({x, ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED});  // their norms overflow
    x = s;
    x.accel = {1e150, -1e150, 1e150};
    x.mag = {-1e150, 1e150, 1e150};
    x.gyro = {1e6, -3e5, 2e7};
    cases.push_back({x, ATT_ST_GYRO_SKIPPED | ATT_ST_ACCEL_SKIPPED | ATT_ST_MAG_SKIPPED});  // beyond physical ranges
    x = s;
    x.gyro = {30, -20, 10};  // a plausible but wrong rate: it turns the estimate by about 0.4 rad
    cases.push_back({x, 0});
    x = s;
    x.accel = {1e-300, 0, 1e-300};
    x.mag = {0, 1e-290, 0};
    x.gyro = {nan, nan, nan};
    cases.push_back({x, ATT_ST_GYRO_SKIPPED});
    x = s;
    x.accel = {0, 0, -9.8};  // upside down, then a field opposite to the expected one
    x.mag = {0, -40, 20};
    cases.push_back({x, 0});
    for (int rep = 0; rep < 3; ++rep)
      for (const auto &[smp, st] : cases) check(at(smp), st, true);
    // A long gap.
    t += int64_t{100000} * 1000000000;
    check(at(s), 0, true);
    // Good data again (its own clock, shifted after ours): the filter converges.
    const int64_t base = t;
    std::vector<Quat> est;
    for (std::size_t i = 0; i < good.size(); ++i) {
      att_sample g = good.samples[i];
      g.t_ns = base + 10000000 + g.t_ns;
      att_output o = make_output();
      REQUIRE(f.update(g, o) >= 0);
      REQUIRE((o.valid & ATT_O_ATTITUDE));
      REQUIRE(is_unit(to_quat(o.q), 1e-9));
      est.push_back(to_quat(o.q));
    }
    const double e = angle_deg(est.back(), good.truth.back());
    INFO("final error after the garbage " << e << " deg");
    CHECK(e < 1.0);
  }
}

// The whole evolving state (attitude, biases, covariance, QSF windows, learnt reference, previous vectors) is in
// the saveable State: a run restored from a mid-run snapshot continues bitwise like the original.
TEST_CASE("renaudin state save and restore continue the run exactly", "[renaudin][filter]") {
  const Recording r = qsf_recording();
  for (double model : {0.0, 1.0}) {
    INFO("model " << model);
    FilterInstance f = make_filter("renaudin", {{"model", model}});
    f.initialize();
    const auto *ext = static_cast<const att_ext_state *>(f.raw()->get_extension(f.raw(), ATT_EXT_STATE));
    REQUIRE(ext);
    std::vector<char> blob(ext->state_size(f.raw()));
    std::vector<att_output> first, second;
    const std::size_t cut = 1234;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i == cut) {
        uint64_t written = 0;
        REQUIRE(ext->save(f.raw(), blob.data(), blob.size(), &written) == ATT_OK);
      }
      att_output o = make_output();
      REQUIRE(f.update(r.samples[i], o) >= 0);
      if (i >= cut) first.push_back(o);
    }
    REQUIRE(ext->load(f.raw(), blob.data(), blob.size()) == ATT_OK);
    for (std::size_t i = cut; i < r.size(); ++i) {
      att_output o = make_output();
      REQUIRE(f.update(r.samples[i], o) >= 0);
      second.push_back(o);
    }
    bool same = true;
    for (std::size_t i = 0; i < first.size(); ++i)
      same = same && std::memcmp(&first[i].q, &second[i].q, sizeof(att_quat)) == 0 &&
             std::memcmp(first[i].cov, second[i].cov, sizeof first[i].cov) == 0 && first[i].status == second[i].status;
    CHECK(same);
  }
}
