// robust-smoother (plugin file smoother.so): a forward-backward (two-filter) smoother built on robust
// (plugins/robust/robust_filter.hpp), for analysing recordings after the fact. Not causal
// (ATT_CAP_NON_CAUSAL): the output at a sample depends on the later samples of the same update_batch()
// call; the host hands it the whole recording in one call.
//
// One update_batch() call:
//   0. Held readings out: a sensor the host flags as held (ATT_S_*_HELD: no new reading since the previous
//      sample) for longer than smooth_gap was held by the input across a gap in its data: the run is flagged
//      absent after its first sample (readings that merely repeat, as a noise-free simulation's, are kept).
//      While a pass has had no gyro for longer than gyro_hold (robust then propagates a zero rate), its
//      attitude covariance grows by smooth_gap_noise² dt: the motion in the gap is unknown, and the field and
//      the accelerometer pull the attitude back after it.
//   1. Forward: robust over the samples, continuing from the previous call's state (update() is a batch of
//      one), with its output on the gyro's clock (gyro_delay applied at the end, step 4).
//   2. Backward: a fresh robust over the samples in reverse: time t' = t_first + t_last − t, the gyro negated
//      and moved by one sample (the forward step from k to k+1 with ω_{k+1} is undone by the reverse step
//      from k+1 to k with −ω_{k+1}), accelerometer and magnetometer of sample k at k. A magnetometer that
//      lags the gyro by d in forward time leads it in reverse, which robust's history cannot compensate: the
//      backward pass sees each field re-timed, m(t_k + d) interpolated, with its latency compensation off;
//      d is the forward pass's latency estimate at the end of the call (mag_latency.hpp, the estimate over
//      the whole recording), plus smooth_mag_offset (+12 ms: robust's mag_delay_offset mirrored in time;
//      smooth_align off: the field as measured, latency 0). The backward pass starts where the forward pass
//      ended: at its last attitude and covariance (smooth_attitude_prior; off: TRIAD on its first sample), with
//      its last gyro bias negated (smooth_bias_prior) and its learnt field references (smooth_ref_prior).
//   2b. Forward again (smooth_restart, on the first call only): robust over the samples from the backward
//      pass's estimate of the first sample: its attitude (unless initialize() gave one, which is kept) and its
//      gyro bias (negated) with the bias's
//      covariance (the first forward pass started with initialize()'s bias and learnt it over tens of
//      seconds, the backward pass ends with the bias learnt over the whole recording); per the option also its
//      attitude covariance and field references. This forward pass is the one fused.
//   3. Fusion per sample (two-filter smoother, [FP69]; the multiplicative error as [MC14]): with
//      q_b = exp(δ) ⊗ q_f (δ a world-frame rotation vector) and the attitude-error covariances P_f, P_b of the
//      two outputs, the information-weighted mean about the midpoint q_m = exp(δ/2) ⊗ q_f:
//          x = (P_f − P_b)(P_f + P_b)⁻¹ δ/2,   q = exp(x) ⊗ q_m,   P = P_f (P_f + P_b)⁻¹ P_b.
//      Swapping the passes (δ → −δ) gives the same x and q_m: the fusion is symmetric in time. Where only
//      one pass has an attitude (the forward's first samples), that one is output.
//   4. The output is the fused attitude at t_k + gyro_delay (the gyro's latency against the true motion,
//      as robust): interpolated between the fused attitudes around that time (geodesic), extrapolated with
//      the forward's last rate past the end of the call.
//   5. Optional (smooth_mask_norm / smooth_mask_dip, off): the field judged with the fused attitude over the
//      whole recording (norm, dip against their medians), masked ± smooth_mask_margin, and steps 1-3 run
//      again on the masked recording. Optional (smooth_drift, off): before step 3, each pass's heading
//      variance grows with the time since its last heading update.
// The passes use robust's parameters with the defaults of kPassDefaults where they differ (README.md).
// The gyro bias output is the forward pass's; the status bits are the forward pass's, without
// ATT_ST_UNINITIALIZED where the backward pass gave the attitude.
//
// [FP69] D. C. Fraser, J. E. Potter, "The optimum linear smoother as a combination of two optimum linear
//        filters", IEEE Trans. Automatic Control 14(4), 1969.
// [MC14] F. L. Markley, J. L. Crassidis, "Fundamentals of Spacecraft Attitude Determination and Control",
//        Springer 2014.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "../robust/robust_filter.hpp"

