// A small RAII reader for MATLAB level-5 / 7.3 files (libmatio) with errors that name the file and the
// variable. Shared by the BROAD and Qualisys readers.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

struct _mat_t;
struct matvar_t;

namespace attitude {

// A numeric matrix in column-major order (as MATLAB stores it).
struct MatMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> data;  // data[r + c * rows]
  const char *class_name = "double";  // the MATLAB class it was stored as ("double", "single", "int8", ...)
  bool integer = false;               // stored as an integer class
  double operator()(std::size_t r, std::size_t c) const { return data[r + c * rows]; }
};

class MatFile {
 public:
  explicit MatFile(const std::string &path);  // throws Error "<path>: cannot open ..."
  ~MatFile();
  MatFile(const MatFile &) = delete;
  MatFile &operator=(const MatFile &) = delete;

  const std::string &path() const { return path_; }
  bool has(const std::string &name) const;
  // A real numeric variable (any integer or floating class) of rank 2, converted to double.
  // expected_cols = 0 accepts any column count. Throws Error naming the file and variable.
  MatMatrix matrix(const std::string &name, std::size_t expected_cols = 0) const;
  // The same for a variable that holds measurements: an integer class (a sensor's raw counts, or a damaged
  // file) is refused, since its values are not in the units the reader expects.
  MatMatrix real_matrix(const std::string &name, std::size_t expected_cols = 0) const;
  double scalar(const std::string &name) const;
  // Without reading its values: the rows and columns of a real 2-D variable of class double; false when
  // the variable is absent or of another kind (the callers then read it whole, for its error).
  bool double_shape(const std::string &name, std::size_t &rows, std::size_t &cols) const;
  // Column `col` of such a variable (rows values) into out, read alone (a slab, libmatio's Mat_VarReadData:
  // a compressed variable is inflated up to the column's end, never held whole). False on failure.
  bool read_column(const std::string &name, std::size_t col, std::size_t rows, double *out) const;
  std::string text(const std::string &name) const;  // a char array; "" if absent

 private:
  std::string path_;
  _mat_t *mat_ = nullptr;
};

// Converts a numeric matvar_t (already read with data) to a column-major matrix; `what` names it in errors.
MatMatrix matvar_to_matrix(const matvar_t *v, const std::string &what);

}  // namespace attitude
