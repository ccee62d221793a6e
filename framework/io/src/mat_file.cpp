#include <attitude/core/error.hpp>
#include <attitude/io/mat5_check.hpp>
#include <attitude/io/mat_file.hpp>

#include <matio.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace attitude {
namespace {

struct VarDeleter {
  void operator()(matvar_t *v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

// n elements of type T from src, which holds `bytes` bytes (a damaged file may declare more elements than it
// holds: an error, checked before anything is allocated).
template <class T>
void convert(const void *src, std::size_t n, std::size_t bytes, std::vector<double> &out, const std::string &what) {
  if (bytes / sizeof(T) < n)
    throw Error(what + ": " + std::to_string(n) + " elements declared, " + std::to_string(bytes) +
                " bytes of data (damaged file?)");
  const T *p = static_cast<const T *>(src);
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

}  // namespace

MatMatrix matvar_to_matrix(const matvar_t *v, const std::string &what) {
  if (v->isComplex) throw Error(what + ": complex values, expected a real matrix");
  if (v->rank != 2) throw Error(what + ": rank " + std::to_string(v->rank) + ", expected a 2-D matrix");
  MatMatrix m;
  m.rows = v->dims[0];
  m.cols = v->dims[1];
  std::size_t n = 0;
  if (__builtin_mul_overflow(m.rows, m.cols, &n)) throw Error(what + ": dimensions overflow (damaged file?)");
  // 2^24 values (a 1 kHz recording of 3 axes lasts 93 minutes): a damaged file's declared size is refused
  // before the conversion to double allocates eight bytes for each.
  constexpr std::size_t kMaxElements = std::size_t{1} << 24;
  if (n > kMaxElements)
    throw Error(what + ": " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + " values, more than the " +
                std::to_string(kMaxElements) + " a recording's matrix may hold (damaged file?)");
  if (n > 0 && !v->data) throw Error(what + ": no data (truncated file?)");
  auto as = [&](auto tag, const char *name, bool integer) {
    convert<decltype(tag)>(v->data, n, v->nbytes, m.data, what);
    m.class_name = name;
    m.integer = integer;
  };
  switch (v->class_type) {
    case MAT_C_DOUBLE: as(double{}, "double", false); break;
    case MAT_C_SINGLE: as(float{}, "single", false); break;
    case MAT_C_INT8: as(int8_t{}, "int8", true); break;
    case MAT_C_UINT8: as(uint8_t{}, "uint8", true); break;
    case MAT_C_INT16: as(int16_t{}, "int16", true); break;
    case MAT_C_UINT16: as(uint16_t{}, "uint16", true); break;
    case MAT_C_INT32: as(int32_t{}, "int32", true); break;
    case MAT_C_UINT32: as(uint32_t{}, "uint32", true); break;
    case MAT_C_INT64: as(int64_t{}, "int64", true); break;
    case MAT_C_UINT64: as(uint64_t{}, "uint64", true); break;
    default: throw Error(what + ": not a numeric matrix (MATLAB class " + std::to_string(v->class_type) + ")");
  }
  if (v->data_size <= 0) throw Error(what + ": invalid element size");
  return m;
}

MatFile::MatFile(const std::string &path) : path_(path) {
  check_mat5_file(path);  // what libmatio would be asked to allocate, bounded before it reads anything
  mat_ = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!mat_) throw Error(path + ": cannot open as a MATLAB file (missing, unreadable or not a .mat file)");
}

MatFile::~MatFile() {
  if (mat_) Mat_Close(mat_);
}

bool MatFile::has(const std::string &name) const {
  VarPtr v(Mat_VarReadInfo(mat_, name.c_str()));
  return v != nullptr;
}

MatMatrix MatFile::matrix(const std::string &name, std::size_t expected_cols) const {
  const std::string what = path_ + ": variable '" + name + "'";
  VarPtr v(Mat_VarRead(mat_, name.c_str()));
  if (!v) throw Error(what + ": missing or unreadable");
  MatMatrix m = matvar_to_matrix(v.get(), what);
  if (expected_cols && m.cols != expected_cols)
    throw Error(what + ": shape " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected N x " +
                std::to_string(expected_cols));
  return m;
}

MatMatrix MatFile::real_matrix(const std::string &name, std::size_t expected_cols) const {
  MatMatrix m = matrix(name, expected_cols);
  if (m.integer)
    throw Error(path_ + ": variable '" + name + "': integer class " + m.class_name +
                ", expected real values (double or single)");
  return m;
}

double MatFile::scalar(const std::string &name) const {
  const MatMatrix m = matrix(name);
  if (m.rows * m.cols != 1)
    throw Error(path_ + ": variable '" + name + "': shape " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                ", expected a scalar");
  return m.data[0];
}

bool MatFile::double_shape(const std::string &name, std::size_t &rows, std::size_t &cols) const {
  VarPtr v(Mat_VarReadInfo(mat_, name.c_str()));
  if (!v || v->class_type != MAT_C_DOUBLE || v->isComplex || v->rank != 2 || !v->dims) return false;
  rows = v->dims[0];
  cols = v->dims[1];
  return true;
}

bool MatFile::read_column(const std::string &name, std::size_t col, std::size_t rows, double *out) const {
  VarPtr v(Mat_VarReadInfo(mat_, name.c_str()));
  if (!v || v->class_type != MAT_C_DOUBLE || v->isComplex || v->rank != 2 || v->dims[0] != rows ||
      col >= v->dims[1] || rows > static_cast<std::size_t>(INT32_MAX) || col > static_cast<std::size_t>(INT32_MAX))
    return false;
  int start[2] = {0, static_cast<int>(col)}, stride[2] = {1, 1}, edge[2] = {static_cast<int>(rows), 1};
  return Mat_VarReadData(mat_, v.get(), out, start, stride, edge) == 0;
}

std::string MatFile::text(const std::string &name) const {
  VarPtr v(Mat_VarRead(mat_, name.c_str()));
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return {};
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i)
    if (__builtin_mul_overflow(n, v->dims[i], &n)) return {};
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

}  // namespace attitude