namespace {

using attitude::sdk::ParamBinding;

enum class Pass : int { kFused = 0, kForward = 1, kBackward = 2 };
// What the forward pass starts again from, after the backward pass (smooth_restart).
enum class Restart : int { kOff = 0, kBias = 1, kCovariance = 2, kAll = 3 };

struct SmootherParams : ::Params {
  Pass pass;            // what is output (diagnostics: one pass alone)
  bool align;           // the backward pass sees the field re-timed by the forward's latency estimate
  double back_offset;   // s: added to the forward's latency estimate for the backward pass's re-timing
  bool bias_prior;      // the backward pass starts with the forward's last gyro bias (negated)
  bool ref_prior;       // ... with the forward's learnt field references
  bool attitude_prior;  // ... at the forward's last attitude and covariance
  Restart restart;      // the forward pass run again from the backward pass's estimate of the first sample
  double gap;           // s: a sensor flagged held (ATT_S_*_HELD) for longer than this is absent
  double gap_noise;     // rad/√s: attitude random walk while the gyro is absent
  double mask_norm;     // uT: the field is masked where its norm is farther from the recording's median; 0 = off
  double mask_dip;      // rad: ... or its dip (in the smoothed attitude); 0 = off
  double mask_margin;   // s: the mask covers this much on both sides of a disturbed sample
  double drift;  // rad/s: heading-rate error of a pass since its last heading update (its heading variance grows by
                 // (drift age)²)
};

// One of robust's parameters as the smoother's (the same id, key, range and default).
ParamBinding<SmootherParams> lifted(const ParamBinding<::Params> &b) {
  ParamBinding<SmootherParams> s;
  s.desc = b.desc;
  s.defaults = b.defaults;
  s.labels_storage = b.labels_storage;
  s.key = b.key;
  s.unit = b.unit;
  s.description = b.description;
  s.set = [f = b.set](SmootherParams &p, const double *v) { f(p, v); };
  s.get = [f = b.get](const SmootherParams &p, double *v) { f(p, v); };
  return s;
}

using Mat3 = Eigen::Matrix3d;

Mat3 cov_of(const att_output &o) {
  Mat3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) = o.cov[3 * i + j];
  return C;
}

bool has_attitude(const att_output &o) {
  return (o.valid & ATT_O_ATTITUDE) && !(o.status & ATT_ST_UNINITIALIZED);
}

// The fused attitude and covariance of two estimates (step 3 of the header); false when P_f + P_b is not
// positive definite (then the caller keeps the forward estimate).
bool fuse(const att_output &f, const att_output &b, pm::Q &q, Mat3 &P) {
  if (!(f.valid & ATT_O_COVARIANCE) || !(b.valid & ATT_O_COVARIANCE)) return false;
  const pm::Q qf = pm::q4(f.q), qb = pm::q4(b.q);
  const pm::V3 d = pm::log_rotvec(qb * pm::conj(qf));
  const pm::Q qm = pm::normalized(pm::exp_rotvec(0.5 * d) * qf);
  const Mat3 Pf = cov_of(f), Pb = cov_of(b);
  const Mat3 S = Pf + Pb;
  const Eigen::LLT<Mat3> llt(S);
  if (!S.allFinite() || llt.info() != Eigen::Success) return false;
  const Eigen::Vector3d x = (Pf - Pb) * llt.solve(0.5 * Eigen::Vector3d(d.x, d.y, d.z));
  q = pm::normalized(pm::exp_rotvec({x(0), x(1), x(2)}) * qm);
  P = Pf * llt.solve(Pb);
  P = (0.5 * (P + P.transpose())).eval();
  return pm::finite(q) && P.allFinite();
}

// The attitude a fraction `f` of the way from a to b along the geodesic (f may exceed 1: extrapolation).
pm::Q between(const pm::Q &a, const pm::Q &b, double f) {
  return pm::normalized(a * pm::exp_rotvec(f * pm::log_rotvec(pm::conj(a) * b)));
}

