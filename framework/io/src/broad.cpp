#include <attitude/core/error.hpp>
#include <attitude/core/json.hpp>
#include <attitude/io/broad.hpp>
#include <attitude/io/mat_file.hpp>
#include <attitude/io/text_reader.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "broad_rows.hpp"

namespace attitude {
namespace broad_detail {

namespace fs = std::filesystem;

constexpr const char *kCitation =
    "D. Laidig, M. Caruso, A. Cereatti, T. Seel, \"BROAD - A Benchmark for Robust Inertial Orientation "
    "Estimation\", Data 6(7), 72, 2021, https://doi.org/10.3390/data6070072";

// An IMU's sampling rate: 1 Hz to 10 kHz (BROAD's is 285.7 Hz).
void check_rate(double rate, const std::string &what) {
  if (!std::isfinite(rate) || rate < 1.0 || rate > 1e4) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", rate);
    throw Error(what + ": sampling rate " + buf + " Hz, expected a value in [1, 10000]");
  }
}

// The ground truth of one row: NaN components (or all zeros) mean none; a finite quaternion must be of unit
// norm within 1 % (BROAD's are within 1e-10): anything else is damaged, and would be scored as garbage.
Quat truth_of(double w, double x, double y, double z, const std::string &where) {
  const Quat q(w, x, y, z);
  if (!is_finite(q) || (w == 0 && x == 0 && y == 0 && z == 0)) return nan_quat();
  const double n = std::sqrt(std::fma(w, w, std::fma(x, x, std::fma(y, y, z * z))));
  if (!(std::fabs(n - 1.0) <= 0.01)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.6g", n);
    throw Error(where + ": ground-truth quaternion of norm " + buf + ", expected a unit quaternion (within 1 %)");
  }
  return q.normalized();
}

// BROAD CSV: the t column must be the sample times the declared rate gives (t0 + i / rate), within a
// quarter of a sample period.
void check_csv_time(double t, double t0, std::size_t i, double rate, const std::string &where) {
  const double expected = t0 + static_cast<double>(i) / rate;
  if (!std::isfinite(t) || !(std::fabs(t - expected) <= 0.25 / rate)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": column 't' is %.9g s, but sample %zu at the declared %.9g Hz is at %.9g s", t, i,
                  rate, expected);
    throw Error(where + buf + " (the times contradict sampling_rate_hz)");
  }
}

int64_t sample_time_ns(std::size_t i, double rate) {
  return static_cast<int64_t>(std::llround(static_cast<double>(i) * 1e9 / rate));
}

// The dataset's properties, and the trial's group and condition from BROAD's trial names,
// NN_<undisturbed|disturbed>_<condition>[_A|_B] (e.g. 28_disturbed_stationary_magnet_A: group disturbed,
// condition stationary_magnet); a name of another form gets neither.
void set_info(Recording &r) {
  r.info["dataset"] = "BROAD";
  r.info["license"] = "CC-BY-4.0";
  r.info["citation"] = kCitation;
  const std::string &n = r.name;
  const std::size_t a = n.find('_');
  if (a == 0 || a == std::string::npos || n.find_first_not_of("0123456789") != a) return;
  for (const char *group : {"undisturbed", "disturbed"}) {
    const std::string g = std::string(group) + "_";
    if (n.compare(a + 1, g.size(), g) != 0) continue;
    std::string condition = n.substr(a + 1 + g.size());
    if (condition.size() > 2 &&
        (condition.substr(condition.size() - 2) == "_A" || condition.substr(condition.size() - 2) == "_B"))
      condition.resize(condition.size() - 2);
    r.info["group"] = group;
    if (!condition.empty()) r.info["condition"] = condition;
  }
}

void check_finite_row(const double *v, std::size_t n, const std::string &what, std::size_t row) {
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(v[k]))
      throw Error(what + ": row " + std::to_string(row + 1) + ": non-finite value (IMU data must be finite)");
}

}  // namespace broad_detail

