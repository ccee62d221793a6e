// The peak memory of a program run as a child process: its maximum resident set size, as the kernel
// reports it to wait4() (getrusage's ru_maxrss of the child alone).
#pragma once

#include <string>
#include <vector>

namespace attitude::bench {

struct ChildRun {
  int status = -1;      // exit status (-1: it did not exit normally)
  double peak_mib = 0;  // ru_maxrss, MiB
  double seconds = 0;   // wall time
};

// Runs argv[0] with the arguments argv[1..], its standard output and error to `log` (appended).
ChildRun run_child(const std::vector<std::string> &argv, const std::string &log);

}  // namespace attitude::bench