// robust's parameters whose defaults differ in the smoother's passes, each chosen by cross-validation
// (README.md: users, and users with BROAD halves, both directions).
struct PassDefault {
  const char *key;
  double value;
};
constexpr PassDefault kPassDefaults[] = {
    // The output lead: robust's 7.5 ms is the largest lead its extrapolation affords on BROAD; the smoother
    // interpolates: 4 ms, BROAD's gyro latency.
    {"gyro_delay", 0.004},
    // A steady disturbed field is not taken as a new reference: the other pass brings the heading across it.
    {"mag_new_time", 0.0},
    // The field's reference (norm, dip) learnt over 100 s (robust: 20 s): a disturbed stretch accepted within
    // the tolerance drags it less.
    {"mag_ref_tau", 100.0},
    // A tighter norm gate (robust: 15 uT) and heading innovations clipped at 0.35 sigma (robust: 0.4): each
    // pass trusts a doubtful field less, the other pass covers the stretches it leaves to the gyro.
    {"mag_norm_tol", 10.0},
    {"mag_clip", 0.35},
    // A smaller effective accelerometer noise (robust: 3 m/s^2): the two passes' tilt errors from external
    // acceleration lag in opposite directions and the fusion averages them.
    {"acc_noise", 2.0},
    // robust's held-reading handling off in the passes: the smoother takes held readings out itself, before
    // either pass sees them (smooth_gap), and widens each pass's covariance across the gap (smooth_gap_noise).
    {"held_after", 0.0},
    {"update_every", 0.0},  // robust's measurement updates at every sample in the passes (their outputs as before)
    // robust's heading random walk while the field is not used off in the passes: the fusion already weights
    // the other pass there, and widening each pass's heading made the fused attitude worse (phones 3.613 ->
    // 3.648, BROAD 13 trials 1.963 -> 2.030 at robust's 0.03 rad/sqrt(s)).
    {"mag_reject_noise", 0.0},
    // robust's bias learning up to 3 rad/s (the tilt update's up to 1) and its wider start (0.3 rad) and heading clip
    // (0.4) are for a filter that has only the past: its bias at the start is the calibration's, wrong by up to 18
    // mrad/s in motion. The restarted forward pass starts from the backward pass's bias, learnt over the whole
    // recording; learning it again in fast motion made the fused attitude worse or no better (phones 3.367 -> 3.492 at
    // robust's 3 / 1 rad/s, 3.362 at 1 / 0.5 rad/s; BROAD 1.957 with each).
    {"bias_max_rate", 0.2},
    {"init_attitude_sigma", 0.1},
    // robust's online hard-iron estimate off in the passes (on, at robust's defaults of its introduction, it
    // measured phones 3.367 -> 3.299 and BROAD 1.957 -> 1.983, not cross-validated here), and robust's noise
    // inflations chosen with it (acc_inflation 0.1, mag_inflation 15) left at the passes' 0.5 and 25: the
    // passes keep their results.
    {"hard_iron_prior", 0.0},
    {"acc_inflation", 0.5},
    {"mag_inflation", 25.0},
};

class RobustSmoother {
 public:
  using Params = SmootherParams;

  static sdk::FilterInfo info() {
    return {"robust-smoother",
            "Forward-backward smoother on robust (offline)",
            "1.0.0",
            "attitude",
            "Two-filter smoother for recordings analysed after the fact: robust forward, robust on the "
            "time-reversed recording (gyro negated, magnetometer re-timed by the forward pass's latency estimate), "
            "and per sample the information-weighted mean of the two attitudes with their error covariances "
            "(Fraser and Potter 1969). Not causal: an output depends on the later samples of its update_batch() "
            "call.",
            ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_USES_MAG | ATT_CAP_OUT_COVARIANCE | ATT_CAP_OUT_GYRO_BIAS |
                ATT_CAP_DETERMINISTIC | ATT_CAP_FRAME_NED | ATT_CAP_NON_CAUSAL};
  }