namespace {

using namespace broad_detail;
namespace fs = std::filesystem;

// The first damaged row of a BROAD MAT file: the row, which check (0 = IMU values, 1 = ground truth, 2 =
// movement: a row's checks in that order) and its message.
struct RowProblem {
  std::size_t row = SIZE_MAX;
  int check = 0;
  std::string message;
  void note(std::size_t i, int c, std::string m) {
    if (i < row || (i == row && c < check)) *this = RowProblem{i, c, std::move(m)};
  }
};

// The ground truth of each row (stops at the first damaged one, noted in `problem`).
std::vector<Quat> mat_truth(const MatMatrix &quat, const std::string &path, RowProblem &problem) {
  std::vector<Quat> truth;
  truth.reserve(quat.rows);
  try {
    for (std::size_t i = 0; i < quat.rows; ++i)
      truth.push_back(truth_of(quat(i, 0), quat(i, 1), quat(i, 2), quat(i, 3),
                               path + ": variable 'opt_quat': row " + std::to_string(i + 1)));
  } catch (const Error &e) {
    problem.note(truth.size(), 1, e.what());
    truth.resize(quat.rows, nan_quat());
  }
  return truth;
}

std::vector<uint8_t> mat_mask(const MatMatrix &move, const std::string &path, RowProblem &problem) {
  std::vector<uint8_t> mask(move.data.size(), 0);
  for (std::size_t i = 0; i < move.data.size(); ++i) {
    const double mv = move.data[i];
    if (!(mv == 0.0 || mv == 1.0)) {
      problem.note(i, 2,
                   path + ": variable 'movement': value " + std::to_string(mv) + " at row " + std::to_string(i + 1) +
                       ", expected 0 or 1");
      break;
    }
    mask[i] = mv != 0.0 ? 1 : 0;
  }
  return mask;
}

}  // namespace

// The variables are read one at a time, each released once its values are in the recording: the reading
// holds the recording and one variable, not every variable at once (docs/streaming.md). The errors are
// those of reading every variable first and then checking the rows in order.
Recording read_broad_mat(const std::string &path) {
  const MatFile f(path);
  Recording r;
  std::size_t n = 0;
  std::vector<std::string> shape_errors;  // reported after every variable is read, as before
  auto rows_of = [&](const MatMatrix &m, const char *name) {
    if (m.rows == n) return true;
    shape_errors.push_back(path + ": variable '" + name + "': " + std::to_string(m.rows) + " rows, expected " +
                           std::to_string(n) + " (as imu_gyr)");
    return false;
  };
  {
    const MatMatrix gyr = f.real_matrix("imu_gyr", 3);
    n = gyr.rows;
    r.samples.resize(n, make_sample(0));
    for (std::size_t i = 0; i < n; ++i) r.samples[i].gyro = {gyr(i, 0), gyr(i, 1), gyr(i, 2)};
  }
  for (const char *name : {"imu_acc", "imu_mag"}) {
    const MatMatrix m = f.real_matrix(name, 3);
    if (!rows_of(m, name)) continue;
    const bool acc = name[4] == 'a';
    for (std::size_t i = 0; i < n; ++i) (acc ? r.samples[i].accel : r.samples[i].mag) = {m(i, 0), m(i, 1), m(i, 2)};
  }
  RowProblem problem;
  {
    const MatMatrix quat = f.real_matrix("opt_quat", 4);
    if (rows_of(quat, "opt_quat")) r.truth = mat_truth(quat, path, problem);
  }
  {
    const MatMatrix move = f.matrix("movement");
    if (move.rows * move.cols != n)
      shape_errors.push_back(path + ": variable 'movement': " + std::to_string(move.rows * move.cols) +
                             " values, expected " + std::to_string(n));
    else
      r.score_mask = mat_mask(move, path, problem);
  }
  const double rate = f.scalar("sampling_rate");
  check_rate(rate, path + ": variable 'sampling_rate'");
  if (!shape_errors.empty()) throw Error(shape_errors.front());
  if (n < 2) throw Error(path + ": variable 'imu_gyr': " + std::to_string(n) + " rows, expected at least 2");

  r.name = fs::path(path).stem().string();
  r.source = path;
  r.rate_hz = rate;
  set_info(r);
  for (std::size_t i = 0; i < n && i <= problem.row; ++i) {
    att_sample &s = r.samples[i];
    s.t_ns = sample_time_ns(i, rate);
    s.valid = ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG;
    const double row[9] = {s.gyro.x, s.gyro.y, s.gyro.z, s.accel.x, s.accel.y, s.accel.z, s.mag.x, s.mag.y, s.mag.z};
    check_finite_row(row, 9, path + ": variables 'imu_gyr', 'imu_acc', 'imu_mag'", i);
  }
  if (!problem.message.empty()) throw Error(problem.message);
  check_recording(r);
  return r;
}

