// Reader for Qualisys Track Manager "Level 5 MAT-file" exports (libmatio), as the smartphone benchmark's
// ground truth (docs/benchmark-protocol.md section 3.3).
//
// The file holds one struct (named after the recording) with fields File, Timestamp, StartFrame, Frames,
// FrameRate, Trajectories, RigidBodies. RigidBodies.Rotations is B x 9 x N (rank 3; B bodies) or 9 x N:
// per frame the 3x3 rotation matrix in column-major order. The attitude of frame i is the unit quaternion
// q with R(q) = reshape(Rotations(:, i), 3, 3): it maps body (phone) vectors into the room frame, which the
// benchmark's room is surveyed to be ENU (at rest R(q) a_phone is about [0, 0, +9.7] m/s^2). The
// benchmark writes the same as q = dcm2quat(reshape(...)') with its transposed dcm2quat convention.
// Frame times are (0..N-1) / FrameRate on the mocap clock.
#pragma once

#include <attitude/core/stream.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace attitude {

// A closed time interval, s (e.g. a hand-listed bad stretch of ground truth, mocap clock).
struct TimeInterval {
  double start = 0, end = 0;  // start <= end
};

struct MocapRecording {
  std::string name;       // the struct variable's name
  std::string path;       // the file read
  std::string file;       // field File (the QTM file it was exported from)
  std::string timestamp;  // field Timestamp
  double start_frame = 0;
  std::size_t frames = 0;    // field Frames (checked against the arrays)
  double frame_rate_hz = 0;  // field FrameRate (60 in the benchmark)
  std::string body;          // RigidBodies.Name of the body read (may be empty)
  // q_room_from_body per frame, NaN on bad frames: a rotation with any NaN, or a finite matrix that is not
  // a rotation (max |R^T R - I| > 1e-3 or det R <= 0). Sign-continuous (remove_sign_jumps, attitude/sensors/align.hpp).
  QuatStream attitude;
  Vec3Stream position;              // RigidBodies.Positions in m (the file has mm), NaN where unknown
  std::size_t nan_frames = 0;       // frames whose rotation has a NaN
  std::size_t invalid_frames = 0;   // frames with a finite matrix that is not a rotation
  // The frames bad for scoring, i.e. with a NaN attitude: nan_frames + invalid_frames, plus whatever
  // apply_bad_intervals added.
  std::size_t bad_frames() const;
};

// Reads `path`. `variable` names the struct; "" = the file's only struct (if there are several, the one
// whose name equals the file's stem ignoring case). `body` picks a rigid body by 0-based index.
// Throws Error "<path>: ..." naming the variable/field for a missing field, a wrong shape or class, a
// non-positive frame rate, a frame count that disagrees with the arrays.
MocapRecording read_qualisys(const std::string &path, const std::string &variable = "", std::size_t body = 0);

// Sets the attitude of the frames the hand-listed intervals cover to NaN, with the benchmark's addBadValues
// rule (mark_bad_interval of attitude/sensors/align.hpp): for each [start, end], every frame from the first one with
// t >= start to the first one with t >= end, inclusive (to the last frame if none has t >= end). Returns the
// number of frames that became bad (frames already NaN are not counted). The sign continuity is then
// redone over the remaining frames. Positions are left as read.
// Throws Error if an interval has end < start.
std::size_t apply_bad_intervals(MocapRecording &m, const std::vector<TimeInterval> &intervals);

}  // namespace attitude
