// CalibrationSet: YAML reading/writing and printing.
#include "calibration_internal.hpp"

#include <attitude/core/error.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/sensors/calibration.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

namespace attitude {

namespace {

const char *const kSensors[] = {"accelerometer", "gyroscope", "magnetometer"};

// Whether `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF) without C0
// or C1 control characters other than tab and without Unicode noncharacters (U+FDD0..U+FDEF and the last two
// code points of every plane, U+xxFFFE and U+xxFFFF): the text a name can be written back as and read to the
// same bytes. yaml-cpp writes a noncharacter as it is but reads it back as U+FFFD.
bool printable_utf8(const std::string &s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 && c != '\t') return false;
      if (c == 0x7f) return false;
      ++i;
      continue;
    }
    std::size_t len = 0;
    uint32_t cp = 0;
    if ((c & 0xe0) == 0xc0) {
      len = 2;
      cp = c & 0x1fu;
    } else if ((c & 0xf0) == 0xe0) {
      len = 3;
      cp = c & 0x0fu;
    } else if ((c & 0xf8) == 0xf0) {
      len = 4;
      cp = c & 0x07u;
    } else {
      return false;
    }
    if (i + len > s.size()) return false;
    for (std::size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3fu);
    }
    const uint32_t min_cp = len == 2 ? 0x80u : len == 3 ? 0x800u : 0x10000u;
    if (cp < min_cp || cp > 0x10ffffu || (cp >= 0xd800u && cp <= 0xdfffu) || (cp >= 0x80u && cp < 0xa0u)) return false;
    if ((cp >= 0xfdd0u && cp <= 0xfdefu) || (cp & 0xfffeu) == 0xfffeu) return false;  // noncharacters
    i += len;
  }
  return true;
}

SensorCalibration &sensor(CalibrationSet &s, int i) {
  return i == 0 ? s.accelerometer : i == 1 ? s.gyroscope : s.magnetometer;
}
const SensorCalibration &sensor(const CalibrationSet &s, int i) {
  return i == 0 ? s.accelerometer : i == 1 ? s.gyroscope : s.magnetometer;
}

std::string vec_yaml(const Vec3 &v) {
  return "[" + format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) + "]";
}

struct Reader {
  std::string source;

  [[noreturn]] void fail(const YAML::Node &n, const std::string &field, const std::string &msg) const {
    std::string where = source;
    if (n.IsDefined() && !n.Mark().is_null())
      where += ":" + std::to_string(n.Mark().line + 1) + ":" + std::to_string(n.Mark().column + 1);
    throw Error(where + ": " + field + ": " + msg);
  }

  double number(const YAML::Node &n, const std::string &field) const {
    if (!n.IsScalar()) fail(n, field, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception &) {
      fail(n, field, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  Vec3 vec(const YAML::Node &n, const std::string &field) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, field, "expected a list of 3 numbers");
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) v(static_cast<Eigen::Index>(i)) = number(n[i], field + "[" + std::to_string(i) + "]");
    return v;
  }

  SensorCalibration calib(const YAML::Node &n, const std::string &field) const {
    if (!n.IsMap()) fail(n, field, "expected a mapping with M and/or b");
    SensorCalibration c;
    for (const auto &kv : n) {
      const std::string key = kv.first.Scalar();
      if (key == "b") {
        c.b = vec(kv.second, field + ".b");
      } else if (key == "M") {
        const YAML::Node &m = kv.second;
        if (!m.IsSequence() || m.size() != 3) fail(m, field + ".M", "expected 3 rows of 3 numbers");
        for (std::size_t r = 0; r < 3; ++r)
          c.M.row(static_cast<Eigen::Index>(r)) = vec(m[r], field + ".M[" + std::to_string(r) + "]").transpose();
      } else {
        fail(kv.first, field, "unknown key '" + key + "' (expected M or b)");
      }
    }
    return c;
  }
};

}  // namespace

std::string to_yaml(const CalibrationSet &set) {
  std::ostringstream os;
  os << "# x = M (x_raw - b); M rows\n";
  if (!set.name.empty()) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << set.name;
    os << "name: " << e.c_str() << "\n";
  }
  for (int i = 0; i < 3; ++i) {
    const SensorCalibration &c = sensor(set, i);
    os << kSensors[i] << ":\n  M: [" << vec_yaml(c.M.row(0).transpose()) << ", " << vec_yaml(c.M.row(1).transpose())
       << ", " << vec_yaml(c.M.row(2).transpose()) << "]\n  b: " << vec_yaml(c.b) << "\n";
  }
  return os.str();
}

CalibrationSet calibration_set_from_yaml(const std::string &text, const std::string &source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException &e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  const Reader rd{source};
  CalibrationSet set;
  if (root.IsNull()) return set;
  if (!root.IsMap()) rd.fail(root, "calibration set", "expected a mapping (name, accelerometer, gyroscope, magnetometer)");
  for (const auto &kv : root) {
    const std::string key = kv.first.Scalar();
    if (key == "name") {
      if (!kv.second.IsScalar()) rd.fail(kv.second, "name", "expected a string");
      set.name = kv.second.Scalar();
      if (!printable_utf8(set.name)) rd.fail(kv.second, "name", "expected printable UTF-8 text");
      continue;
    }
    int which = -1;
    for (int i = 0; i < 3; ++i)
      if (key == kSensors[i]) which = i;
    if (which < 0)
      rd.fail(kv.first, "calibration set",
              "unknown key '" + key + "' (expected name, accelerometer, gyroscope or magnetometer)");
    sensor(set, which) = rd.calib(kv.second, key);
  }
  return set;
}

CalibrationSet read_calibration_set(const std::string &path) { return calibration_set_from_yaml(read_file(path), path); }

void write_calibration_set(const std::string &path, const CalibrationSet &set) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path + ": cannot write");
  out << to_yaml(set);
  out.close();
  if (!out) throw Error(path + ": write error");
}

std::ostream &operator<<(std::ostream &os, const SensorCalibration &c) {
  char buf[160];
  for (int r = 0; r < 3; ++r) {
    std::snprintf(buf, sizeof buf, "%s[% .6f % .6f % .6f]%s% .6f\n", r == 0 ? "M = " : "    ", c.M(r, 0), c.M(r, 1),
                  c.M(r, 2), r == 0 ? "  b = " : "      ", c.b(r));
    os << buf;
  }
  return os;
}

std::ostream &operator<<(std::ostream &os, const CalibrationSet &set) {
  os << "calibration set" << (set.name.empty() ? "" : " " + set.name) << " (x = M (x_raw - b))\n";
  for (int i = 0; i < 3; ++i) os << kSensors[i] << ":\n" << sensor(set, i);
  return os;
}

}  // namespace attitude