Recording read_broad_csv(const std::string &path) {
  TextTableOptions opt;
  opt.delimiter = ',';
  opt.header = true;
  opt.min_cols = 14;
  const TextTable t = read_text_table(path, opt);
  static const char *kCols[] = {"t", "gx", "gy", "gz", "ax", "ay", "az", "mx", "my", "mz", "qw", "qx", "qy", "qz"};
  if (t.header.size() != 14)
    throw Error(path + ":1: header has " + std::to_string(t.header.size()) + " columns, expected 14");
  for (std::size_t c = 0; c < 14; ++c)
    if (t.header[c] != kCols[c])
      throw Error(path + ":1: column " + std::to_string(c + 1) + " is '" + t.header[c] + "', expected '" + kCols[c] +
                  "'");
  const std::size_t n = t.rows();
  if (n < 2) throw Error(path + ": " + std::to_string(n) + " data rows, expected at least 2");

  // Sidecar: <stem>.meta.json beside the CSV.
  fs::path meta = fs::path(path);
  meta.replace_extension(".meta.json");
  std::error_code ec;
  if (!fs::is_regular_file(meta, ec))
    throw Error(meta.string() + ": cannot read (the CSV's sidecar with sampling_rate_hz and movement intervals)");
  const Json m = read_json_file(meta.string());
  const Json *rate_field = json_optional(m, "sampling_rate_hz");
  if (!rate_field || !rate_field->is_number())
    throw Error(meta.string() + ": field 'sampling_rate_hz': missing or not a number");
  const double rate = rate_field->get<double>();
  check_rate(rate, meta.string() + ": field 'sampling_rate_hz'");

  Recording r;
  r.name = fs::path(path).stem().string();
  r.source = path;
  r.inputs = {path, meta.string()};
  r.rate_hz = rate;
  set_info(r);
  r.score_mask.assign(n, 0);
  const Json *iv = json_optional(m, "movement_intervals_samples_half_open");
  if (!iv || !iv->is_array())
    throw Error(meta.string() + ": field 'movement_intervals_samples_half_open': missing or not a list");
  for (std::size_t k = 0; k < iv->size(); ++k) {
    const Json &pair = (*iv)[k];
    if (!pair.is_array() || pair.size() != 2)
      throw Error(meta.string() + ": field 'movement_intervals_samples_half_open': expected [start, end) pairs");
    if (!pair[0].is_number_integer() || !pair[1].is_number_integer())
      throw Error(meta.string() + ": field 'movement_intervals_samples_half_open': pair " + std::to_string(k + 1) +
                  ": expected integer sample indices");
    // Beyond long long: a number that no recording reaches (refused below as outside the samples).
    const auto index = [](const Json &x) {
      return x.is_number_unsigned() && x.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<long long>::max())
                 ? std::numeric_limits<long long>::max()
                 : x.get<long long>();
    };
    const long long a = index(pair[0]), b = index(pair[1]);
    if (a < 0 || b < a || static_cast<std::size_t>(b) > n)
      throw Error(meta.string() + ": movement interval [" + std::to_string(a) + ", " + std::to_string(b) +
                  ") outside the " + std::to_string(n) + " samples");
    for (long long i = a; i < b; ++i) r.score_mask[static_cast<std::size_t>(i)] = 1;
  }
  r.samples.reserve(n);
  r.truth.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    att_sample s = make_sample(sample_time_ns(i, rate));
    s.valid = ATT_S_GYRO | ATT_S_ACCEL | ATT_S_MAG;
    s.gyro = {t.at(i, 1), t.at(i, 2), t.at(i, 3)};
    s.accel = {t.at(i, 4), t.at(i, 5), t.at(i, 6)};
    s.mag = {t.at(i, 7), t.at(i, 8), t.at(i, 9)};
    for (std::size_t c = 1; c <= 9; ++c)
      if (!std::isfinite(t.at(i, c)))
        throw Error(path + ":" + std::to_string(t.lines[i]) + ": column '" + kCols[c] + "' is not finite");
    check_csv_time(t.at(i, 0), t.at(0, 0), i, rate, path + ":" + std::to_string(t.lines[i]));
    r.samples.push_back(s);
    r.truth.push_back(
        truth_of(t.at(i, 10), t.at(i, 11), t.at(i, 12), t.at(i, 13), path + ":" + std::to_string(t.lines[i])));
  }
  check_recording(r);
  return r;
}

Recording read_broad(const std::string &path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".mat") return read_broad_mat(path);
  if (ext == ".csv") return read_broad_csv(path);
  throw Error(path + ": unknown BROAD file type '" + ext + "', expected .mat or .csv");
}

}  // namespace attitude
