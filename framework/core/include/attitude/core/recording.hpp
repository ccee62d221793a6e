// A recording as filters and metrics see it: one stream of samples on a common clock, the ground truth
// aligned to those samples, and the mask of samples that are scored.
#pragma once

#include <attitude/core/rotation.hpp>
#include <attitude/core/sample_source.hpp>
#include <attitude/plugin.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace attitude {

struct Recording {
  std::string name;    // e.g. "01_undisturbed_slow_rotation_A"
  std::string source;  // the file it was read from
  // Every file or folder read to make it (run.json records their files' absolute paths and sizes); empty =
  // `source` alone.
  std::vector<std::string> inputs;
  double rate_hz = 0;  // nominal sample rate (0 if irregular)
  std::vector<att_sample> samples;   // strictly increasing t_ns, ready for att_filter.update_batch
  std::vector<Quat> truth;           // q_world_from_body per sample; NaN components where unknown
  // When set, the samples and the ground truth are held here, packed, and read back in blocks; `samples`
  // and `truth` are then empty (a long recording's; materialized() fills them; docs/streaming.md).
  std::shared_ptr<const SampleSource> stream;
  std::vector<uint8_t> score_mask;   // 1 = sample is scored (e.g. BROAD's movement phases)
  // The duration of each sample's step in seconds (step_s[0] = 0, step_s[k] = the time from sample k-1 to k),
  // as the recording's reference implementation computes it, for the timers of the magnetometer gate
  // (run_gated). Empty = from t_ns. The smartphone pipeline sets the differences of its estimate times in
  // double (grid + offset), whose rounding breaks the gate's ties at 10 and 2 Hz as the reference's does.
  std::vector<double> step_s;
  // The norm of the quaternion each truth sample stands for in the QAD, where it is not 1 (empty = 1
  // everywhere; Euler angles and the BROAD errors always use the unit truth). Only the smartphone pipeline
  // sets it, with `lost_frames: as_reference`: its reference slerps towards a lost mocap frame's [0 0 0 0]
  // and scores the QAD against that shorter quaternion (see score()).
  std::vector<double> truth_norm;
  std::map<std::string, std::string> info;  // dataset, license, citation, groups, ...
  std::vector<std::string> warnings;        // what the reader or pipeline repaired or dropped, with counts

  // Reference vectors of the frame the filters run in (e.g. magnetic-north ENU from the WMM); when set,
  // they are given to every filter at initialize() (ATT_I_MAG_REF | ATT_I_GRAVITY).
  bool has_reference = false;
  Vec3 mag_ref{0.0, 0.0, 0.0};  // uT, world frame of the filters
  double gravity = 0.0;         // m/s^2
  // Applied on the left of every estimate before it is scored or written (the filters' world frame ->
  // the ground truth's, e.g. magnetic -> true north). Identity for BROAD.
  Quat output_rotation = Quat::Identity();

  std::size_t size() const { return stream ? stream->size() : samples.size(); }
  bool has_truth() const { return stream ? stream->has_truth() : !truth.empty(); }
};

// A zero-initialised sample of the current ABI size with the given time.
att_sample make_sample(int64_t t_ns);
// A zeroed att_output of the current ABI size.
att_output make_output();
// An att_init_info of the current ABI size with nothing flagged.
att_init_info make_init_info();

// Checks the invariants above (sizes agree, times strictly increase); throws Error naming `name`.
void check_recording(const Recording &r);

}  // namespace attitude
