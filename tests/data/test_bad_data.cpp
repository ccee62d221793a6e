// Damaged recordings through the smartphone pipeline: each kind of damage has a defined behaviour, an
// error naming the file and line, or a repair counted in the recording's warnings, and the filters' output
// stays finite whatever arrives. (Readers' malformed-line errors in detail: tests/unit/test_tyrex_reader_errors.cpp.)
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/smartphone/pipeline.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

const char *kRec = "Thibaud_Nexus5_NoDist_Texting";

// A dataset root holding one recording (its files copied, so they can be damaged), its ground truth,
// the WMM files and a one-line manifest.
struct Root {
  std::string dir;
  explicit Root(const std::string &name) : dir(test::temp_dir(name)) {
    const fs::path src = test::dataset_file("tyrex");
    fs::create_directories(fs::path(dir) / "android");
    fs::copy(src / "android" / kRec, fs::path(dir) / "android" / kRec, fs::copy_options::recursive);
    fs::create_directories(fs::path(dir) / "qualisys");
    fs::copy_file(src / "qualisys" / (std::string(kRec) + ".mat"), fs::path(dir) / "qualisys" / (std::string(kRec) + ".mat"));
    for (const char *c : {"calib_acc_Nexus5_d1", "calib_gyr_Nexus5_d1", "calib_mag_Nexus5_d1"})
      fs::create_directory_symlink(src / "android" / c, fs::path(dir) / "android" / c);
    std::istringstream m(read_file((src / "manifest.csv").string()));
    std::string line, out;
    std::getline(m, line);
    out = line + "\n";
    while (std::getline(m, line))
      if (line.rfind(std::string(kRec) + ",", 0) == 0) out += line + "\n";
    std::ofstream(fs::path(dir) / "manifest.csv") << out;
  }
  std::string file(const std::string &name) const { return (fs::path(dir) / "android" / kRec / name).string(); }
  // Rewrites a sensor file line by line.
  template <class Fn>
  void edit(const std::string &name, Fn &&fn) const {
    std::istringstream in(read_file(file(name)));
    std::string line, out;
    std::size_t n = 0;
    while (std::getline(in, line)) fn(++n, line, out);
    std::ofstream(file(name)) << out;
  }
  Recording build(CalibrationChoice c = CalibrationChoice::own) const {
    TyrexOptions o;
    o.acc = o.gyr = o.mag = c;
    o.root = dir;
    o.wmm_folder = test::dataset_file("wmm");
    std::vector<std::string> notices;
    const auto entries = tyrex_selection(o, notices);
    REQUIRE(entries.size() == 1);
    TyrexCalibrationCache cache;
    return build_tyrex_recording(o, entries[0], cache);
  }
};

double first_time(const std::string &line) { return std::stod(line.substr(0, line.find(' '))); }

// Every filter runs over the recording; all outputs with an attitude are finite and unit (the host checks
// it too), and each filter gives an attitude for most samples.
void all_filters_finite(const Recording &r) {
  for (const auto &f : test::plugins().filters()) {
    if (f.desc->capabilities & ATT_CAP_USES_DEVICE_ATTITUDE) continue;
    INFO(f.desc->id);
    FilterInstance inst(f);
    std::vector<att_output> outs;
    test::run_filter(inst, r, nullptr, &outs);
    std::size_t with = 0;
    for (const auto &o : outs) with += (o.valid & ATT_O_ATTITUDE) ? 1 : 0;
    CHECK(with > outs.size() / 2);
  }
}

}  // namespace

TEST_CASE("a gap in a stream: the sensor is absent where its last sample is too old", "[bad-data]") {
  const Root root("bad-gap");
  root.edit("gyroscope.txt", [](std::size_t, const std::string &l, std::string &out) {
    const double t = first_time(l);
    if (!(t > 50.0 && t < 52.0)) out += l + "\n";  // 2 s without gyro samples
  });
  const Recording r = root.build();
  REQUIRE(r.warnings.size() == 1);
  // 100 Hz grid, samples held for 0.5 s: about (2 - 0.5) * 100 = 150 grid samples without the gyro.
  CHECK_THAT(r.warnings[0], Contains("grid samples without the gyroscope"));
  const std::size_t n = std::stoul(r.warnings[0]);
  CHECK(n >= 145);
  CHECK(n <= 155);
  std::size_t no_gyro = 0;
  for (const auto &s : r.samples) no_gyro += (s.valid & ATT_S_GYRO) ? 0 : 1;
  CHECK(no_gyro == n);
  all_filters_finite(r);
}

TEST_CASE("a magnetometer that stops halfway: the grid ends with it, and a warning says so", "[bad-data]") {
  const Root root("bad-mag-stops");
  root.edit("magnetometer.txt", [](std::size_t, const std::string &l, std::string &out) {
    if (first_time(l) < 60.0) out += l + "\n";
  });
  const Recording r = root.build();
  bool warned = false;
  for (const auto &w : r.warnings) warned = warned || (w.find("the magnetometer ends") != std::string::npos);
  CHECK(warned);
  CHECK(static_cast<double>(r.samples.back().t_ns) * 1e-9 < 62.0);  // 60 s phone clock + tau 0.98 s
  all_filters_finite(r);
}

TEST_CASE("repeated, decreasing and non-finite samples are errors naming the file and line", "[bad-data]") {
  {
    const Root root("bad-duplicate");
    root.edit("accelerometer.txt", [](std::size_t n, const std::string &l, std::string &out) {
      out += l + "\n";
      if (n == 100) out += l + "\n";  // line 101 repeats line 100's time
    });
    CHECK_THROWS_WITH(root.build(), Contains("accelerometer.txt:101") && Contains("time"));
  }
  {
    const Root root("bad-nan");
    root.edit("magnetometer.txt", [](std::size_t n, const std::string &l, std::string &out) {
      if (n == 7) out += l.substr(0, l.find(' ')) + " nan 1 2 0 0 0\n";
      else out += l + "\n";
    });
    CHECK_THROWS_WITH(root.build(), Contains("magnetometer.txt:7"));
  }
}

TEST_CASE("saturated and zero readings pass through and every filter stays finite", "[bad-data]") {
  const Root root("bad-saturated");
  root.edit("gyroscope.txt", [](std::size_t, const std::string &l, std::string &out) {
    std::istringstream in(l);
    double v[7];
    for (double &x : v) in >> x;
    std::ostringstream o;
    o.precision(10);
    o << v[0];
    for (int k = 1; k < 7; ++k) o << " " << std::clamp(v[k], -0.5, 0.5);  // a +-0.5 rad/s full scale
    out += o.str() + "\n";
  });
  root.edit("magnetometer.txt", [](std::size_t, const std::string &l, std::string &out) {
    const double t = first_time(l);
    if (t > 30 && t < 31) out += l.substr(0, l.find(' ')) + " 0 0 0 0 0 0\n";  // 1 s of zero field
    else out += l + "\n";
  });
  const Recording r = root.build(CalibrationChoice::raw);  // raw: the zero reading stays zero
  all_filters_finite(r);
  // The zero field reaches the filters as a zero vector; they report the skipped correction.
  FilterInstance m = test::make_filter("madgwick");
  std::vector<att_output> outs;
  test::run_filter(m, r, nullptr, &outs);
  std::size_t skipped = 0;
  for (const auto &o : outs) skipped += (o.status & ATT_ST_MAG_SKIPPED) ? 1 : 0;
  CHECK(skipped >= 90);  // about 100 grid samples hold a zero reading
}
