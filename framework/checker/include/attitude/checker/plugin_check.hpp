// `attitude check-plugin`: a conformance checker for plugin authors (in the spirit of clap-validator).
//
// check_plugin() runs a fixed list of checks against one plugin file and reports each one as passed,
// failed (with the reason) or skipped (not applicable, with the reason). Every check runs in its own
// child process (fork, then the check, then _exit): the parent never loads the plugin, so a plugin that
// crashes is reported as "crashed (signal N: name)" and one that hangs as "timed out after S s" (the
// child is killed), and the remaining checks still run.
//
// Library checks: load (dlopen, entry symbol), negotiate (version ranges, idempotence, deinit cycles),
// descriptors (the loader's validate_library / validate_filter_desc). Then, for every filter of the
// library: create, parameters, parameter-ranges, runtime-parameters, update-before-initialize,
// time-order, reinitialize, hostile-inputs, output-fields, determinism, synthetic-recording,
// update-batch, state, realtime (see plugin_checks() for what each one verifies).
//
// Allocation counting (check "realtime", for filters declaring ATT_CAP_REALTIME_SAFE): the executable
// that links this file interposes the C allocator entry points (malloc, calloc, realloc, free, memalign,
// posix_memalign, aligned_alloc, valloc, pvalloc, reallocarray), forwarding to glibc's __libc_* functions.
// Every allocation in the process ends there: a C plugin's malloc, C++ operator new/new[] (libstdc++'s
// operators call malloc / aligned_alloc through the dynamic symbol table, which resolves to the
// executable's definitions first), and the C library's own strdup & co. The counter is armed only inside
// the checking child, around the update()/update_batch() calls; outside it the functions are a plain
// pass-through. Under AddressSanitizer (which owns malloc) the interposer is compiled out and the check is
// skipped with that reason.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace attitude {

enum class CheckStatus { kPass, kFail, kSkip };

struct CheckResult {
  std::string filter;  // "" for library-level checks
  std::string check;   // e.g. "negotiate"
  CheckStatus status = CheckStatus::kFail;
  std::string reason;  // failed/skipped: why; passed: what was verified
  double seconds = 0.0;
};

struct PluginCheckOptions {
  double timeout_s = 10.0;           // per check; the child is killed after it
  std::vector<std::string> filters;  // check only these filter ids (empty: all)
  std::vector<std::string> checks;   // run only these checks (empty: all)
};

struct PluginCheckReport {
  std::string path;
  std::vector<CheckResult> results;
  std::size_t count(CheckStatus s) const;
  bool passed() const { return count(CheckStatus::kFail) == 0; }
  // The result of (filter, check), or nullptr.
  const CheckResult *find(const std::string &filter, const std::string &check) const;
};

struct PluginCheckInfo {
  const char *name;
  bool per_filter;  // false: once per library
  const char *description;
};
// Every check, in the order they run.
const std::vector<PluginCheckInfo> &plugin_checks();

// Runs the checks on one plugin file. `progress` (optional) is called after each check.
PluginCheckReport check_plugin(const std::string &path, const PluginCheckOptions &opt = {},
                               const std::function<void(const CheckResult &)> &progress = {});

// One line: "  pass  negotiate            <reason>".
std::string format_check_result(const CheckResult &r);

// The `attitude check-plugin FILE...` command: prints every result to `out` and returns the exit status
// (0 every check of every file passed or was skipped, 1 a check failed, 2 bad usage: unknown check name,
// missing file).
int check_plugin_command(const std::vector<std::string> &files, const PluginCheckOptions &opt, std::FILE *out = stdout);

// The allocation counter behind the "realtime" check (see above). available() is false when the
// allocator is not interposed in this build; counts are process-wide and only move while armed.
namespace alloc_counter {
bool available();
void arm(bool on);
uint64_t allocations();  // malloc, calloc, realloc (of a non-NULL size), memalign, ... calls while armed
uint64_t frees();        // free / realloc-to-zero of a non-NULL pointer while armed
}  // namespace alloc_counter

}  // namespace attitude
