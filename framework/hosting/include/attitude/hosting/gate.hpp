// The magnetometer gating technique of Michel et al. (PerCom 2017, the "F" filters), as a wrapper that
// works around any plugin:
//
//   detect  the magnetometer is used only while | |m_k| - |m_ref| | < threshold;
//   wait    after the last detection it stays off for `wait_s` seconds (the timer starts expired, so the
//           magnetometer is used from the first sample);
//   replay  when a perturbation starts (used at k-1, not at k), the filter's state of `replay_s` seconds ago
//           is restored and the buffered samples are processed again without the magnetometer, then the
//           current one. Needs the plugin's "attitude.state/1" extension.
//
// Samples "without the magnetometer" are the same samples with ATT_S_MAG cleared. Past outputs are not
// rewritten by a replay (the estimate at each time is what the filter knew then).
#pragma once

#include <attitude/hosting/filter_instance.hpp>

#include <string>
#include <utility>
#include <vector>

namespace attitude {

struct GateOptions {
  double threshold_uT = 15.0;      // detection band around the reference norm
  double reference_norm_uT = 0.0;  // |m_ref|; 0 = the norm of the first magnetometer sample
  bool wait = true;
  double wait_s = 2.0;
  bool replay = true;
  double replay_s = 3.0;
  // Which state a buffered sample keeps: the one before its update (the replay restores the state before
  // the oldest buffered sample and replays them all) or the one after it (the replay restores the state
  // after the oldest and replays the rest).
  enum class Buffer { kBefore, kAfter } buffer = Buffer::kBefore;
  // With Buffer::kAfter: replay the oldest sample too, i.e. apply it a second time, as the authors' EKF
  // variant does. Time must increase at the ABI, so after each replay the filter's clock runs one sample
  // period ahead of the recording's (the outputs keep the recording's times).
  bool repeat_oldest = false;
  // After a replay, the current sample is processed with the data (gyro, accelerometer, magnetometer) of the
  // last replayed sample, at the current time: the authors' EKF variant's replay loop overwrites the
  // current sample's variables. Off by default: a quirk to reproduce, not a technique.
  bool replay_overwrites_current = false;
  // Parameters set for the duration of a replay and restored afterwards (e.g. a larger gain).
  std::vector<std::pair<std::string, std::vector<double>>> replay_params;
};

// Runs all samples through the filter one by one with the gating above; a non-causal filter
// (ATT_CAP_NON_CAUSAL) is refused, the message naming it. Errors (including a filter without
// the state extension when replay is on) stop the run and are reported like FilterInstance::run's, with the
// same guards (guard bytes after each output, exceptions across the interface, exit() during a call) and,
// with timeout_s > 0, the same time limit (checked before each sample).
//
// step_s (Recording::step_s): each sample's step in seconds (step_s[0] unused), one per sample, or empty.
// Given, the wait timer sums these steps and each buffered sample has an age, the running sum of the steps
// since it entered (its own included), and leaves once the age exceeds replay_s: the reference's FIFO, whose
// ties with wait_s and replay_s on a grid its rounding decides. Empty, the steps come from t_ns and a
// sample leaves once it is replay_s older than the current one (to 1 ns).
FilterInstance::RunStatus run_gated(FilterInstance &f, const std::vector<att_sample> &samples,
                                    std::vector<att_output> &outputs, const GateOptions &options,
                                    const std::vector<double> &step_s = {}, double timeout_s = 0.0);

}  // namespace attitude
