#include "long_broad.hpp"

#include <matio.h>

#include <attitude/core/error.hpp>
#include <attitude/io/mat_file.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace attitude::bench {
namespace {

namespace fs = std::filesystem;

// m (rows x cols, column-major) repeated `repeats` times down its rows.
std::vector<double> tile(const MatMatrix &m, std::size_t repeats) {
  std::vector<double> out(m.rows * repeats * m.cols);
  const std::size_t rows = m.rows * repeats;
  for (std::size_t c = 0; c < m.cols; ++c)
    for (std::size_t k = 0; k < repeats; ++k)
      for (std::size_t r = 0; r < m.rows; ++r) out[c * rows + k * m.rows + r] = m(r, c);
  return out;
}

void write_var(mat_t *mat, const std::string &out, const char *name, std::vector<double> &data, std::size_t rows,
               std::size_t cols) {
  std::size_t dims[2] = {rows, cols};
  matvar_t *v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), MAT_F_DONT_COPY_DATA);
  if (!v) throw Error(out + ": cannot create variable '" + std::string(name) + "'");
  const int r = Mat_VarWrite(mat, v, MAT_COMPRESSION_ZLIB);
  Mat_VarFree(v);
  if (r != 0) throw Error(out + ": cannot write variable '" + std::string(name) + "'");
}

void write_readme(const std::string &source, const std::string &out, std::size_t repeats, std::size_t n) {
  fs::path p(out);
  p.replace_extension(".README.txt");
  std::ofstream f(p);
  f << "This file was made from a trial of the Berlin Robust Orientation Estimation Assessment Dataset (BROAD):\n"
       "D. Laidig, M. Caruso, A. Cereatti, T. Seel. \"BROAD - A Benchmark for Robust Inertial Orientation\n"
       "Estimation.\" Data 2021, 6(7), 72. https://doi.org/10.3390/data6070072 - https://github.com/dlaidig/broad\n"
       "License: CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/). Cite the paper when you use it.\n\n"
       "What was changed: the samples of "
    << fs::path(source).filename().string() << " (imu_gyr, imu_acc, imu_mag, opt_quat, movement) repeated " << repeats
    << " times end to end (" << n
    << " samples), for a memory benchmark of the attitude project; sampling_rate kept; the other variables "
       "dropped. The joins between repeats are jumps in the motion: the file is no benchmark of accuracy.\n";
  if (!f) throw Error(p.string() + ": cannot write");
}

}  // namespace

std::size_t repeats_for(const std::string &source, double seconds) {
  const MatFile f(source);
  const MatMatrix gyr = f.real_matrix("imu_gyr", 3);
  const double rate = f.scalar("sampling_rate");
  return static_cast<std::size_t>(std::ceil(seconds * rate / static_cast<double>(gyr.rows)));
}

std::size_t write_long_broad(const std::string &source, const std::string &out, std::size_t repeats) {
  const MatFile f(source);
  const MatMatrix gyr = f.real_matrix("imu_gyr", 3), acc = f.real_matrix("imu_acc", 3),
                  mag = f.real_matrix("imu_mag", 3), quat = f.real_matrix("opt_quat", 4);
  MatMatrix move = f.matrix("movement");
  move.rows *= move.cols;
  move.cols = 1;
  double rate = f.scalar("sampling_rate");
  const std::size_t n = gyr.rows * repeats;
  const fs::path tmp = out + ".tmp";
  mat_t *mat = Mat_CreateVer(tmp.c_str(), nullptr, MAT_FT_MAT5);
  if (!mat) throw Error(out + ": cannot create");
  try {
    struct Var {
      const char *name;
      const MatMatrix &m;
    };
    for (const Var &v : {Var{"imu_gyr", gyr}, Var{"imu_acc", acc}, Var{"imu_mag", mag}, Var{"opt_quat", quat}}) {
      std::vector<double> data = tile(v.m, repeats);
      write_var(mat, out, v.name, data, n, v.m.cols);
    }
    // movement in its class (BROAD's is uint8)
    const std::vector<double> moving = tile(move, repeats);
    std::vector<uint8_t> bytes(moving.begin(), moving.end());
    std::size_t dims[2] = {n, 1};
    const bool u8 = std::string(move.class_name) == "uint8";
    std::vector<double> as_double = moving;
    matvar_t *v =
        u8 ? Mat_VarCreate("movement", MAT_C_UINT8, MAT_T_UINT8, 2, dims, bytes.data(), MAT_F_DONT_COPY_DATA)
           : Mat_VarCreate("movement", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, as_double.data(), MAT_F_DONT_COPY_DATA);
    if (!v || Mat_VarWrite(mat, v, MAT_COMPRESSION_ZLIB) != 0) {
      if (v) Mat_VarFree(v);
      throw Error(out + ": cannot write variable 'movement'");
    }
    Mat_VarFree(v);
    std::vector<double> r{rate};
    write_var(mat, out, "sampling_rate", r, 1, 1);
  } catch (...) {
    Mat_Close(mat);
    throw;
  }
  Mat_Close(mat);
  fs::rename(tmp, out);
  write_readme(source, out, repeats, n);
  return n;
}

}  // namespace attitude::bench
