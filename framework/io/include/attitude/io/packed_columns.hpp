// Columns of doubles held packed in memory: each column cut into blocks of kBlockRows values, each block
// deflated (zlib) apart, so that any rows can be read back, exactly, by inflating only their blocks.
// A long recording's samples and ground truth are held so (attitude/core/sample_source.hpp; BROAD's values
// pack to about a third of their size).
#pragma once

#include <cstddef>
#include <vector>

namespace attitude {

class PackedColumns {
 public:
  static constexpr std::size_t kBlockRows = 4096;

  // Appends a column of `rows` values (every column must have the same number); returns its index.
  std::size_t add(const double *values, std::size_t rows);
  std::size_t rows() const { return rows_; }
  std::size_t columns() const { return cols_.size(); }
  // Values [first, first + n) of column `col` into out[0, n), bitwise as added. Thread-safe.
  void read(std::size_t col, std::size_t first, std::size_t n, double *out) const;
  std::size_t packed_bytes() const;

 private:
  std::size_t rows_ = 0;
  std::vector<std::vector<std::vector<unsigned char>>> cols_;  // [column][block] -> deflated bytes
};

}  // namespace attitude
