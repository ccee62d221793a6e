// attitude_install_check: the numeric steps of the install tests (tests/install/install_test.cmake), which
// CMake's script language cannot do. Exit status 0 when the check holds, 1 when it does not, 2 on bad usage
// or unreadable input; the reason goes to stderr.
//
//   broad-csv IN.mat OUT.csv        the BROAD trial as the CSV the C consumer reads (t,gx,...,qz): the IMU
//                                   values with %.17g (exact), t = the reader's t_ns printed as an exact
//                                   decimal of seconds, so that round(t * 1e9) gives the same t_ns back
//   compare A.csv B.csv TOL         two estimates files (t,qw,qx,qy,qz) have the same rows and times, and
//                                   every attitude agrees to TOL per component (up to the sign of q)
//   final EST.csv OUTPUT.txt TOL    the last attitude of an estimates file agrees to TOL per component with
//                                   the line "final attitude (w x y z): w x y z" of the C consumer's output
//   less METRICS.csv A B COLUMN     in a metrics table (filter,recording,...), filter A's COLUMN is smaller
//                                   than filter B's on every recording
#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/io/broad.hpp>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> split(const std::string &s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

std::vector<std::string> lines_of(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw attitude::Error(path + ": cannot read");
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) lines.push_back(l);
  return lines;
}

double number(const std::string &s, const std::string &where) {
  char *end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw attitude::Error(where + ": '" + s + "' is not a number");
  return v;
}

struct Row {
  std::string t;
  double q[4];
};

std::vector<Row> read_estimates(const std::string &path) {
  const auto lines = lines_of(path);
  if (lines.empty() || lines[0] != "t,qw,qx,qy,qz") throw attitude::Error(path + ": not an estimates file");
  std::vector<Row> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split(lines[i], ',');
    if (f.size() != 5) throw attitude::Error(path + ":" + std::to_string(i + 1) + ": expected 5 columns");
    Row r{f[0], {}};
    for (int k = 0; k < 4; ++k) r.q[k] = number(f[static_cast<std::size_t>(k) + 1], path + ":" + std::to_string(i + 1));
    rows.push_back(r);
  }
  return rows;
}

// Largest component difference of a and +-b (NaN rows must be NaN in both: 0, else infinity).
double distance(const double *a, const double *b) {
  const bool na = std::isnan(a[0]), nb = std::isnan(b[0]);
  if (na || nb) return na && nb ? 0.0 : INFINITY;
  double dp = 0.0, dm = 0.0;
  for (int k = 0; k < 4; ++k) {
    dp = std::max(dp, std::fabs(a[k] - b[k]));
    dm = std::max(dm, std::fabs(a[k] + b[k]));
  }
  return std::min(dp, dm);
}

int broad_csv(const std::string &in, const std::string &out) {
  const attitude::Recording r = attitude::read_broad(in);
  FILE *f = std::fopen(out.c_str(), "w");
  if (!f) throw attitude::Error(out + ": cannot write");
  std::fprintf(f, "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n");
  for (std::size_t i = 0; i < r.size(); ++i) {
    const att_sample &s = r.samples[i];
    const auto &q = r.truth[i];
    std::fprintf(
        f, "%" PRId64 ".%09" PRId64 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
        s.t_ns / 1000000000, s.t_ns % 1000000000, s.gyro.x, s.gyro.y, s.gyro.z, s.accel.x, s.accel.y, s.accel.z,
        s.mag.x, s.mag.y, s.mag.z, q.w(), q.x(), q.y(), q.z());
  }
  if (std::fclose(f) != 0) throw attitude::Error(out + ": write failed");
  std::printf("%s: %zu samples\n", out.c_str(), r.size());
  return 0;
}

