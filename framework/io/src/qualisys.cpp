// Qualisys (QTM) MAT-file reader (see qualisys.hpp for the format and conventions).
#include <attitude/core/error.hpp>
#include <attitude/core/path_nocase.hpp>
#include <attitude/core/stream.hpp>
#include <attitude/io/mat5_check.hpp>
#include <attitude/io/mat_file.hpp>
#include <attitude/io/qualisys.hpp>

#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

namespace attitude {
namespace {

namespace fs = std::filesystem;

struct MatCloser {
  void operator()(mat_t *m) const { Mat_Close(m); }
};
struct VarDeleter {
  void operator()(matvar_t *v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;


// Number of elements; a product that overflows (only a damaged file declares such dimensions) saturates, so
// that the checks against the data's byte count below refuse it.
std::size_t numel(const matvar_t *v) {
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i)
    if (__builtin_mul_overflow(n, v->dims[i], &n)) return std::numeric_limits<std::size_t>::max();
  return n;
}

std::string dims_text(const matvar_t *v) {
  std::string s;
  for (int i = 0; i < v->rank; ++i) s += (i ? "x" : "") + std::to_string(v->dims[i]);
  return s;
}

// Field `name` of the first element of struct `s`, or null. libmatio's Mat_VarGetStructFieldByName trusts the
// file: a struct whose field table or data is missing or short (a damaged file) makes it read through a null
// or dangling pointer. This checks every piece first.
const matvar_t *struct_field(const matvar_t *s, const char *name) {
  if (!s || s->class_type != MAT_C_STRUCT || !s->data) return nullptr;
  auto *sv = const_cast<matvar_t *>(s);
  const unsigned nfields = Mat_VarGetNumberOfFields(sv);
  char *const *names = Mat_VarGetStructFieldnames(sv);
  if (nfields == 0 || !names || numel(s) == 0) return nullptr;
  if (s->nbytes / sizeof(matvar_t *) < static_cast<std::size_t>(nfields)) return nullptr;
  const auto *fields = static_cast<matvar_t *const *>(s->data);
  for (unsigned i = 0; i < nfields; ++i)
    if (names[i] && std::strcmp(names[i], name) == 0) return fields[i];
  return nullptr;
}

// A field of a 1x1 struct; throws naming the field if absent.
const matvar_t *field(const matvar_t *s, const char *name, const std::string &what) {
  if (s->class_type != MAT_C_STRUCT) throw Error(what + ": not a struct");
  const matvar_t *f = struct_field(s, name);
  if (!f) throw Error(what + ": no field '" + name + "'");
  return f;
}

// All elements of a real double or single array of any rank, column-major.
std::vector<double> real_values(const matvar_t *v, const std::string &what) {
  if (v->isComplex) throw Error(what + ": complex values, expected a real array");
  const std::size_t n = numel(v);
  if (n > 0 && !v->data) throw Error(what + ": no data (truncated file?)");
  const std::size_t elem = v->class_type == MAT_C_SINGLE ? sizeof(float) : sizeof(double);
  if (v->nbytes / elem < n)
    throw Error(what + ": " + std::to_string(n) + " elements declared, " + std::to_string(v->nbytes) +
                " bytes of data (damaged file?)");
  std::vector<double> out(n);
  if (v->class_type == MAT_C_DOUBLE) {
    const double *p = static_cast<const double *>(v->data);
    for (std::size_t i = 0; i < n; ++i) out[i] = p[i];
  } else if (v->class_type == MAT_C_SINGLE) {
    const float *p = static_cast<const float *>(v->data);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
  } else {
    throw Error(what + ": MATLAB class " + std::to_string(v->class_type) + ", expected a double or single array");
  }
  return out;
}

double scalar_field(const matvar_t *s, const char *name, const std::string &what) {
  const std::string w = what + "." + name;
  const matvar_t *f = field(s, name, what);
  if (f->rank != 2 || numel(f) != 1) throw Error(w + ": shape " + dims_text(f) + ", expected a scalar");
  return matvar_to_matrix(f, w).data[0];
}

std::string char_text(const matvar_t *v) {
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return {};
  std::size_t n = numel(v);
  if (v->data_type == MAT_T_UINT8 || v->data_type == MAT_T_UTF8 || v->data_type == MAT_T_INT8)
    return std::string(static_cast<const char *>(v->data), std::min(n, v->nbytes));
  std::string s;
  if (v->data_type == MAT_T_UINT16 || v->data_type == MAT_T_UTF16) {
    n = std::min(n, v->nbytes / 2);
    const auto *p = static_cast<const uint16_t *>(v->data);
    for (std::size_t i = 0; i < n; ++i) s.push_back(p[i] < 128 ? static_cast<char>(p[i]) : '?');
  }
  return s;
}

std::string text_field(const matvar_t *s, const char *name) {
  return char_text(struct_field(s, name));
}

// A per-frame array of `k` values per body: B x k x N (rank 3) or k x N (rank 2, one body). Returns the
// values of body `b` as N rows of k, column-major per frame: out[k * i + j].
std::vector<double> per_frame(const matvar_t *v, std::size_t k, std::size_t b, std::size_t &frames, const std::string &what) {
  std::size_t bodies = 0, n = 0;
  if (v->rank == 3 && v->dims[1] == k) {
    bodies = v->dims[0];
    n = v->dims[2];
  } else if (v->rank == 2 && v->dims[0] == k) {
    bodies = 1;
    n = v->dims[1];
  } else {
    throw Error(what + ": shape " + dims_text(v) + ", expected B x " + std::to_string(k) + " x N or " + std::to_string(k) +
                " x N");
  }
  if (b >= bodies)
    throw Error(what + ": rigid body " + std::to_string(b) + " requested, the file has " + std::to_string(bodies));
  const std::vector<double> all = real_values(v, what);
  std::vector<double> out(k * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < k; ++j) out[k * i + j] = all[b + bodies * (j + k * i)];
  frames = n;
  return out;
}

}  // namespace

std::size_t MocapRecording::bad_frames() const {
  std::size_t n = 0;
  for (const Quat &q : attitude.q) n += !is_finite(q);
  return n;
}

namespace {

// The name of the QTM export struct: `variable` if given, else the file's only struct, else the struct named
// as the file (case-insensitive).
std::string export_struct_name(mat_t *mat, const std::string &path, const std::string &variable) {
  if (!variable.empty()) return variable;
  std::vector<std::string> structs;
  while (true) {
    VarPtr info(Mat_VarReadNextInfo(mat));
    if (!info) break;
    if (info->class_type == MAT_C_STRUCT && info->name) structs.emplace_back(info->name);
  }
  if (structs.empty()) throw Error(path + ": no struct variable (expected the QTM export struct)");
  if (structs.size() == 1) return structs.front();
  const std::string stem = fs::path(path).stem().string();
  std::string name;
  for (const auto &s : structs)
    if (iequals(s, stem)) name = s;
  if (name.empty())
    throw Error(path + ": " + std::to_string(structs.size()) + " struct variables and none is named '" + stem +
                "': name the variable to read");
  return name;
}

// The export's scalar fields: File, Timestamp, StartFrame, Frames and FrameRate, each checked.
void read_export_header(const matvar_t *sv, const std::string &what, MocapRecording &m) {
  m.file = text_field(sv, "File");
  m.timestamp = text_field(sv, "Timestamp");
  m.start_frame = scalar_field(sv, "StartFrame", what);
  const double frames = scalar_field(sv, "Frames", what);
  m.frame_rate_hz = scalar_field(sv, "FrameRate", what);
  // A motion-capture system's frame rate: 1 Hz to 10 kHz (the TyrEx recordings' is 100 or 150 Hz).
  if (!std::isfinite(m.frame_rate_hz) || m.frame_rate_hz < 1.0 || m.frame_rate_hz > 1e4) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", m.frame_rate_hz);
    throw Error(what + ".FrameRate: " + buf + " Hz, expected a frame rate in [1, 10000]");
  }
  // 2^32 frames: 2.3 years at 60 Hz (a count beyond it is a damaged file, and would not fit a size_t cast).
  if (!std::isfinite(frames) || frames < 0.0 || frames != std::floor(frames) || frames > 4294967296.0)
    throw Error(what + ".Frames: " + std::to_string(frames) + ", expected a non-negative integer up to 2^32");
  m.frames = static_cast<std::size_t>(frames);
}

// RigidBodies.Name of body `body` (a cell of names, or one name), empty if the file has none.
std::string rigid_body_name(const matvar_t *rb, std::size_t body) {
  const matvar_t *names = struct_field(rb, "Name");
  if (!names) return {};
  if (names->class_type != MAT_C_CELL) return char_text(names);
  // A cell's data is its elements' matvar_t pointers (checked against nbytes, as for struct fields).
  if (body < numel(names) && names->data && names->nbytes / sizeof(matvar_t *) > body)
    return char_text(static_cast<matvar_t *const *>(names->data)[body]);
  return {};
}

// The attitude (and, when `pos` is not empty, the position) of frame i at t = i / frame rate: rotation
// matrices that are not finite count as nan_frames, those that are not rotations (|R^T R - I| > 1e-3 or
// det <= 0) as invalid_frames, both NaN quaternions; positions from mm to m.
void frames_to_streams(const std::vector<double> &rot, const std::vector<double> &pos, std::size_t n, MocapRecording &m) {
  m.attitude.name = "mocap attitude";
  m.position.name = "mocap position";
  m.attitude.t.resize(n);
  m.attitude.q.resize(n);
  if (!pos.empty()) {
    m.position.t.resize(n);
    m.position.v.resize(n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / m.frame_rate_hz;
    m.attitude.t[i] = t;
    Mat3 R;
    bool finite = true;
    for (std::size_t j = 0; j < 9; ++j) {
      const double v = rot[9 * i + j];
      finite = finite && std::isfinite(v);
      R(static_cast<Eigen::Index>(j % 3), static_cast<Eigen::Index>(j / 3)) = v;  // column-major 3x3
    }
    if (!finite) {
      ++m.nan_frames;
      m.attitude.q[i] = nan_quat();
    } else if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() <= 0.0) {
      ++m.invalid_frames;
      m.attitude.q[i] = nan_quat();
    } else {
      m.attitude.q[i] = Quat(R).normalized();
    }
    if (!pos.empty()) {
      m.position.t[i] = t;
      m.position.v[i] = Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]) / 1000.0;  // mm -> m
    }
  }
}

}  // namespace

