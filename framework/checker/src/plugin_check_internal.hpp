// Internals of the plugin checker shared by plugin_check.cpp (processes, report) and
// plugin_check_cases.cpp (the checks, run inside the child process).
#pragma once

#include <attitude/checker/plugin_check.hpp>
#include <string>
#include <vector>

namespace attitude::check_detail {

struct Outcome {
  CheckStatus status = CheckStatus::kFail;
  std::string reason;
  std::vector<std::string> filters;  // "descriptors": the filter ids of the library
};

// In the child: records what the check is doing, so that a crash or a timeout can name it ("crashed
// during: accel zero mid-run"). A no-op outside a checking child. Never call it while allocations are
// being counted (it writes to a pipe; it does not allocate, but keep the measured window minimal).
void note(const char *what);

// Runs one check in the calling process (the checker calls these in a child process).
Outcome run_library_check(const std::string &path, const std::string &check);
Outcome run_filter_check(const std::string &path, const std::string &filter, const std::string &check);

}  // namespace attitude::check_detail