  static sdk::ParamTable<Params> param_table() {
    std::vector<ParamBinding<Params>> v;
    const sdk::ParamTable<::Params> robust = Robust::param_table();
    for (const auto &b : robust.specs()) {
      v.push_back(lifted(b));
      for (const auto &[key, value] : kPassDefaults)
        if (b.key == key) v.back().defaults = {value};
    }
    v.push_back(sdk::boolean<Params>(100, "smooth_align", &Params::align, true,
                                     "the backward pass sees the field re-timed by the forward pass's magnetometer "
                                     "latency estimate at the end of the batch (off: as measured, latency 0)"));
    v.push_back(sdk::real<Params>(103, "smooth_mag_offset", &Params::back_offset, 0.012, -0.1, 0.1, "s",
                                  "added to the forward pass's magnetometer latency estimate for the backward "
                                  "pass's re-timing (the result clamped to [0, 0.2] s)"));
    v.push_back(sdk::boolean<Params>(101, "smooth_bias_prior", &Params::bias_prior, true,
                                     "the backward pass starts with the forward pass's last gyro bias (negated: "
                                     "the reversed gyro is -w); off: with initialize()'s"));
    v.push_back(
        sdk::boolean<Params>(104, "smooth_ref_prior", &Params::ref_prior, true,
                             "the backward pass starts with the field references (norm, dip; and the clean "
                             "field's) the forward pass learnt over the batch; off: learnt from its own start"));
    v.push_back(sdk::boolean<Params>(105, "smooth_attitude_prior", &Params::attitude_prior, true,
                                     "the backward pass starts at the forward pass's last attitude and its covariance; "
                                     "off: from its first sample (TRIAD)"));
    v.push_back(sdk::enumeration<Params, Restart>(
        112, "smooth_restart", &Params::restart, Restart::kBias, {"off", "bias", "covariance", "all"},
        "after the backward pass, the forward pass runs again from the backward pass's estimate at the first "
        "sample: bias = its attitude and gyro bias with the bias's covariance; covariance = also its attitude "
        "covariance; all = also its field references; off = the forward pass once, from initialize()'s"));
    v.push_back(sdk::real<Params>(106, "smooth_gap", &Params::gap, 0.1, 0.0, 10.0, "s",
                                  "a sensor the host flags as held (ATT_S_*_HELD) for longer than this was held "
                                  "across a gap: after its first sample the run is taken as absent; 0 = off"));
    v.push_back(sdk::real<Params>(107, "smooth_gap_noise", &Params::gap_noise, 2.0, 0.0, 100.0, "rad/sqrt(s)",
                                  "attitude-error random walk added to each pass while the gyro is absent for "
                                  "longer than gyro_hold (the motion in a gap is unknown)"));
    v.push_back(sdk::real<Params>(108, "smooth_mask_norm", &Params::mask_norm, 0.0, 0.0, 1e3, "uT",
                                  "after a first smoothing, the field is taken out where its norm is farther than "
                                  "this from its median over the recording, and both passes run again; 0 = off"));
    v.push_back(sdk::real<Params>(109, "smooth_mask_dip", &Params::mask_dip, 0.0, 0.0, 3.2, "rad",
                                  "... or where its dip in the smoothed attitude is farther than this from its "
                                  "median; 0 = off"));
    v.push_back(sdk::real<Params>(110, "smooth_mask_margin", &Params::mask_margin, 1.0, 0.0, 100.0, "s",
                                  "the mask covers this long on both sides of each disturbed sample"));
    v.push_back(sdk::real<Params>(111, "smooth_drift", &Params::drift, 0.0, 0.0, 10.0, "rad/s",
                                  "heading-rate error of a pass without the field: before the fusion, each pass's "
                                  "heading variance grows by (smooth_drift x the time since its last heading "
                                  "update)^2; 0 = off"));
    v.push_back(sdk::enumeration<Params, Pass>(102, "smooth_output", &Params::pass, Pass::kFused,
                                               {"fused", "forward", "backward"},
                                               "what is output: the fused estimate, or one pass alone (for "
                                               "analysis; both with the gyro_delay lead)"));
    return sdk::ParamTable<Params>(std::move(v));
  }

  explicit RobustSmoother(const sdk::CreateContext &ctx) : ctx_(ctx), forward_(ctx) {}

  void initialize(const Params &p, const sdk::Init &init) {
    init_ = init;
    started_ = false;
    forward_.initialize(pass_params(p), init);
  }

  void update_batch(const Params &p, const sdk::Sample *given, std::size_t n, att_output *out) {
    std::vector<att_sample> raw;
    std::vector<sdk::Sample> kept;
    const sdk::Sample *samples = without_held(p, given, n, raw, kept);
    const bool masking = n > 0 && (p.mask_norm > 0.0 || p.mask_dip > 0.0);
    const Robust start = forward_;
    std::vector<att_output> fwd, bwd;
    std::vector<pm::V3> rate;
    passes(p, samples, n, fwd, bwd, rate);
    std::vector<pm::Q> q;
    std::vector<bool> have;
    fuse_all(p, fwd, bwd, out, q, have);
    if (masking) {  // step 5: the field judged with the smoothed attitude over the whole recording
      if (raw.empty()) samples = copied(given, n, raw, kept);
      const double d = latency_for_mask(p);
      const std::vector<bool> m = disturbed(p, samples, n, q, have, d);
      for (std::size_t k = 0; k < n; ++k)
        if (m[k]) raw[k].valid &= ~static_cast<uint32_t>(ATT_S_MAG);
      forward_ = start;
      passes(p, samples, n, fwd, bwd, rate);
      fuse_all(p, fwd, bwd, out, q, have);
    }
    lead(p, samples, n, q, have, rate, out);
    started_ = started_ || n > 0;
  }

