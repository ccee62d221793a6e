#include <zlib.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/io/packed_columns.hpp>
#include <cstring>

namespace attitude {
namespace {

// Level 1: BROAD's values pack to about the size level 6 gives, several times faster.
constexpr int kLevel = 1;

std::vector<unsigned char> deflate_block(const double *v, std::size_t n) {
  const uLong bytes = static_cast<uLong>(n * sizeof(double));
  uLongf size = compressBound(bytes);
  std::vector<unsigned char> out(size);
  if (compress2(out.data(), &size, reinterpret_cast<const Bytef *>(v), bytes, kLevel) != Z_OK)
    throw Error("packing samples: zlib compress2 failed");
  out.resize(size);
  out.shrink_to_fit();
  return out;
}

void inflate_block(const std::vector<unsigned char> &in, std::size_t n, double *out) {
  uLongf size = static_cast<uLongf>(n * sizeof(double));
  if (uncompress(reinterpret_cast<Bytef *>(out), &size, in.data(), static_cast<uLong>(in.size())) != Z_OK ||
      size != n * sizeof(double))
    throw Error("unpacking samples: zlib uncompress failed (damaged memory?)");
}

}  // namespace

std::size_t PackedColumns::add(const double *values, std::size_t rows) {
  if (!cols_.empty() && rows != rows_) throw Error("packing samples: columns of different lengths");
  rows_ = rows;
  std::vector<std::vector<unsigned char>> blocks;
  for (std::size_t b = 0; b < rows; b += kBlockRows)
    blocks.push_back(deflate_block(values + b, std::min(kBlockRows, rows - b)));
  cols_.push_back(std::move(blocks));
  return cols_.size() - 1;
}

void PackedColumns::read(std::size_t col, std::size_t first, std::size_t n, double *out) const {
  if (col >= cols_.size() || first > rows_ || n > rows_ - first) throw Error("unpacking samples: rows out of range");
  double block[kBlockRows];
  while (n > 0) {
    const std::size_t b = first / kBlockRows, begin = b * kBlockRows, len = std::min(kBlockRows, rows_ - begin);
    const std::size_t from = first - begin, take = std::min(n, len - from);
    if (from == 0 && take == len) {
      inflate_block(cols_[col][b], len, out);
    } else {
      inflate_block(cols_[col][b], len, block);
      std::memcpy(out, block + from, take * sizeof(double));
    }
    out += take;
    first += take;
    n -= take;
  }
}

std::size_t PackedColumns::packed_bytes() const {
  std::size_t s = 0;
  for (const auto &c : cols_)
    for (const auto &b : c) s += b.size();
  return s;
}

}  // namespace attitude