int compare(const std::string &a, const std::string &b, double tol) {
  const auto ra = read_estimates(a), rb = read_estimates(b);
  if (ra.size() != rb.size()) {
    std::fprintf(stderr, "%s has %zu rows, %s has %zu\n", a.c_str(), ra.size(), b.c_str(), rb.size());
    return 1;
  }
  double worst = 0.0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    if (ra[i].t != rb[i].t) {
      std::fprintf(stderr, "row %zu: t %s vs %s\n", i + 2, ra[i].t.c_str(), rb[i].t.c_str());
      return 1;
    }
    const double d = distance(ra[i].q, rb[i].q);
    if (!(d <= worst)) {
      worst = d;
      at = i;
    }
  }
  std::printf("%zu rows; largest component difference %.3g (row %zu, t = %s s); tolerance %.3g\n", ra.size(), worst,
              at + 2, ra.empty() ? "-" : ra[at].t.c_str(), tol);
  return worst <= tol ? 0 : 1;
}

int final_attitude(const std::string &est, const std::string &output, double tol) {
  const auto rows = read_estimates(est);
  if (rows.empty()) throw attitude::Error(est + ": no rows");
  const std::string tag = "final attitude (w x y z): ";
  for (const auto &l : lines_of(output)) {
    if (l.compare(0, tag.size(), tag) != 0) continue;
    const auto f = split(l.substr(tag.size()), ' ');
    if (f.size() != 4) throw attitude::Error(output + ": expected 4 numbers after '" + tag + "'");
    double q[4];
    for (int k = 0; k < 4; ++k) q[k] = number(f[static_cast<std::size_t>(k)], output);
    const double d = distance(q, rows.back().q);
    std::printf(
        "C consumer %.17g %.17g %.17g %.17g\nattitude run %.12g %.12g %.12g %.12g (t = %s s)\n"
        "largest component difference %.3g; tolerance %.3g\n",
        q[0], q[1], q[2], q[3], rows.back().q[0], rows.back().q[1], rows.back().q[2], rows.back().q[3],
        rows.back().t.c_str(), d, tol);
    return d <= tol ? 0 : 1;
  }
  throw attitude::Error(output + ": no line '" + tag + "...'");
}

int less(const std::string &path, const std::string &a, const std::string &b, const std::string &column) {
  const auto lines = lines_of(path);
  if (lines.empty()) throw attitude::Error(path + ": empty");
  const auto header = split(lines[0], ',');
  const auto col = std::find(header.begin(), header.end(), column);
  if (header.size() < 2 || header[0] != "filter" || header[1] != "recording" || col == header.end())
    throw attitude::Error(path + ": no column '" + column + "' in a filter,recording,... table");
  const std::size_t c = static_cast<std::size_t>(col - header.begin());
  std::map<std::string, double> va, vb;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split(lines[i], ',');
    if (f.size() <= c) continue;
    if (f[0] == a) va[f[1]] = number(f[c], path);
    if (f[0] == b) vb[f[1]] = number(f[c], path);
  }
  if (va.empty() || va.size() != vb.size())
    throw attitude::Error(path + ": filters '" + a + "' and '" + b + "' not both found");
  int rc = 0;
  for (const auto &[rec, x] : va) {
    const double y = vb.at(rec);
    std::printf("%s: %s %s = %g, %s %s = %g\n", rec.c_str(), a.c_str(), column.c_str(), x, b.c_str(), column.c_str(),
                y);
    if (!(x < y)) rc = 1;
  }
  return rc;
}

}  // namespace

int main(int argc, char **argv) {
  try {
    const std::vector<std::string> a(argv + 1, argv + argc);
    if (a.size() == 3 && a[0] == "broad-csv") return broad_csv(a[1], a[2]);
    if (a.size() == 4 && a[0] == "compare") return compare(a[1], a[2], number(a[3], "TOL"));
    if (a.size() == 4 && a[0] == "final") return final_attitude(a[1], a[2], number(a[3], "TOL"));
    if (a.size() == 5 && a[0] == "less") return less(a[1], a[2], a[3], a[4]);
    std::fprintf(stderr,
                 "usage: %s broad-csv IN OUT | compare A B TOL | final EST OUTPUT TOL | less METRICS A B COLUMN\n",
                 argv[0]);
    return 2;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
