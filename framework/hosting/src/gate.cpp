#include <attitude/core/error.hpp>
#include <attitude/hosting/gate.hpp>
#include <attitude/hosting/plugin_call.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>

namespace attitude {
namespace {

double norm(const att_vec3 &v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

struct Entry {
  std::size_t index;                // the sample
  std::vector<unsigned char> state; // before or after its update, as GateOptions::buffer says
  double age_s = 0.0;               // with step_s: the sum of the steps since it entered, its own included
  att_sample fed{};                 // the sample as the filter got it: its time on the filter's clock, its data
  int64_t fed_dt_ns = 0;            // the step the filter's clock advanced by for it (0 for the first sample)
};

std::string where(const std::vector<att_sample> &samples, std::size_t i) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "sample %zu (t = %.6f s)", i, static_cast<double>(samples[i].t_ns) * 1e-9);
  return buf;
}

bool unit(const att_output &o) {
  if (!(o.valid & ATT_O_ATTITUDE)) return true;
  const double n = std::sqrt(o.q.w * o.q.w + o.q.x * o.q.x + o.q.y * o.q.y + o.q.z * o.q.z);
  return std::isfinite(n) && std::fabs(n - 1.0) <= 1e-6;
}

}  // namespace

FilterInstance::RunStatus run_gated(FilterInstance &f, const std::vector<att_sample> &samples,
                                    std::vector<att_output> &outputs, const GateOptions &opt,
                                    const std::vector<double> &step_s, double timeout_s) {
  FilterInstance::RunStatus st;
  const auto t0 = std::chrono::steady_clock::now();
  outputs.assign(samples.size(), make_output());
  if (!step_s.empty() && step_s.size() != samples.size()) {
    st.ok = false;
    st.message = std::string(f.desc().id) + ": " + std::to_string(step_s.size()) + " step durations for " +
                 std::to_string(samples.size()) + " samples";
    return st;
  }
  if (f.desc().capabilities & ATT_CAP_NON_CAUSAL) {
    st.ok = false;
    st.code = ATT_E_UNSUPPORTED;
    const std::string id = f.desc().id;
    st.message = id +
                 ": a non-causal filter (ATT_CAP_NON_CAUSAL) cannot run inside the magnetometer gate, "
                 "which feeds it one sample at a time; run it without the gate";
    return st;
  }
  const bool given_steps = !step_s.empty();
  att_filter *raw = f.raw();
  const att_ext_state *ext = nullptr;
  if (opt.replay) {
    ext = static_cast<const att_ext_state *>(raw->get_extension(raw, ATT_EXT_STATE));
    if (!ext || ext->size < sizeof(att_ext_state) || !ext->state_size || !ext->save || !ext->load) {
      st.ok = false;
      st.message = std::string(f.desc().id) + ": cannot save its state (no \"" ATT_EXT_STATE "\" extension): the "
                   "replay of the magnetometer gate needs it";
      return st;
    }
  }
  auto fail = [&](std::size_t i, att_result r, const std::string &what) {
    st.ok = false;
    st.processed = i;
    st.message = std::string(f.desc().id) + ": " + where(samples, i) + ": " + what +
                 (r < 0 ? std::string(": ") + result_name(r) + ": " + f.last_error() : std::string());
    return st;
  };
  // A breach of the output's guard or an exception across the interface: the call's problem.
  std::string breach;
  auto update = [&](const att_sample &in, att_output &out) { return f.guarded_update(in, out, breach); };
  auto failed = [&](std::size_t i, att_result r, const std::string &what) {
    if (!breach.empty()) {
      st.ok = false;
      st.processed = i;
      st.message = std::string(f.desc().id) + ": " + where(samples, i) + ": " + breach;
      return st;
    }
    return fail(i, r, what);
  };
  auto save = [&](std::vector<unsigned char> &blob) -> att_result {
    const PluginCall call(f.desc().id, "state save");
    blob.resize(ext->state_size(raw));
    uint64_t written = 0;
    return ext->save(raw, blob.data(), blob.size(), &written);
  };
  // Current values of the replay parameters, to restore after each replay.
  std::vector<std::vector<double>> normal;
  for (const auto &[key, v] : opt.replay_params) normal.push_back(f.get_param(key));

  double reference = opt.reference_norm_uT;
  // repeat_oldest: every replay applies the oldest buffered sample once more; at the ABI time must
  // increase, so from then on the filter's clock runs ahead of the recording's (outputs keep the recording's
  // times). shift_ns is the filter's clock minus the recording's.
  int64_t shift_ns = 0;
  // With buffer: after and repeat_oldest (the authors' EKF variant), the replay applies each buffered sample
  // with the step it got when first processed, from the restored state's own time: the reference's FIFO keeps
  // each sample's dT and its replay applies it, the repeated oldest one included. (Shifting by the oldest
  // sample's period from the recording's times instead gives the repeated sample one period plus the shifts
  // of the replays between its saving and this replay: two periods when a second perturbation starts within
  // replay_s of a replay. MichelEkfF then differs from the reference by 0.16° and 0.58° in yaw on
  // Guillaume_iPhone4S_Dist_Phoning and _Swinging at 10 Hz.)
  const bool own_steps = opt.buffer == GateOptions::Buffer::kAfter && opt.repeat_oldest;
  int64_t fed_prev_ns = 0;    // the last time the filter got (its clock)
  bool have_fed = false;
  int64_t replay_end_ns = 0;  // the filter's clock after this step's replay
  double since = opt.wait_s;  // time since the last detection; starts expired
  bool prev_use = true;
  bool initialised = false;  // the filter has output an attitude
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t last_replayed = kNone;  // the last sample the replay of this step applied
  std::deque<Entry> buffer;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (timeout_s > 0 && i > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s)
      return fail(i, ATT_OK, "exceeded the time limit of " + std::to_string(timeout_s) + " s");
    att_sample s = samples[i];
    const bool has_mag = (s.valid & ATT_S_MAG) != 0;
    if (has_mag && !(reference > 0)) reference = norm(s.mag);
    const double dt = given_steps ? (i ? step_s[i] : 0.0)
                                  : i ? static_cast<double>(samples[i].t_ns - samples[i - 1].t_ns) * 1e-9 : 0.0;
    bool use = true;
    if (has_mag) {
      const bool detected = !(std::fabs(norm(s.mag) - reference) < opt.threshold_uT);
      since = detected ? 0.0 : since + dt;
      use = !detected && (!opt.wait || since >= opt.wait_s);
    }
    if (opt.replay && prev_use && !use && !buffer.empty()) {
      // Perturbation onset: back to the oldest buffered state, replay without the magnetometer.
      const Entry &oldest = buffer.front();
      att_result r = ATT_OK;
      {
        const PluginCall call(f.desc().id, "state load");
        r = ext->load(raw, oldest.state.data(), oldest.state.size());
      }
      if (r < 0) return fail(i, r, "restoring the state for the replay");
      for (std::size_t k = 0; k < opt.replay_params.size(); ++k) f.set_param(opt.replay_params[k].first, opt.replay_params[k].second);
      // With states kept after each update the restored state already includes the oldest sample; the
      // replay continues from the next one (time must increase at the ABI, so a sample cannot be applied
      // twice as the authors' EKF variant does).
      const bool skip_oldest = opt.buffer == GateOptions::Buffer::kAfter && !opt.repeat_oldest;
      int64_t clock = buffer.front().fed.t_ns;  // the restored state's time (after mode: the oldest's)
      for (std::size_t b = skip_oldest ? 1 : 0; b < buffer.size(); ++b) {
        const Entry &e = buffer[b];
        last_replayed = e.index;
        // replay_overwrites_current: the reference's FIFO keeps the data each step used, so the entry of a
        // replay's current sample holds the data (gyr, acc, dT) of the sample replayed last then, and a later
        // replay applies those (with the recording's data instead the 2 Hz benchmark's MichelEkfF moves by
        // 0.9° in QAD on Guillaume_Nexus5_Dist_BackPocket).
        att_sample past = opt.replay_overwrites_current ? e.fed : samples[e.index];
        if (own_steps) {
          clock += e.fed_dt_ns;
          past.t_ns = clock;
        } else {
          past.t_ns = samples[e.index].t_ns + shift_ns;
        }
        replay_end_ns = past.t_ns;
        past.valid &= ~static_cast<uint32_t>(ATT_S_MAG);
        // The buffer keeps each sample's state as it was first computed: a replay does not rewrite it (as the
        // authors' FIFO; rewriting it with the replayed states moves two of the 84 development recordings by
        // 0.25-0.54° when a second perturbation starts within replay_s of a replay).
        att_output scratch = make_output();
        r = update(past, scratch);
        if (r < 0) return failed(e.index, r, "replay");
      }
      for (std::size_t k = 0; k < opt.replay_params.size(); ++k) f.set_param(opt.replay_params[k].first, normal[k]);
    }
    const bool replayed_now = opt.replay && prev_use && !use && last_replayed != kNone;
    Entry e{i, {}, 0.0};
    const int64_t last_replayed_dt = replayed_now ? buffer.back().fed_dt_ns : 0;
    // The step the buffer's ages advance by (with step_s): the current one, or, when the replay overwrites the
    // current sample, the last replayed one's (the authors' EKF variant's loop overwrites its dT as well).
    const double age_step = given_steps && replayed_now && opt.replay_overwrites_current ? step_s[last_replayed] : dt;
    prev_use = use;
    if (replayed_now && opt.replay_overwrites_current) {
      // The authors' EKF variant: its replay loop leaves the last replayed sample's data in the variables the
      // current step then uses, so the current step applies that sample's gyro, accelerometer and
      // magnetometer (at the current time).
      const att_sample &last = samples[last_replayed];
      s.gyro = last.gyro;
      s.accel = last.accel;
      s.mag = last.mag;
      s.valid = (s.valid & ~static_cast<uint32_t>(ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG)) |
                (last.valid & static_cast<uint32_t>(ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG));
    }
    if (replayed_now && own_steps) {
      // The current step follows the replay by its own step, or with replay_overwrites_current by the last
      // replayed sample's (the reference's overwritten dT); the clock then keeps that offset.
      const int64_t step = opt.replay_overwrites_current ? last_replayed_dt : samples[i].t_ns - samples[i - 1].t_ns;
      shift_ns = replay_end_ns + step - samples[i].t_ns;
    }
    if (replayed_now) fed_prev_ns = replay_end_ns;  // the filter's clock is at the replay's end
    last_replayed = kNone;
    s.t_ns += shift_ns;
    e.fed = s;
    e.fed_dt_ns = have_fed ? s.t_ns - fed_prev_ns : 0;
    fed_prev_ns = s.t_ns;
    have_fed = true;
    if (!use) s.valid &= ~static_cast<uint32_t>(ATT_S_MAG);
    if (opt.replay && opt.buffer == GateOptions::Buffer::kBefore) {
      const att_result r = save(e.state);
      if (r < 0) return fail(i, r, "saving the state");
    }
    const att_result r = update(s, outputs[i]);
    if (r < 0) return failed(i, r, "update");
    outputs[i].t_ns = samples[i].t_ns;
    if (!unit(outputs[i])) {
      outputs[i].valid = 0;
      return fail(i, ATT_OK, "non-finite or non-unit attitude");
    }
    if (!use && has_mag) outputs[i].status |= ATT_ST_MAG_REJECTED;
    // The sample on which the filter took its first attitude is its initialisation, not an update (the
    // authors' code initialises from the first sample and buffers updates only): it never enters the
    // buffer, so a replay never restores an uninitialised state nor applies the first sample again at its
    // own time.
    const bool initialised_before = initialised;
    initialised = initialised || (outputs[i].valid & ATT_O_ATTITUDE) != 0;
    if (opt.replay && initialised_before) {
      if (opt.buffer == GateOptions::Buffer::kAfter) {
        const att_result rs = save(e.state);
        if (rs < 0) return fail(i, rs, "saving the state");
      }
      // Keep the samples younger than replay_s (the current one has age 0): replay_s f samples on a grid at
      // f Hz. (An entry of age exactly replay_s leaves: with it, the 2 Hz benchmark's gated EKF agrees with the
      // reference on 23 of the 84 development recordings instead of 29, and its mean moves 0.6° further off.)
      buffer.push_back(std::move(e));
      if (given_steps) {
        // The reference's FIFO, to the rounding: each entry's age is the running sum in double of the steps
        // since it entered, its own included (it enters with age 0, then every entry's age grows by the
        // current step); an entry leaves once its age exceeds replay_s. On a grid the sums tie with replay_s
        // (and wait_s) at 10 and 2 Hz, and their rounding decides as in the reference: with it MichelEkfF
        // agrees on 81 instead of 72 of the 84 development recordings at 10 Hz, 83 instead of 77 at 2 Hz. (Not
        // counting an entry's own step, one more entry at each tie, gives about 50 at both rates.)
        for (Entry &b : buffer) b.age_s += age_step;
        while (!buffer.empty() && buffer.front().age_s > opt.replay_s) buffer.pop_front();
      } else {
        while (!buffer.empty() &&
               static_cast<double>(samples[i].t_ns - samples[buffer.front().index].t_ns) * 1e-9 >= opt.replay_s - 1e-9)
          buffer.pop_front();
      }
    }
  }
  st.processed = samples.size();
  return st;
}

}  // namespace attitude
