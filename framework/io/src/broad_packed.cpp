// A BROAD MATLAB file read column by column into packed columns (attitude/io/packed_columns.hpp): the
// recording's samples and ground truth are never held whole, in memory or in libmatio's buffers
// (docs/streaming.md). Any file that is not plainly well-formed is read by read_broad_mat instead, whose
// errors (or recording) it then gives: the values and the errors are read_broad_mat's.
#include <attitude/core/error.hpp>
#include <attitude/core/sample_source.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/io/mat_file.hpp>
#include <attitude/io/packed_columns.hpp>
#include <cmath>
#include <filesystem>
#include <memory>

#include "broad_rows.hpp"

namespace attitude {
namespace {

using namespace broad_detail;

// Columns 0-8: gyro, accel, mag x/y/z; 9-12: opt_quat's w, x, y, z as stored (the ground truth is made
// from them as it is read, as read_broad_mat makes it: truth_of).
class BroadSource : public SampleSource {
 public:
  BroadSource(PackedColumns cols, double rate, std::string path)
      : cols_(std::move(cols)), rate_(rate), path_(std::move(path)) {}
  std::size_t size() const override { return cols_.rows(); }
  bool has_truth() const override { return true; }
  void read(std::size_t first, std::size_t n, att_sample *samples, Quat *truth) const override {
    std::vector<double> v(n);
    if (samples) {
      for (std::size_t k = 0; k < n; ++k) {
        samples[k] = make_sample(sample_time_ns(first + k, rate_));
        samples[k].valid = ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG;
      }
      att_vec3 att_sample::*vecs[3] = {&att_sample::gyro, &att_sample::accel, &att_sample::mag};
      double att_vec3::*axes[3] = {&att_vec3::x, &att_vec3::y, &att_vec3::z};
      for (std::size_t c = 0; c < 9; ++c) {
        cols_.read(c, first, n, v.data());
        for (std::size_t k = 0; k < n; ++k) samples[k].*vecs[c / 3].*axes[c % 3] = v[k];
      }
    }
    if (truth) {
      std::vector<double> w(n), x(n), y(n);
      cols_.read(9, first, n, w.data());
      cols_.read(10, first, n, x.data());
      cols_.read(11, first, n, y.data());
      cols_.read(12, first, n, v.data());
      for (std::size_t k = 0; k < n; ++k) truth[k] = truth_of(w[k], x[k], y[k], v[k], path_);
    }
  }

 private:
  PackedColumns cols_;
  double rate_;
  std::string path_;
};

// Reads and packs the file's columns; false when read_broad_mat must read it (anything unusual).
bool pack(const MatFile &f, Recording &r) {
  std::size_t n = 0, cols = 0, rows = 0;
  if (!f.double_shape("imu_gyr", n, cols) || cols != 3 || n < 2) return false;
  for (const char *v : {"imu_acc", "imu_mag"})
    if (!f.double_shape(v, rows, cols) || rows != n || cols != 3) return false;
  if (!f.double_shape("opt_quat", rows, cols) || rows != n || cols != 4) return false;
  if (n > (std::size_t{1} << 22)) return false;  // beyond what read_broad_mat accepts (2^24 values a matrix)
  const double rate = f.scalar("sampling_rate");
  if (!std::isfinite(rate) || rate < 1.0 || rate > 1e4) return false;
  {
    const MatMatrix move = f.matrix("movement");
    if (move.data.size() != n) return false;
    r.score_mask.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(move.data[i] == 0.0 || move.data[i] == 1.0)) return false;
      r.score_mask[i] = move.data[i] != 0.0 ? 1 : 0;
    }
  }
  // One column at a time is held unpacked (a 2-hour recording's: 16 MB).
  PackedColumns packed;
  std::vector<double> col(n);
  for (const char *v : {"imu_gyr", "imu_acc", "imu_mag"})
    for (std::size_t c = 0; c < 3; ++c) {
      if (!f.read_column(v, c, n, col.data())) return false;
      for (double x : col)
        if (!std::isfinite(x)) return false;
      packed.add(col.data(), n);
    }
  for (std::size_t c = 0; c < 4; ++c) {  // the ground truth as stored, one column per component
    if (!f.read_column("opt_quat", c, n, col.data())) return false;
    packed.add(col.data(), n);
  }
  col = std::vector<double>();
  auto source = std::make_shared<BroadSource>(std::move(packed), rate, f.path());
  std::vector<Quat> truth(PackedColumns::kBlockRows);
  for (std::size_t i = 0; i < n; i += truth.size())  // a damaged row throws: read_broad_mat then names it
    source->read(i, std::min(truth.size(), n - i), nullptr, truth.data());
  r.rate_hz = rate;
  r.stream = std::move(source);
  return true;
}

}  // namespace

Recording read_broad_mat_packed(const std::string &path) {
  Recording r;
  try {
    const MatFile f(path);
    if (!pack(f, r)) return read_broad_mat(path);
  } catch (const Error &) {
    return read_broad_mat(path);  // its error, naming the file and variable
  }
  r.name = std::filesystem::path(path).stem().string();
  r.source = path;
  set_info(r);
  check_recording(r);
  return r;
}

}  // namespace attitude