 private:
  // A pass's parameters: the output on the gyro's clock (the smoother applies gyro_delay itself).
  static ::Params pass_params(const Params &p) {
    ::Params r = p;
    r.gyro_delay = 0.0;
    return r;
  }

  // Steps 1-2: the forward pass (continuing from forward_) and the backward pass.
  void passes(const Params &p, const sdk::Sample *samples, std::size_t n, std::vector<att_output> &fwd,
              std::vector<att_output> &bwd, std::vector<pm::V3> &rate) {
    bwd.assign(n, blank());
    forward(p, samples, n, fwd, rate);
    Robust::State end{};
    if (n > 0) backward(p, samples, n, fwd[n - 1], bwd, end);
    if (p.restart != Restart::kOff && !started_ && n > 0 && has_attitude(bwd[0])) {
      restarted(p, bwd[0], end);
      forward(p, samples, n, fwd, rate);
    }
    if (p.drift > 0.0) {
      aged(p, samples, n, fwd, false);
      aged(p, samples, n, bwd, true);
    }
  }

  // Step 1: the forward pass over the samples, from forward_'s state.
  void forward(const Params &p, const sdk::Sample *samples, std::size_t n, std::vector<att_output> &fwd,
               std::vector<pm::V3> &rate) {
    const ::Params fp = pass_params(p);
    fwd.assign(n, blank());
    rate.assign(n, pm::V3{});
    double absent = 0.0;  // s without the gyro
    for (std::size_t k = 0; k < n; ++k) {
      fwd[k].t_ns = samples[k].raw->t_ns;
      widen(p, samples[k].raw->valid, samples[k].dt, absent, forward_);
      forward_.update(fp, samples[k], fwd[k]);
      rate[k] = forward_.state.w;
    }
  }

  // Step 2b (smooth_restart): the forward pass starts again at the backward pass's estimate of the first
  // sample (`b`; `e` its state at the end of the reversed recording): its attitude and gyro bias (negated:
  // the reversed gyro is -w) with the bias's covariance, and per the option the attitude's covariance
  // (else init_attitude_sigma) and the field references it learnt. An attitude given by initialize() is
  // kept, with its covariance: only the bias (and the references) come from the backward pass.
  void restarted(const Params &p, const att_output &b, const Robust::State &e) {
    sdk::Init fi = init_;
    if (!init_.has_attitude) {  // a given initial attitude (and covariance) is kept: only the bias is new
      fi.has_attitude = true;
      fi.q0 = b.q;
      fi.has_covariance = p.restart != Restart::kBias && (b.valid & ATT_O_COVARIANCE);
      for (int i = 0; i < 9; ++i) fi.cov0[static_cast<std::size_t>(i)] = b.cov[i];
    }
    fi.has_gyro_bias = true;
    fi.gyro_bias0 = {-e.b.x, -e.b.y, -e.b.z};
    forward_.initialize(pass_params(p), fi);
    auto &f = forward_.state;
    Eigen::Map<Eigen::Matrix<double, 6, 6>> P(f.P.data());
    P.bottomRightCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 6, 6>>(e.P.data()).bottomRightCorner<3, 3>();
    if (p.restart == Restart::kAll) take_references(e, f);
  }

  // The field references (norm, dip, and the clean field's) one pass learnt, as the start of another's.
  static void take_references(const Robust::State &from, Robust::State &to) {
    if (from.has_ref) {
      to.ref_norm = from.ref_norm;
      to.ref_dip = from.ref_dip;
      to.ref_n = from.ref_n;
      to.has_ref = true;
    }
    if (from.has_clean) {
      to.clean_norm = from.clean_norm;
      to.clean_dip = from.clean_dip;
      to.clean_n = from.clean_n;
      to.has_clean = true;
    }
  }

