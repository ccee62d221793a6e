// Every MATLAB file of the shared datasets (BROAD trials, Qualisys ground truth) and the trial the project
// ships passes the structure check that runs before libmatio (framework/io/src/mat5_check.cpp), well inside its
// limits: the limits refuse damaged files, never a real recording.
#include "support.hpp"

#include <attitude/io/mat5_check.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

using namespace attitude;
using namespace attitude::test;

TEST_CASE("every dataset MAT-file passes the structure check, far inside its limits", "[mat5]") {
  // Whatever the datasets hold (the folders follow the data, not a count of it): the shipped trial, every
  // BROAD trial, the six unpacked Qualisys files and, once unpacked, the development set's.
  std::vector<std::string> files = {source_dir() + "/datasets/broad/01_undisturbed_slow_rotation_A.mat"};
  std::vector<std::string> dirs = {dataset_file("broad/mat"), dataset_file("tyrex/qualisys")};
  if (!tyrex_dev().empty()) dirs.push_back(tyrex_dev() + "/qualisys");
  std::size_t per_dir_min = files.size();
  for (const std::string &dir : dirs) {
    std::size_t n = 0;
    for (const auto &e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".mat") {
        files.push_back(e.path().string());
        ++n;
      }
    INFO(dir);
    CHECK(n >= 1);  // a folder that the datasets name holds MAT-files
    per_dir_min = std::min(per_dir_min, n);
  }
  REQUIRE(per_dir_min >= 1);
  const Mat5Limits limits;
  std::ostringstream table;
  for (const std::string &f : files) {
    INFO(f);
    const Mat5Summary s = check_mat5_file(f);
    table << std::filesystem::path(f).filename().string() << ": " << s.variables << " variables, " << s.matrices
          << " matrices, depth " << s.depth << ", " << s.data_bytes << " bytes\n";
    CHECK(s.variables >= 1);
    CHECK(s.matrices * 64 < limits.max_matrices);
    CHECK(s.depth * 4 <= limits.max_depth);
    CHECK(s.data_bytes * 16 < limits.max_total_bytes);
  }
  SUCCEED(table.str());
}
