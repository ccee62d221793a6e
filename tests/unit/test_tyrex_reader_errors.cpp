// The smartphone benchmark's readers on small folders written at test time: what a well-formed folder
// reads to (units, column choice, reordering, sign continuity, clocks), and that malformed input is an
// error naming the file and line. The real recordings are read in tests/data/test_tyrex_readers.cpp.
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/core/path_nocase.hpp>
#include <attitude/io/qualisys.hpp>
#include <attitude/smartphone/readers.hpp>

#include <catch2/catch.hpp>

#include <matio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace attitude;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

void write(const fs::path &p, const std::string &text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Rotation of `deg` about z as Android writes it: "x y z w" with w >= 0 (the rotation vector's w is
// computed as sqrt(1 - x^2 - y^2 - z^2)).
std::string android_rv(double t, double deg) {
  double w = std::cos(deg * kPi / 360.0), z = std::sin(deg * kPi / 360.0);
  if (w < 0) {
    w = -w;
    z = -z;
  }
  std::ostringstream s;
  s.precision(10);
  s << t << " 0 0 " << z << " " << w << " 0.17453292\n";
  return s.str();
}

// A well-formed Android folder; file names in mixed case on purpose.
fs::path android_folder(const fs::path &root) {
  const fs::path d = root / "Thibaud_Nexus5_NoDist_Texting";
  write(d / "Accelerometer.TXT", "0.10 0.1 0.2 9.8\n0.15 0.2 0.3 9.7\n0.20 0.3 0.4 9.6\n");
  write(d / "gyroscope.txt", "0.11 1 2 3 0.01 0.02 0.03\n0.16 4 5 6 0.01 0.02 0.04\n");
  write(d / "magnetometer.txt", "0.12 30 -70 370 60 -75 412\n0.22 31 -71 371 60 -75 413\n");
  write(d / "gyroscope-calibrated.txt", "0.13 0.99 1.98 2.97\n");
  write(d / "magnetometer-calibrated.txt", "0.14 -30 5 -41\n0.24 -31 6 -42\n");
  write(d / "rotation-vector.txt", android_rv(0.10, 170) + android_rv(0.15, 190) + android_rv(0.20, 200));
  write(d / "record.properties", "[Device]\nManufacturer = LGE\nModel = Nexus 5\n\n[Time]\nStartTime = 1464686052\n");
  write(d / "timeAlignment.txt", "  -2.5000000e+00\n");
  write(d / "linear-acceleration.txt", "this file is not read\n");
  return d;
}

fs::path ios_folder(const fs::path &root) {
  const fs::path d = root / "Thibaud_iPhone5_NoDist_Texting";
  write(d / "description.txt", "[Time]\nBootTime = 1000.5");  // no final newline, as in the benchmark
  write(d / "accelerometer.txt", "1000.6 0 0 -1\n1000.7 0.5 0 0\n");
  write(d / "gyroscope.txt", "1000.61 0.1 0.2 0.3\n1000.71 0.4 0.5 0.6\n");
  write(d / "magnetometer.txt", "1000.62 110 260 34\n");
  write(d / "magnetometer-calibrated.txt", "1000.63 7 -26 -33 2\n1000.73 7 -26 -33 1\n");
  write(d / "attitude.txt", "1000.64 1 0 0 0\n1000.74 0.7071 0 0.7071 0\n");
  return d;
}

// A temporary folder removed at the end of the test.
struct TempRoot {
  fs::path path;
  explicit TempRoot(const std::string &name) : path(test::temp_dir("tyrex-" + name)) {}
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempRoot(const TempRoot &) = delete;
  TempRoot &operator=(const TempRoot &) = delete;
};

bool same_attitude(const Quat &a, const Quat &b, double tol = 1e-9) {
  return std::fabs(std::fabs(a.normalized().dot(b.normalized())) - 1.0) < tol;
}

}  // namespace

TEST_CASE("Android folder: columns, units, reordering, sign continuity, tau kept apart", "[tyrex-reader]") {
  const TempRoot tmp_d("android-ok");
  const fs::path d = android_folder(tmp_d.path);
  const PhoneRecording r = read_android_recording(d.string());
  CHECK(r.name == "Thibaud_Nexus5_NoDist_Texting");
  CHECK(r.platform == PhonePlatform::android);
  REQUIRE(r.accelerometer.size() == 3);
  CHECK(r.accelerometer.t[0] == 0.10);
  CHECK(r.accelerometer.v[2] == Vec3(0.3, 0.4, 9.6));
  // gyroscope.txt "t wx wy wz bx by bz": the stream is columns 2-4, the OS bias columns 5-7.
  REQUIRE(r.gyroscope.size() == 2);
  CHECK(r.gyroscope.v[1] == Vec3(4, 5, 6));
  CHECK(r.gyroscope_os_bias.v[1] == Vec3(0.01, 0.02, 0.04));
  CHECK(r.gyroscope_os_bias.t == r.gyroscope.t);
  CHECK(r.magnetometer.v[0] == Vec3(30, -70, 370));
  CHECK(r.magnetometer_os_bias.v[1] == Vec3(60, -75, 413));
  CHECK(r.gyroscope_calibrated.v[0] == Vec3(0.99, 1.98, 2.97));
  CHECK(r.magnetometer_calibrated.v[1] == Vec3(-31, 6, -42));
  CHECK(r.magnetometer_calibrated_accuracy.empty());
  // rotation-vector.txt "x y z w" -> (w, x, y, z). The file holds 170, 190 and 200 deg about z written with
  // w >= 0, i.e. the 190 and 200 deg rows as -q. Made continuous, they are the rotations themselves:
  // (cos 95, 0, 0, sin 95) with w < 0, no jump between consecutive entries.
  REQUIRE(r.os_attitude.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const double deg = i == 0 ? 170 : i == 1 ? 190 : 200;
    const Quat want(std::cos(deg * kPi / 360), 0, 0, std::sin(deg * kPi / 360));
    CHECK((r.os_attitude.q[i].coeffs() - want.coeffs()).norm() < 1e-9);
  }
  CHECK(r.os_attitude.q[1].w() < 0);
  CHECK(r.os_attitude_accuracy[0] == Approx(0.17453292));
  // tau is returned, not applied.
  CHECK(r.has_time_alignment);
  CHECK(r.time_alignment_s == -2.5);
  CHECK(r.boot_time_s == 0.0);
  CHECK(r.properties.at("Device.Model") == "Nexus 5");
  CHECK(r.properties.at("Time.StartTime") == "1464686052");
  CHECK(read_phone_recording(d.string()).platform == PhonePlatform::android);  // detected
}

TEST_CASE("iOS folder: BootTime subtracted, acceleration from g with the sign flipped, +90 deg yaw to ENU",
          "[tyrex-reader]") {
  const TempRoot tmp_d("ios-ok");
  const fs::path d = ios_folder(tmp_d.path);
  const PhoneRecording r = read_ios_recording(d.string());
  CHECK(r.platform == PhonePlatform::ios);
  CHECK(r.boot_time_s == 1000.5);
  REQUIRE(r.accelerometer.size() == 2);
  CHECK(r.accelerometer.t[0] == Approx(0.1).margin(1e-9));
  // Lying face up, Core Motion reads (0, 0, -1) g; the specific force is +9.80665 m/s^2 along z.
  CHECK(r.accelerometer.v[0].isApprox(Vec3(0, 0, 9.80665), 1e-15));
  CHECK(r.accelerometer.v[1].isApprox(Vec3(-0.5 * 9.80665, 0, 0), 1e-15));
  CHECK(r.gyroscope.v[1] == Vec3(0.4, 0.5, 0.6));
  CHECK(r.gyroscope.t[0] == Approx(0.11).margin(1e-9));
  CHECK(r.gyroscope_calibrated.empty());
  CHECK(r.gyroscope_os_bias.empty());
  CHECK(r.magnetometer.v[0] == Vec3(110, 260, 34));
  CHECK(r.magnetometer_calibrated.v[1] == Vec3(7, -26, -33));
  CHECK(r.magnetometer_calibrated_accuracy == std::vector<double>{2, 1});
  CHECK(r.magnetometer_calibrated.t[1] == Approx(0.23).margin(1e-9));
  // attitude.txt "t w x y z" in Core Motion's frame (x magnetic north, z up). Identity there means the
  // phone's x axis points north; after q := q_z(90 deg) q it must point north in ENU, i.e. along y.
  REQUIRE(r.os_attitude.size() == 2);
  CHECK(r.os_attitude.t[0] == Approx(0.14).margin(1e-9));
  CHECK((r.os_attitude.q[0] * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-12);
  CHECK(same_attitude(r.os_attitude.q[0], Quat(std::cos(kPi / 4), 0, 0, std::sin(kPi / 4))));
  // 90 deg about the phone's y, then the yaw: the phone's z (out of the screen) is along Core Motion's x
  // (north), hence ENU y.
  CHECK((r.os_attitude.q[1] * Vec3::UnitZ() - Vec3::UnitY()).norm() < 1e-4);
  CHECK(r.os_attitude_accuracy.empty());
  CHECK_FALSE(r.has_time_alignment);
  CHECK(r.properties.at("Time.BootTime") == "1000.5");
  CHECK(read_phone_recording(d.string()).platform == PhonePlatform::ios);
}

TEST_CASE("phone readers: malformed lines are errors naming the file and line", "[tyrex-reader]") {
  SECTION("wrong column count") {
    const TempRoot tmp_d("bad-cols");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "Accelerometer.TXT", "0.10 0.1 0.2 9.8\n0.15 0.2 0.3 9.7\n0.20 0.3 0.4\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("Accelerometer.TXT:3: 3 columns, expected 4"));
  }
  SECTION("Android gyroscope without the bias columns") {
    const TempRoot tmp_d("bad-gyro");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "gyroscope.txt", "0.11 1 2 3\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("gyroscope.txt:1: 4 columns, expected 7"));
  }
  SECTION("non-numeric text") {
    const TempRoot tmp_d("bad-text");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "gyroscope.txt", "0.11 1 2 3 0.01 0.02 0.03\n0.16 4 abc 6 0.01 0.02 0.04\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("gyroscope.txt:2: column 3: 'abc' is not a number"));
  }
  SECTION("NaN") {
    const TempRoot tmp_d("bad-nan");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "magnetometer-calibrated.txt", "0.14 -30 5 -41\n0.24 nan 6 -42\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("magnetometer-calibrated.txt:2: column 2: 'nan' is not a number"));
  }
  SECTION("time not increasing") {
    const TempRoot tmp_d("bad-time");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "magnetometer.txt", "0.12 30 -70 370 60 -75 412\n\n0.12 31 -71 371 60 -75 413\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("magnetometer.txt:3: time 0.12 s is not after the previous sample's 0.12 s (line 1)"));
    write(d / "magnetometer.txt", "0.12 30 -70 370 60 -75 412\n0.11 31 -71 371 60 -75 413\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("magnetometer.txt:2: time 0.11 s is not after"));
  }
  SECTION("no samples") {
    const TempRoot tmp_d("bad-empty");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "gyroscope-calibrated.txt", "\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("gyroscope-calibrated.txt: no samples"));
  }
  SECTION("rotation vector that is not a unit quaternion") {
    const TempRoot tmp_d("bad-norm");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "rotation-vector.txt", android_rv(0.1, 10) + "0.2 0 0 0.3 0.4 0.17\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("rotation-vector.txt:2: quaternion norm 0.5, expected 1"));
  }
  SECTION("record.properties") {
    const TempRoot tmp_d("bad-ini");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "record.properties", "[Device]\ngarbage\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("record.properties:2: 'garbage' is neither [Section] nor key = value"));
    write(d / "record.properties", "[Device\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("record.properties:1: malformed section header"));
  }
  SECTION("timeAlignment.txt") {
    const TempRoot tmp_d("bad-tau");
    const fs::path d = android_folder(tmp_d.path);
    write(d / "timeAlignment.txt", "0.98\n0.5\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("timeAlignment.txt: 2 values, expected exactly one number"));
    write(d / "timeAlignment.txt", "0.98 s\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("timeAlignment.txt:1: 2 columns, expected 1"));
    // An implausible offset (docs/robustness.md): it would move every sample away from the ground truth.
    write(d / "timeAlignment.txt", "# offset\n1e300\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()),
                      Contains("timeAlignment.txt:2: offset 1e+300 s, expected a phone -> mocap offset within a day"));
    write(d / "timeAlignment.txt", "-86400.5\n");
    CHECK_THROWS_WITH(read_android_recording(d.string()), Contains("timeAlignment.txt:1: offset -86400.5 s"));
    write(d / "timeAlignment.txt", "-86400\n");
    CHECK(read_android_recording(d.string()).time_alignment_s == -86400.0);
  }
  SECTION("iOS: attitude line and description") {
    const TempRoot tmp_d("bad-ios");
    const fs::path d = ios_folder(tmp_d.path);
    write(d / "attitude.txt", "1000.64 1 0 0 0\n1000.74 0.7071 0 0.7071\n");
    CHECK_THROWS_WITH(read_ios_recording(d.string()), Contains("attitude.txt:2: 4 columns, expected 5"));
    write(d / "magnetometer-calibrated.txt", "1000.63 7 -26 -33\n");
    CHECK_THROWS_WITH(read_ios_recording(d.string()), Contains("magnetometer-calibrated.txt:1: 4 columns, expected 5"));
    write(d / "description.txt", "[Time]\nStart = 3\n");
    CHECK_THROWS_WITH(read_ios_recording(d.string()), Contains("description.txt: no BootTime in section [Time]"));
    write(d / "description.txt", "[Time]\nBootTime = soon\n");
    CHECK_THROWS_WITH(read_ios_recording(d.string()), Contains("description.txt: [Time] BootTime 'soon' is not a number"));
  }
}

TEST_CASE("phone readers: a missing file or folder is named", "[tyrex-reader]") {
  const TempRoot tmp_d("missing");
  const fs::path d = android_folder(tmp_d.path);
  fs::remove(d / "rotation-vector.txt");
  CHECK_THROWS_WITH(read_android_recording(d.string()),
                    Contains((d / "rotation-vector.txt").string() + ": missing (required in a Android recording folder"));
  fs::remove(d / "timeAlignment.txt");  // optional (the calibration folders have none)
  write(d / "rotation-vector.txt", android_rv(0.1, 10));
  CHECK_FALSE(read_android_recording(d.string()).has_time_alignment);
  const TempRoot tmp_i("missing-ios");
  const fs::path i = ios_folder(tmp_i.path);
  fs::remove(i / "description.txt");
  CHECK_THROWS_WITH(read_ios_recording(i.string()), Contains((i / "description.txt").string() + ": missing"));
  CHECK_THROWS_WITH(read_android_recording((d / "nope").string()), Contains("nope: not a folder"));
  const TempRoot tmp_e("unknown");
  const fs::path e = tmp_e.path;
  write(e / "accelerometer.txt", "0 0 0 9.8\n");
  CHECK_THROWS_WITH(read_phone_recording(e.string()), Contains("neither an iOS recording"));
}

TEST_CASE("paths are resolved ignoring letter case, an exact match first", "[tyrex-reader]") {
  const TempRoot tmp("nocase");
  const fs::path root = tmp.path;
  write(root / "ios" / "Jakob_iPhone4S_NoDist_Backpocket" / "attitude.txt", "x");
  write(root / "qualisys" / "Jakob_iPhone4S_NoDist_BackPocket.mat", "x");
  write(root / "dup" / "x.txt", "a");
  write(root / "dup" / "X.txt", "b");
  CHECK(resolve_path_nocase(root.string(), "ios/Jakob_iPhone4S_NoDist_BackPocket/ATTITUDE.txt") ==
        (root / "ios" / "Jakob_iPhone4S_NoDist_Backpocket" / "attitude.txt").string());
  CHECK(resolve_path_nocase(root.string(), "./Qualisys//jakob_iphone4s_nodist_backpocket.MAT") ==
        (root / "qualisys" / "Jakob_iPhone4S_NoDist_BackPocket.mat").string());
  CHECK(resolve_path_nocase(root.string(), "dup/X.txt") == (root / "dup" / "X.txt").string());  // exact wins
  CHECK_THROWS_WITH(resolve_path_nocase(root.string(), "dup/x.TXT"), Contains("'x.TXT' is ambiguous ignoring case"));
  CHECK_FALSE(find_path_nocase(root.string(), "ios/none/attitude.txt").has_value());
  CHECK_THROWS_WITH(resolve_path_nocase(root.string(), "ios/none/attitude.txt"),
                    Contains("ios/none/attitude.txt: not found (no entry 'none' in " + (root / "ios").string()));
  CHECK_THROWS_WITH(resolve_path_nocase(root.string(), "ios/../dup"), Contains("'..' is not allowed"));
  CHECK_THROWS_WITH(resolve_path_nocase(root.string(), "/etc"), Contains("is an absolute path"));
  CHECK(iequals("BackPocket", "backPOCKET"));
  CHECK_FALSE(iequals("BackPocket", "BackPockets"));
}

TEST_CASE("manifest: rows, intervals, and errors naming file and line", "[tyrex-reader]") {
  const TempRoot tmp("manifest");
  const fs::path d = tmp.path;
  const std::string header =
      "recording,folder,gt_file,platform,user,device,mag_perturbation,motion,calib_set,calib_acc,calib_gyr,calib_mag,"
      "bad_intervals\n";
  const std::string row1 =
      "A_Nexus5_NoDist_Swinging,android/A_Nexus5_NoDist_Swinging,qualisys/A_Nexus5_NoDist_Swinging.mat,android,a,Nexus5,"
      "0,swinging,N5d1,android/calib_acc_Nexus5_d1,android/calib_gyr_Nexus5_d1,android/calib_mag_Nexus5_d1,36.8-37.2\n";
  const std::string row2 =
      "B_iPhone5_Dist_AR,ios/B_iPhone5_Dist_AR,qualisys/B_iPhone5_Dist_AR.mat,ios,b,iPhone5,1,ar,i5d3,ios/ca,ios/cg,ios/cm,"
      "5.7-6.1;64-120\n";
  write(d / "m.csv", header + row1 + row2);
  const auto m = read_tyrex_manifest((d / "m.csv").string());
  REQUIRE(m.size() == 2);
  CHECK(m[0].platform == PhonePlatform::android);
  CHECK_FALSE(m[0].mag_perturbation);
  CHECK(m[0].calib_gyr == "android/calib_gyr_Nexus5_d1");
  REQUIRE(m[0].bad_intervals.size() == 1);
  CHECK(m[0].bad_intervals[0].start == 36.8);
  CHECK(m[0].bad_intervals[0].end == 37.2);
  CHECK(m[0].line == 2);
  CHECK(m[1].platform == PhonePlatform::ios);
  CHECK(m[1].mag_perturbation);
  REQUIRE(m[1].bad_intervals.size() == 2);
  CHECK(m[1].bad_intervals[1].start == 64.0);
  CHECK(find_manifest_entry(m, "b_iphone5_dist_ar").line == 3);
  CHECK_THROWS_WITH(find_manifest_entry(m, "C"), Contains("no recording 'C'"));

  const std::string p = (d / "bad.csv").string();
  write(p, header + row1 + "x,y\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:3: 2 fields, expected 13"));
  write(p, header + row1.substr(0, row1.find(",0,swinging")) + ",2,swinging,N5d1,a,b,c,\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:2: column 'mag_perturbation' is '2', expected 0 or 1"));
  write(p, header + row1.substr(0, row1.size() - 10) + "36.8-x\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:2: column 'bad_intervals': interval '36.8-x' is not 'start-end'"));
  write(p, header + row1.substr(0, row1.size() - 10) + "37.2-36.8\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("interval '37.2-36.8' ends before it starts"));
  write(p, header + row1 + row1);
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:3: recording 'A_Nexus5_NoDist_Swinging' already listed on line 2"));
  write(p, header + row2.substr(0, row2.find(",ios,b")) + ",windows,b,iPhone5,1,ar,i5d3,a,b,c,\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:2: column 'platform': platform 'windows'"));
  write(p, "recording,folder\n");
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:1: header has no column 'gt_file'"));
  write(p, header + "," + row1.substr(row1.find(',') + 1));
  CHECK_THROWS_WITH(read_tyrex_manifest(p), Contains("bad.csv:2: column 'recording' is empty"));
  CHECK_THROWS_WITH(read_tyrex_manifest((d / "none.csv").string()), Contains("none.csv: cannot read"));
  CHECK(parse_time_intervals(" ", "x").empty());
}

namespace {

// Writes a QTM-like MAT5 file: struct `name` with File, Timestamp, StartFrame, Frames, FrameRate and
// RigidBodies {Bodies, Name, Positions (1x3xN or 3xN), Rotations (1x9xN or 9xN)}.
struct QtmSpec {
  std::string name = "Rec";
  std::vector<double> rot;  // 9 per frame, column-major matrices
  std::vector<double> pos;  // 3 per frame, mm
  double rate = 60.0;
  double frames = -1;  // -1: number of frames
  bool rank3 = true;
  std::size_t rot_rows = 9;
  bool rigid_bodies = true;
};

matvar_t *dbl(const char *name, std::size_t rank, std::size_t *dims, const double *data) {
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(rank), dims, const_cast<double *>(data), 0);
}
matvar_t *chars(const char *name, const std::string &s) {
  std::size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char *>(s.data()), 0);
}

void write_qtm(const std::string &path, const QtmSpec &q) {
  mat_t *mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(mat);
  const std::size_t n = q.rot.size() / q.rot_rows;
  std::size_t one[2] = {1, 1};
  const char *rb_fields[] = {"Bodies", "Name", "Positions", "Rotations"};
  matvar_t *rb = Mat_VarCreateStruct("RigidBodies", 2, one, rb_fields, 4);
  const double bodies = 1, start = 1, frames = q.frames < 0 ? static_cast<double>(n) : q.frames;
  Mat_VarSetStructFieldByName(rb, "Bodies", 0, dbl("Bodies", 2, one, &bodies));
  matvar_t *names = Mat_VarCreate("Name", MAT_C_CELL, MAT_T_CELL, 2, one, nullptr, 0);
  Mat_VarSetCell(names, 0, chars("", "Nexus5-Handler"));
  Mat_VarSetStructFieldByName(rb, "Name", 0, names);
  std::size_t pd3[3] = {1, 3, n}, pd2[2] = {3, n}, rd3[3] = {1, q.rot_rows, n}, rd2[2] = {q.rot_rows, n};
  Mat_VarSetStructFieldByName(rb, "Positions", 0, q.rank3 ? dbl("Positions", 3, pd3, q.pos.data()) : dbl("Positions", 2, pd2, q.pos.data()));
  Mat_VarSetStructFieldByName(rb, "Rotations", 0, q.rank3 ? dbl("Rotations", 3, rd3, q.rot.data()) : dbl("Rotations", 2, rd2, q.rot.data()));
  const char *fields[] = {"File", "Timestamp", "StartFrame", "Frames", "FrameRate", "RigidBodies"};
  matvar_t *s = Mat_VarCreateStruct(q.name.c_str(), 2, one, fields, q.rigid_bodies ? 6 : 5);
  Mat_VarSetStructFieldByName(s, "File", 0, chars("File", "C:\\data\\rec.qtm"));
  Mat_VarSetStructFieldByName(s, "Timestamp", 0, chars("Timestamp", "2016-05-31, 11:11:58"));
  Mat_VarSetStructFieldByName(s, "StartFrame", 0, dbl("StartFrame", 2, one, &start));
  Mat_VarSetStructFieldByName(s, "Frames", 0, dbl("Frames", 2, one, &frames));
  Mat_VarSetStructFieldByName(s, "FrameRate", 0, dbl("FrameRate", 2, one, &q.rate));
  if (q.rigid_bodies) Mat_VarSetStructFieldByName(s, "RigidBodies", 0, rb);
  else Mat_VarFree(rb);
  REQUIRE(Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(s);
  Mat_Close(mat);
}

// Frames: identity; +90 deg about z; NaN; 2 I (not a rotation); 30 deg about x.
QtmSpec five_frames() {
  QtmSpec q;
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6), nan = std::nan("");
  // Column-major: the first three numbers are the first column, R e_x.
  q.rot = {1, 0, 0, 0, 1, 0, 0, 0, 1,            // identity
           0, 1, 0, -1, 0, 0, 0, 0, 1,           // Rz(90): e_x -> e_y, e_y -> -e_x
           nan, nan, nan, nan, nan, nan, nan, nan, nan,
           2, 0, 0, 0, 2, 0, 0, 0, 2,            // not a rotation
           1, 0, 0, 0, c, s, 0, -s, c};          // Rx(30): e_y -> (0, c, s)
  q.pos = {1000, 2000, 3000, 1100, 2000, 3000, nan, nan, nan, 0, 0, 0, 5, 6, 7};
  return q;
}

}  // namespace

TEST_CASE("Qualisys: column-major rotations, frame times, NaN and invalid frames, mm to m", "[tyrex-reader]") {
  const TempRoot tmp("qtm");
  const fs::path d = tmp.path;
  for (const bool rank3 : {true, false}) {
    QtmSpec spec = five_frames();
    spec.rank3 = rank3;
    const std::string path = (d / (rank3 ? "Some_Recording.mat" : "rank2.mat")).string();
    write_qtm(path, spec);
    const MocapRecording m = read_qualisys(path);  // the only struct, whatever its name
    CHECK(m.name == "Rec");
    CHECK(m.frame_rate_hz == 60.0);
    CHECK(m.frames == 5);
    CHECK(m.start_frame == 1.0);
    CHECK(m.file == "C:\\data\\rec.qtm");
    CHECK(m.timestamp == "2016-05-31, 11:11:58");
    CHECK(m.body == "Nexus5-Handler");
    REQUIRE(m.attitude.size() == 5);
    CHECK(m.attitude.t[3] == 3.0 / 60.0);
    CHECK(same_attitude(m.attitude.q[0], Quat::Identity()));
    // R(q) = reshape(Rotations(:, i), 3, 3): frame 1 takes the phone's x axis to the room's y axis (a
    // transposed reading would take it to -y).
    CHECK((m.attitude.q[1] * Vec3::UnitX() - Vec3::UnitY()).norm() < 1e-12);
    CHECK(!is_finite(m.attitude.q[2]));
    CHECK(!is_finite(m.attitude.q[3]));
    CHECK((m.attitude.q[4] * Vec3::UnitY() - Vec3(0, std::cos(kPi / 6), std::sin(kPi / 6))).norm() < 1e-12);
    CHECK(m.nan_frames == 1);
    CHECK(m.invalid_frames == 1);
    CHECK(m.bad_frames() == 2);
    CHECK(m.position.v[1].isApprox(Vec3(1.1, 2.0, 3.0)));
    CHECK(!m.position.v[2].allFinite());
  }
}

TEST_CASE("Qualisys: malformed files are errors naming the file and the field", "[tyrex-reader]") {
  const TempRoot tmp("qtm-bad");
  const fs::path d = tmp.path;
  const std::string p = (d / "bad.mat").string();
  QtmSpec s = five_frames();
  s.rate = 0;
  write_qtm(p, s);
  CHECK_THROWS_WITH(read_qualisys(p),
                    Contains("bad.mat: variable 'Rec'.FrameRate: 0 Hz, expected a frame rate in [1, 10000]"));
  // Implausible rates (docs/robustness.md): a millionth of a hertz, and more than a mocap system films.
  for (const auto &[rate, text] : {std::pair{1e-6, "1e-06 Hz"}, std::pair{20000.0, "20000 Hz"}}) {
    s = five_frames();
    s.rate = rate;
    write_qtm(p, s);
    CHECK_THROWS_WITH(read_qualisys(p),
                      Contains(std::string("'Rec'.FrameRate: ") + text + ", expected a frame rate in [1, 10000]"));
  }
  for (const double rate : {1.0, 10000.0}) {  // the bounds are accepted
    s = five_frames();
    s.rate = rate;
    write_qtm(p, s);
    CHECK(read_qualisys(p).frame_rate_hz == rate);
  }
  s = five_frames();
  s.frames = 7200;
  write_qtm(p, s);
  CHECK_THROWS_WITH(read_qualisys(p), Contains("'Rec'.RigidBodies.Rotations: 5 frames, but field Frames says 7200"));
  s = five_frames();
  s.rot.resize(40);
  s.rot_rows = 8;
  write_qtm(p, s);
  CHECK_THROWS_WITH(read_qualisys(p), Contains("RigidBodies.Rotations: shape 1x8x5, expected B x 9 x N or 9 x N"));
  s = five_frames();
  s.rigid_bodies = false;
  write_qtm(p, s);
  CHECK_THROWS_WITH(read_qualisys(p), Contains("bad.mat: variable 'Rec': no field 'RigidBodies'"));
  CHECK_THROWS_WITH(read_qualisys(p, "Other"), Contains("variable 'Other': missing"));
  write(d / "text.mat", "not a mat file");
  CHECK_THROWS_WITH(read_qualisys((d / "text.mat").string()), Contains("text.mat: cannot open as a MATLAB file"));
}

// addBadValues: from the first frame with t >= start to the first with t >= end, inclusive. At 60 Hz,
// [36.8, 37.2] is frames 2208 (t = 36.8) to 2232 (t = 37.2): 25 frames; [64, 120] over 7200 frames starts at
// 3840 and, no frame reaching 120 s, runs to the last one: 3360 frames.
TEST_CASE("Qualisys: hand-listed bad intervals mark frames as the benchmark's addBadValues", "[tyrex-reader]") {
  MocapRecording m;
  m.path = "synthetic";
  for (std::size_t i = 0; i < 7200; ++i) {
    m.attitude.t.push_back(static_cast<double>(i) / 60.0);
    m.attitude.q.push_back(Quat::Identity());
  }
  m.attitude.q[2210] = nan_quat();  // already bad: not counted again
  CHECK(apply_bad_intervals(m, {{36.8, 37.2}}) == 24);
  CHECK(is_finite(m.attitude.q[2207]));
  CHECK(!is_finite(m.attitude.q[2208]));
  CHECK(!is_finite(m.attitude.q[2232]));
  CHECK(is_finite(m.attitude.q[2233]));
  CHECK(apply_bad_intervals(m, {{64.0, 120.0}}) == 3360);
  CHECK(is_finite(m.attitude.q[3839]));
  CHECK(!is_finite(m.attitude.q[7199]));
  CHECK(m.bad_frames() == 25 + 3360);
  CHECK_THROWS_WITH(apply_bad_intervals(m, {{5.0, 4.0}}), Contains("synthetic: bad interval") && Contains("end before start"));
}

TEST_CASE("trial: manifest paths resolved ignoring case, truth with the listed intervals", "[tyrex-reader]") {
  const TempRoot tmp("trial");
  const fs::path root = tmp.path;
  const TempRoot tmp_phone("trial-phone");
  const fs::path phone = android_folder(tmp_phone.path);
  fs::create_directories(root / "android");
  fs::rename(phone, root / "android" / "A_Nexus5_NoDist_Backpocket");
  fs::create_directories(root / "qualisys");
  write_qtm((root / "qualisys" / "A_Nexus5_NoDist_BackPocket.mat").string(), five_frames());
  fs::create_directories(root / "android" / "calib_gyr_Nexus5_d1");
  ManifestEntry e;
  e.recording = "A_Nexus5_NoDist_BackPocket";
  e.folder = "android/A_Nexus5_NoDist_BackPocket";
  e.gt_file = "qualisys/A_Nexus5_NoDist_BackPocket.mat";
  e.platform = PhonePlatform::android;
  e.calib_gyr = "Android/Calib_Gyr_Nexus5_D1";
  e.bad_intervals = {{0.0, 0.0}};  // frame 0 alone (t = 0 >= 0 is the first frame with t >= end)
  const TyrexTrial t = read_tyrex_trial(root.string(), e);
  CHECK(t.phone.folder == (root / "android" / "A_Nexus5_NoDist_Backpocket").string());
  CHECK(t.phone.accelerometer.size() == 3);
  CHECK(t.truth.frames == 5);
  CHECK(t.listed_bad_frames == 1);
  CHECK(t.truth.bad_frames() == 3);
  CHECK(t.calib_gyr_folder == (root / "android" / "calib_gyr_Nexus5_d1").string());
  CHECK(t.calib_acc_folder.empty());
  e.calib_mag = "android/calib_mag_Nexus5_d1";
  CHECK_THROWS_WITH(read_tyrex_trial(root.string(), e), Contains("calib_mag_Nexus5_d1: not found"));
}