  // A pass's heading variance grown by (drift · age)², age = the time since its last heading update (in
  // the pass's direction of time).
  static void aged(const Params &p, const sdk::Sample *s, std::size_t n, std::vector<att_output> &o, bool reverse) {
    double age = 0.0;
    bool seen = false;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t k = reverse ? n - 1 - j : j;
      if (j > 0) {
        const std::size_t prev = reverse ? k + 1 : k - 1;
        age += std::fabs(static_cast<double>(s[k].raw->t_ns - s[prev].raw->t_ns)) * 1e-9;
      }
      const bool used = !(o[k].status & (ATT_ST_MAG_REJECTED | ATT_ST_MAG_SKIPPED));
      if (used) {
        age = 0.0;
        seen = true;
      }
      if (seen && (o[k].valid & ATT_O_COVARIANCE)) {
        const double g = p.drift * age;
        o[k].cov[8] += g * g;
      }
    }
  }

  // Step 3 for every sample: the outputs (without the lead) and the fused attitudes on the gyro's clock.
  static void fuse_all(const Params &p, const std::vector<att_output> &fwd, const std::vector<att_output> &bwd,
                       att_output *out, std::vector<pm::Q> &q, std::vector<bool> &have) {
    const std::size_t n = fwd.size();
    q.assign(n, pm::Q{});
    have.assign(n, false);
    for (std::size_t k = 0; k < n; ++k) {
      att_output &o = out[k];
      o.valid = fwd[k].valid;
      o.status = fwd[k].status;
      o.gyro_bias = fwd[k].gyro_bias;
      for (int i = 0; i < 9; ++i) o.cov[i] = fwd[k].cov[i];
      const bool f = has_attitude(fwd[k]) && p.pass != Pass::kBackward;
      const bool b = has_attitude(bwd[k]) && p.pass != Pass::kForward;
      pm::Q qs;
      Mat3 P;
      if (f && b && fuse(fwd[k], bwd[k], qs, P)) {
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) o.cov[3 * i + j] = P(i, j);
      } else if (f) {
        qs = pm::q4(fwd[k].q);
      } else if (b) {
        qs = pm::q4(bwd[k].q);
        o.valid = bwd[k].valid & ~static_cast<uint32_t>(ATT_O_GYRO_BIAS);
        o.status = (o.status & ~static_cast<uint32_t>(ATT_ST_UNINITIALIZED)) | ATT_ST_CONVERGING;
        for (int i = 0; i < 9; ++i) o.cov[i] = bwd[k].cov[i];
      }
      have[k] = f || b;
      q[k] = qs;
    }
  }

  static const sdk::Sample *copied(const sdk::Sample *s, std::size_t n, std::vector<att_sample> &raw,
                                   std::vector<sdk::Sample> &kept) {
    raw.resize(n);
    kept.assign(s, s + n);
    for (std::size_t k = 0; k < n; ++k) {
      raw[k] = *s[k].raw;
      kept[k].raw = &raw[k];
    }
    return kept.data();
  }

  // The magnetometer's latency behind the gyro for the mask: the forward pass's estimate (its offset included).
  double latency_for_mask(const Params &p) const { return forward_.mag_latency(pass_params(p)); }

  // Step 5: a field sample is disturbed when its norm, or its dip in the smoothed attitude (of the time the
  // field was measured, latency d earlier), is farther than the tolerances from the median over the whole
  // recording; the mask covers mask_margin seconds on both sides of every disturbed sample.
  std::vector<bool> disturbed(const Params &p, const sdk::Sample *s, std::size_t n, const std::vector<pm::Q> &q,
                              const std::vector<bool> &have, double d) const {
    std::vector<double> nm(n, 0.0), dip(n, 0.0);
    std::vector<bool> seen(n, false);
    const double down = ctx_.world_frame == ATT_FRAME_NED ? 1.0 : -1.0;
    const auto dl = static_cast<int64_t>(std::llround(d * 1e9));
    std::size_t j = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const att_sample &r = *s[k].raw;
      if (!sdk::usable(r, ATT_S_MAG, r.mag)) continue;
      const int64_t t = r.t_ns - dl;
      while (j + 1 < n && s[j + 1].raw->t_ns <= t) ++j;
      if (j > k || !have[j]) continue;
      const pm::V3 h = pm::rotate(q[j], pm::v3(r.mag));
      const double hxy = std::hypot(h.x, h.y);
      nm[k] = pm::norm(h);
      dip[k] = std::atan2(down * h.z, hxy);
      seen[k] = std::isfinite(nm[k]) && std::isfinite(dip[k]);
    }
    std::vector<double> a, b;
    for (std::size_t k = 0; k < n; ++k)
      if (seen[k]) {
        a.push_back(nm[k]);
        b.push_back(dip[k]);
      }
    std::vector<bool> bad(n, false);
    if (a.empty()) return bad;
    const double n0 = median(a), d0 = median(b);
    for (std::size_t k = 0; k < n; ++k)
      bad[k] = seen[k] && ((p.mask_norm > 0.0 && std::fabs(nm[k] - n0) > p.mask_norm) ||
                           (p.mask_dip > 0.0 && std::fabs(dip[k] - d0) > p.mask_dip));
    return dilated(s, n, bad, p.mask_margin);
  }

  static double median(std::vector<double> v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  }

  // `bad` widened by w seconds on both sides.
  static std::vector<bool> dilated(const sdk::Sample *s, std::size_t n, const std::vector<bool> &bad, double w) {
    std::vector<bool> m(n, false);
    const auto wn = static_cast<int64_t>(std::llround(w * 1e9));
    int64_t last = 0;
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
      if (bad[k]) {
        last = s[k].raw->t_ns;
        any = true;
      }
      m[k] = any && s[k].raw->t_ns - last <= wn;
    }
    any = false;
    for (std::size_t j = n; j-- > 0;) {
      if (bad[j]) {
        last = s[j].raw->t_ns;
        any = true;
      }
      if (any && last - s[j].raw->t_ns <= wn) m[j] = true;
    }
    return m;
  }

  // The samples with the held readings taken out (step 0): a sensor the host flags as held (ATT_S_*_HELD,
  // the same reading as at the previous sample) for longer than `gap` was held by the input across a gap in
  // that sensor's data; after the run's first sample its valid bit is cleared.
  static const sdk::Sample *without_held(const Params &p, const sdk::Sample *s, std::size_t n,
                                         std::vector<att_sample> &raw, std::vector<sdk::Sample> &kept) {
    if (!(p.gap > 0.0) || n == 0) return s;
    copied(s, n, raw, kept);
    const auto clear_runs = [&](uint32_t bit, uint32_t held_bit) {
      std::size_t a = 0;
      while (a < n) {
        std::size_t e = a + 1;
        if (raw[a].valid & bit)
          while (e < n && (raw[e].valid & bit) && (raw[e].valid & held_bit)) ++e;
        const double len = static_cast<double>(raw[e - 1].t_ns - raw[a].t_ns) * 1e-9;
        if (len > p.gap)
          for (std::size_t k = a + 1; k < e; ++k) raw[k].valid &= ~bit;
        a = e;
      }
    };
    clear_runs(ATT_S_GYRO, ATT_S_GYRO_HELD);
    clear_runs(ATT_S_ACCEL, ATT_S_ACCEL_HELD);
    clear_runs(ATT_S_MAG, ATT_S_MAG_HELD);
    return kept.data();
  }

  // A step without the gyro for longer than gyro_hold (robust then propagates with a zero rate): the
  // attitude-error covariance grows by gap_noise² dt, the motion being unknown.
  static void widen(const Params &p, uint32_t valid, double dt, double &absent, Robust &f) {
    if (valid & ATT_S_GYRO) {
      absent = 0.0;
      return;
    }
    if (!(dt > 0.0)) return;
    absent += dt;
    if (absent <= p.gyro_hold || !(p.gap_noise > 0.0) || !f.state.has_attitude) return;
    Eigen::Map<Eigen::Matrix<double, 6, 6>> P(f.state.P.data());
    P.topLeftCorner<3, 3>() += (p.gap_noise * p.gap_noise * dt) * Mat3::Identity();
  }

  static att_output blank() {
    att_output o{};
    o.hdr.type = ATT_T_OUTPUT;
    o.hdr.size = sizeof(att_output);
    return o;
  }

  // The field of sample k re-timed to t_k + d: interpolated between the magnetometer samples around it
  // (t: the samples' times in s).
  static bool retimed_mag(const sdk::Sample *s, const std::vector<double> &t, std::size_t k, double d, att_vec3 &out) {
    const att_sample &r = *s[k].raw;
    if (d == 0.0) {
      out = r.mag;
      return (r.valid & ATT_S_MAG) != 0;
    }
    const double tk = t[k] + d;
    const auto it = std::upper_bound(t.begin(), t.end(), tk);
    if (it == t.begin() || it == t.end()) return false;
    const auto m = static_cast<std::size_t>(it - t.begin()) - 1;
    const att_sample &a = *s[m].raw, &b = *s[m + 1].raw;
    if (!(a.valid & ATT_S_MAG) || !(b.valid & ATT_S_MAG)) return false;
    const double f = (tk - t[m]) / (t[m + 1] - t[m]);
    out = {a.mag.x + f * (b.mag.x - a.mag.x), a.mag.y + f * (b.mag.y - a.mag.y), a.mag.z + f * (b.mag.z - a.mag.z)};
    return true;
  }

  // Step 2: robust over the reversed samples, outputs back in forward order.
  void backward(const Params &p, const sdk::Sample *s, std::size_t n, const att_output &last,
                std::vector<att_output> &out, Robust::State &end) const {
    ::Params bp = pass_params(p);
    ::Params lp = bp;
    lp.mag_delay_offset = p.back_offset;
    const double d = p.align ? forward_.mag_latency(lp) : 0.0;
    bp.mag_delay_auto = false;
    bp.mag_delay = 0.0;
    sdk::Init bi;
    bi.world_frame = init_.world_frame;
    bi.has_mag_ref = init_.has_mag_ref;
    bi.mag_ref = init_.mag_ref;
    bi.has_gravity = init_.has_gravity;
    bi.gravity = init_.gravity;
    if (p.attitude_prior && has_attitude(last)) {  // from the forward pass's end, not from one sample
      bi.has_attitude = true;
      bi.q0 = last.q;
      if (last.valid & ATT_O_COVARIANCE) {
        bi.has_covariance = true;
        for (int i = 0; i < 9; ++i) bi.cov0[static_cast<std::size_t>(i)] = last.cov[i];
      }
    }
    if (p.bias_prior && (last.valid & ATT_O_GYRO_BIAS)) {
      bi.has_gyro_bias = true;
      bi.gyro_bias0 = {-last.gyro_bias.x, -last.gyro_bias.y, -last.gyro_bias.z};
    } else {
      bi.has_gyro_bias = init_.has_gyro_bias;
      bi.gyro_bias0 = {-init_.gyro_bias0.x, -init_.gyro_bias0.y, -init_.gyro_bias0.z};
    }
    Robust back(ctx_);
    back.initialize(bp, bi);
    // The field references the forward pass learnt, from its end of the recording.
    if (p.ref_prior) take_references(forward_.state, back.state);
    const int64_t t_sum = s[0].raw->t_ns + s[n - 1].raw->t_ns;
    std::vector<double> t(n);
    for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(s[k].raw->t_ns - s[0].raw->t_ns) * 1e-9;
    std::vector<att_vec3> mag(n);
    std::vector<bool> mag_ok(n);
    for (std::size_t k = 0; k < n; ++k) mag_ok[k] = retimed_mag(s, t, k, d, mag[k]);
    double absent = 0.0;  // s without the gyro
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t k = n - 1 - j;
      const att_sample &r = *s[k].raw, &g = *s[k + 1 < n ? k + 1 : k].raw;
      att_sample x = r;
      x.t_ns = t_sum - r.t_ns;
      x.valid = (r.valid & ~static_cast<uint32_t>(ATT_S_GYRO | ATT_S_MAG)) | (g.valid & ATT_S_GYRO) |
                (mag_ok[k] ? static_cast<uint32_t>(ATT_S_MAG) : 0u);
      x.gyro = {-g.gyro.x, -g.gyro.y, -g.gyro.z};
      x.mag = mag[k];
      const double dt = j == 0 ? 0.0 : static_cast<double>(s[k + 1].raw->t_ns - r.t_ns) * 1e-9;
      const sdk::Sample xs{&x, dt, j == 0, false};
      out[k].t_ns = r.t_ns;
      widen(p, x.valid, dt, absent, back);
      back.update(bp, xs, out[k]);
    }
    end = back.state;
  }

  // Step 4: the fused attitude at t_k + gyro_delay.
  static void lead(const Params &p, const sdk::Sample *s, std::size_t n, const std::vector<pm::Q> &q,
                   const std::vector<bool> &have, const std::vector<pm::V3> &rate, att_output *out) {
    const double d = p.gyro_delay;
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k) {
      pm::Q r = q[k];
      if (d > 0.0 && have[k]) {
        const int64_t t = s[k].raw->t_ns + static_cast<int64_t>(std::llround(d * 1e9));
        if (m < k) m = k;
        while (m + 1 < n && s[m + 1].raw->t_ns <= t) ++m;
        if (m + 1 < n && have[m] && have[m + 1]) {
          const double f =
              static_cast<double>(t - s[m].raw->t_ns) / static_cast<double>(s[m + 1].raw->t_ns - s[m].raw->t_ns);
          r = between(q[m], q[m + 1], f);
        } else {
          r = pm::normalized(q[k] * pm::exp_rotvec(d * rate[k]));
        }
      }
      out[k].q = pm::to_att(r);
    }
  }

  sdk::CreateContext ctx_;
  sdk::Init init_{};
  Robust forward_;
  bool started_ = false;  // an update_batch() call has had samples: the forward pass continues, no restart
};

}  // namespace

ATTITUDE_PLUGIN_LIBRARY(RobustSmoother)
