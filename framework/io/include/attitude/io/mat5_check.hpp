// A structural check of a MATLAB level-5 file, run before libmatio reads it.
//
// libmatio trusts what a file declares: it allocates one matvar_t per struct field and cell element and a
// data buffer per matrix from the declared dimensions before it reads them, and it recurses once per
// nesting level. A damaged or hostile file of a few kilobytes (a compressed variable declaring millions of
// cells, a matrix declaring 2^31 doubles, cells nested a million deep) therefore costs gigabytes or the
// stack. check_mat5_file walks the file's tags itself (inflating compressed variables as a stream, nothing
// kept), and refuses, with an error naming the file, the byte offset and the variable, any file whose
// declarations are not backed by the bytes it holds or exceed the limits below. What passes costs libmatio
// at most about the limits' worth of memory.
//
// Level-5 only (both byte orders, compressed or not): version 7.3 (HDF5) and level-4 files are refused,
// since their parsers cannot be checked here.
#pragma once

#include <cstddef>
#include <string>

namespace attitude {

struct Mat5Limits {
  int max_depth = 32;                                   // nesting of structs and cells in one variable
  std::size_t max_matrices = std::size_t{1} << 16;      // matrices (each struct field, each cell) in the file
  std::size_t max_matrix_bytes = std::size_t{1} << 27;  // one matrix's data as libmatio holds it (128 MiB)
  std::size_t max_total_bytes = std::size_t{1} << 30;   // all matrices' data together (1 GiB)
};

// What the walk counted (for tests and diagnostics).
struct Mat5Summary {
  std::size_t variables = 0;   // top-level variables
  std::size_t matrices = 0;    // every matrix, nested ones included
  std::size_t data_bytes = 0;  // data as libmatio would hold it
  int depth = 0;               // deepest nesting seen (a top-level matrix is 1)
};

// Throws attitude::Error "<path>: ..." when the file cannot be read, is not a level-5 MAT file, or declares
// more than it holds or than `limits` allow.
Mat5Summary check_mat5_file(const std::string &path, const Mat5Limits &limits = {});

}  // namespace attitude