MocapRecording read_qualisys(const std::string &path, const std::string &variable, std::size_t body) {
  check_mat5_file(path);  // what libmatio would be asked to allocate, bounded before it reads anything
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw Error(path + ": cannot open as a MATLAB file (missing, unreadable or not a .mat file)");

  const std::string name = export_struct_name(mat.get(), path, variable);
  const std::string what = path + ": variable '" + name + "'";
  VarPtr sv(Mat_VarRead(mat.get(), name.c_str()));
  if (!sv) throw Error(what + ": missing or unreadable");
  if (sv->class_type != MAT_C_STRUCT || numel(sv.get()) != 1)
    throw Error(what + ": expected a 1x1 struct (QTM export), got class " + std::to_string(sv->class_type) + " of shape " +
                dims_text(sv.get()));

  MocapRecording m;
  m.name = name;
  m.path = path;
  read_export_header(sv.get(), what, m);

  const std::string rb_what = what + ".RigidBodies";
  const matvar_t *rb = field(sv.get(), "RigidBodies", what);
  if (rb->class_type != MAT_C_STRUCT || numel(rb) != 1) throw Error(rb_what + ": expected a 1x1 struct");
  m.body = rigid_body_name(rb, body);
  std::size_t n_rot = 0, n_pos = 0;
  const std::vector<double> rot = per_frame(field(rb, "Rotations", rb_what), 9, body, n_rot, rb_what + ".Rotations");
  std::vector<double> pos;
  if (struct_field(rb, "Positions")) {
    pos = per_frame(field(rb, "Positions", rb_what), 3, body, n_pos, rb_what + ".Positions");
    if (n_pos != n_rot)
      throw Error(rb_what + ".Positions: " + std::to_string(n_pos) + " frames, Rotations has " + std::to_string(n_rot));
  }
  if (n_rot != m.frames)
    throw Error(rb_what + ".Rotations: " + std::to_string(n_rot) + " frames, but field Frames says " + std::to_string(m.frames));
  frames_to_streams(rot, pos, n_rot, m);
  remove_sign_jumps(m.attitude.q);
  return m;
}

std::size_t apply_bad_intervals(MocapRecording &m, const std::vector<TimeInterval> &intervals) {
  const std::size_t before = m.bad_frames();
  for (const TimeInterval &iv : intervals) {
    if (!(iv.end >= iv.start))
      throw Error(m.path + ": bad interval " + std::to_string(iv.start) + "-" + std::to_string(iv.end) + ": end before start");
    mark_bad_interval(m.attitude, iv.start, iv.end);
  }
  // The listed stretches may hold glitches (the Swinging recording's has 160 deg jumps) on which the sign
  // continuity was built: redo it over what is left.
  remove_sign_jumps(m.attitude.q);
  return m.bad_frames() - before;
}

}  // namespace attitude
