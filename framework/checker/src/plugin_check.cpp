// The plugin checker's process handling and report (the checks themselves: plugin_check_cases.cpp).
//
// Each check runs in a forked child: the child resets the fatal signals to their default action (a test
// framework's crash handler must not report the plugin's crash as its own), disables core dumps, asks to
// be killed with its parent (Linux), runs the check and writes the outcome to a pipe, then _exit()s (no
// atexit handlers or stdio buffers inherited from the parent run twice). The parent reads the pipe with a
// deadline; a child still running at the deadline is killed with SIGKILL.
#include <attitude/plugin.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <thread>

#include "plugin_check_internal.hpp"
#if defined(__linux__)
#include <sys/prctl.h>
#endif

namespace attitude {
namespace {

using check_detail::Outcome;
using Clock = std::chrono::steady_clock;

const std::vector<PluginCheckInfo> kChecks = {
    {"load", false, "dlopen(RTLD_NOW | RTLD_LOCAL) succeeds and the entry symbol attitude_negotiate is exported"},
    {"negotiate", false,
     "version ranges: [1, current] and [1, 1] choose 1, [1, 99] chooses a version in range, [current+1, 99] is "
     "refused with ATT_E_UNSUPPORTED, [0, 0] and min > max are refused; host API may be NULL; the library table "
     "survives negotiate/deinit cycles"},
    {"descriptors", false,
     "the loader's validate_library / validate_filter_desc accept every descriptor; no unknown "
     "capability or parameter flag bits"},
    {"create", true,
     "create (ENU, NULL info) gives a complete instance table; the id + \"x1\" and unsupported world frames fail with "
     "ATT_E_UNSUPPORTED and a message; NED is accepted exactly when ATT_CAP_FRAME_NED is declared"},
    {"parameters", true,
     "every parameter set at its min, max and default (every enum label) is accepted and read back exactly; unknown "
     "ids are ATT_E_UNSUPPORTED, wrong counts ATT_E_INVALID_ARG, read-only parameters refused"},
    {"parameter-ranges", true,
     "values just outside [min, max], NaN, +-Inf and non-integers for integer types are refused with "
     "ATT_E_OUT_OF_RANGE and leave the value unchanged"},
    {"runtime-parameters", true,
     "after initialize(), parameters without ATT_PF_RUNTIME are refused with ATT_E_BAD_STATE (value unchanged), "
     "runtime ones accepted"},
    {"update-before-initialize", true, "update() and update_batch() before initialize() fail with ATT_E_BAD_STATE"},
    {"time-order", true,
     "samples whose t_ns is not after the previous one are refused with ATT_E_TIME and leave the state unchanged"},
    {"reinitialize", true,
     "initialize -> run -> initialize -> run, a reset mid-run, and runs from a given initial attitude give identical "
     "outputs (bitwise with ATT_CAP_DETERMINISTIC)"},
    {"hostile-inputs", true,
     "NaN, infinite, zero, huge and subnormal sensor values, unflagged garbage, bad device attitudes and extreme "
     "time steps, at the first sample and mid-run: every output finite and unit, or an error code; normal data "
     "afterwards is processed again"},
    {"output-fields", true,
     "output valid bits are within what the capabilities promise, t_ns is the sample's, covariance symmetric with a "
     "non-negative diagonal, bias finite; nothing written past a short att_output.hdr.size"},
    {"conventions", true,
     "started at the true attitude, the estimate at the end of a synthetic recording is within 10 deg of the truth "
     "(Hamilton, scalar first, q_world_from_body, ENU; and NED when declared)"},
    {"determinism", true,
     "two instances fed the same samples, interleaved with a third on other data, give the same outputs as one "
     "instance alone (bitwise with ATT_CAP_DETERMINISTIC)"},
    {"synthetic-recording", true,
     "on a synthetic recording (attitude::synthesize) every call succeeds, every attitude is finite and unit, and the "
     "last sample has one (also in NED when declared)"},
    {"update-batch", true,
     "update_batch gives the same outputs as update() for any block split, larger strides and struct sizes, NULL "
     "outputs; it stops at the first error with *processed = its index (a non-causal filter, ATT_CAP_NON_CAUSAL: "
     "the whole recording in one call gives finite unit outputs, the same twice and with larger structs and "
     "strides, and stopped at an error, those of the samples before it alone)"},
    {"state", true,
     "attitude.state/1 (if offered): save, continue, load into a new instance and into the same one give identical "
     "continuations; short buffers and wrong blobs are refused"},
    {"realtime", true,
     "with ATT_CAP_REALTIME_SAFE: no heap allocation or free inside update() / update_batch() (counted by the "
     "interposed allocator)"},
};

bool wanted(const std::vector<std::string> &list, const std::string &x) {
  return list.empty() || std::find(list.begin(), list.end(), x) != list.end();
}

// --- The child process ---------------------------------------------------------------------------------

int g_note_fd = -1;  // the child's end of the pipe

std::string encode(const Outcome &o) {
  std::string reason = o.reason;
  for (char &c : reason)
    if (c == '\n' || c == '\r') c = ' ';
  std::string s = o.status == CheckStatus::kPass ? "P" : o.status == CheckStatus::kSkip ? "S" : "F";
  s += "\n" + reason + "\n";
  for (const auto &f : o.filters) s += f + "\n";
  return s;
}

// Notes ("~what\n") come first; the last one is what the child was doing when it ended.
std::string last_note(const std::string &payload, std::size_t &end) {
  std::string note;
  end = 0;
  while (end < payload.size() && payload[end] == '~') {
    const std::size_t e = payload.find('\n', end);
    if (e == std::string::npos) {
      note = payload.substr(end + 1);
      end = payload.size();
      break;
    }
    note = payload.substr(end + 1, e - end - 1);
    end = e + 1;
  }
  return note;
}

bool decode(const std::string &all, Outcome &o) {
  std::size_t skip = 0;
  last_note(all, skip);
  const std::string payload = all.substr(skip);
  const std::size_t a = payload.find('\n');
  if (a == std::string::npos || a != 1) return false;
  const char c = payload[0];
  if (c != 'P' && c != 'F' && c != 'S') return false;
  o.status = c == 'P' ? CheckStatus::kPass : c == 'S' ? CheckStatus::kSkip : CheckStatus::kFail;
  const std::size_t b = payload.find('\n', a + 1);
  if (b == std::string::npos) return false;
  o.reason = payload.substr(a + 1, b - a - 1);
  std::size_t p = b + 1;
  while (p < payload.size()) {
    const std::size_t e = payload.find('\n', p);
    if (e == std::string::npos) return false;
    o.filters.push_back(payload.substr(p, e - p));
    p = e + 1;
  }
  return true;
}

void write_all(int fd, const std::string &s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

[[noreturn]] void child_main(int fd, const std::function<Outcome()> &fn) {
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS}) std::signal(sig, SIG_DFL);
  sigset_t all;
  sigemptyset(&all);
  sigprocmask(SIG_SETMASK, &all, nullptr);
  const rlimit no_core{0, 0};
  setrlimit(RLIMIT_CORE, &no_core);
#if defined(__linux__)
  prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
  // The report goes to the parent's stdout: whatever the plugin prints goes to stderr instead.
  ::dup2(STDERR_FILENO, STDOUT_FILENO);
  g_note_fd = fd;
  Outcome o;
  try {
    o = fn();
  } catch (const std::exception &e) {
    o = {CheckStatus::kFail, std::string("checker error: ") + e.what(), {}};
  } catch (...) {
    o = {CheckStatus::kFail, "checker error: unknown exception", {}};
  }
  write_all(fd, encode(o));
  ::close(fd);
  std::fflush(nullptr);
  ::_exit(0);
}

std::string signal_text(int sig) {
  const char *name = sigabbrev_np(sig);
  const char *desc = strsignal(sig);
  std::string s = "signal " + std::to_string(sig);
  if (name) s += std::string(" SIG") + name;
  if (desc) s += std::string(": ") + desc;
  return s;
}

struct ChildRun {
  Outcome outcome;
  double seconds = 0.0;
};

// Runs fn in a child process; crashes, hangs and early exits become failed outcomes.
ChildRun isolated(const std::function<Outcome()> &fn, double timeout_s) {
  ChildRun run;
  const auto t0 = Clock::now();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    run.outcome = {CheckStatus::kFail, std::string("checker error: pipe: ") + std::strerror(errno), {}};
    return run;
  }
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    run.outcome = {CheckStatus::kFail, std::string("checker error: fork: ") + std::strerror(errno), {}};
    return run;
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], fn);
  }
  ::close(fds[1]);
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  auto left_ms = [&] {
    const auto d = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return d < 0 ? 0 : static_cast<int>(std::min<long long>(d, 1 << 30));
  };
  std::string payload;
  bool timed_out = false, eof = false;
  while (!eof) {
    const int ms = left_ms();
    if (ms == 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int pr = ::poll(&p, 1, ms);
    if (pr < 0 && errno == EINTR) continue;
    if (pr < 0) break;
    if (pr == 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      eof = true;
      break;
    }
    payload.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  bool reaped = false;
  while (!timed_out) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) {
      reaped = true;
      break;
    }
    if (w < 0 && errno != EINTR) break;
    if (left_ms() == 0) {
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!reaped) {
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  run.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  char secs[32];
  std::snprintf(secs, sizeof secs, "%g", timeout_s);
  std::size_t notes_end = 0;
  const std::string doing = last_note(payload, notes_end);
  const std::string during = doing.empty() ? std::string() : " during: " + doing;
  if (timed_out) {
    run.outcome = {CheckStatus::kFail,
                   std::string("timed out after ") + secs + " s" + during + " (the check's process was killed)",
                   {}};
  } else if (WIFSIGNALED(status)) {
    run.outcome = {CheckStatus::kFail, "crashed (" + signal_text(WTERMSIG(status)) + ")" + during, {}};
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    run.outcome = {CheckStatus::kFail,
                   "the process exited with status " + std::to_string(WEXITSTATUS(status)) + during +
                       " (the plugin called exit()?)",
                   {}};
  } else if (!decode(payload, run.outcome)) {
    run.outcome = {
        CheckStatus::kFail, "the process ended without a result" + during + " (the plugin called exit()?)", {}};
  }
  return run;
}

}  // namespace

void check_detail::note(const char *what) {
  if (g_note_fd < 0 || !what) return;
  char line[256];
  const int n = std::snprintf(line, sizeof line, "~%s\n", what);
  if (n <= 0) return;
  std::size_t len = std::min(static_cast<std::size_t>(n), sizeof line - 1);
  for (std::size_t i = 1; i + 1 < len; ++i)
    if (line[i] == '\n' || line[i] == '\r') line[i] = ' ';
  line[len - 1] = '\n';
  std::size_t off = 0;
  while (off < len) {
    const ssize_t w = ::write(g_note_fd, line + off, len - off);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;
    off += static_cast<std::size_t>(w);
  }
}

const std::vector<PluginCheckInfo> &plugin_checks() {
  return kChecks;
}

std::size_t PluginCheckReport::count(CheckStatus s) const {
  return static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [&](const CheckResult &r) { return r.status == s; }));
}

const CheckResult *PluginCheckReport::find(const std::string &filter, const std::string &check) const {
  for (const auto &r : results)
    if (r.filter == filter && r.check == check) return &r;
  return nullptr;
}

PluginCheckReport check_plugin(const std::string &path, const PluginCheckOptions &opt,
                               const std::function<void(const CheckResult &)> &progress) {
  PluginCheckReport rep;
  rep.path = path;
  auto add = [&](const std::string &filter, const std::string &check, const Outcome &o, double secs) {
    if (!wanted(opt.checks, check)) return;
    rep.results.push_back({filter, check, o.status, o.reason, secs});
    if (progress) progress(rep.results.back());
  };
  const double timeout = opt.timeout_s > 0 ? opt.timeout_s : 10.0;

  // Library checks. "load" and "descriptors" always run: the others depend on them.
  const ChildRun load = isolated([&] { return check_detail::run_library_check(path, "load"); }, timeout);
  add("", "load", load.outcome, load.seconds);
  const bool loaded = load.outcome.status == CheckStatus::kPass;
  Outcome not_loaded{CheckStatus::kSkip, "not run: the library did not load", {}};
  if (wanted(opt.checks, "negotiate")) {
    if (!loaded) {
      add("", "negotiate", not_loaded, 0);
    } else {
      const ChildRun r = isolated([&] { return check_detail::run_library_check(path, "negotiate"); }, timeout);
      add("", "negotiate", r.outcome, r.seconds);
    }
  }
  std::vector<std::string> filters;
  bool described = false;
  if (!loaded) {
    add("", "descriptors", not_loaded, 0);
  } else {
    const ChildRun r = isolated([&] { return check_detail::run_library_check(path, "descriptors"); }, timeout);
    add("", "descriptors", r.outcome, r.seconds);
    described = r.outcome.status == CheckStatus::kPass;
    filters = r.outcome.filters;
  }
  if (!described) return rep;

  for (const auto &id : filters) {
    if (!wanted(opt.filters, id)) continue;
    const ChildRun create = isolated([&] { return check_detail::run_filter_check(path, id, "create"); }, timeout);
    add(id, "create", create.outcome, create.seconds);
    const bool created = create.outcome.status == CheckStatus::kPass;
    for (const auto &c : kChecks) {
      const std::string name = c.name;
      if (!c.per_filter || name == "create" || !wanted(opt.checks, name)) continue;
      if (!created) {
        add(id, name, {CheckStatus::kSkip, "not run: create failed", {}}, 0);
        continue;
      }
      const ChildRun r = isolated([&] { return check_detail::run_filter_check(path, id, name); }, timeout);
      add(id, name, r.outcome, r.seconds);
    }
  }
  return rep;
}

std::string format_check_result(const CheckResult &r) {
  const char *tag = r.status == CheckStatus::kPass ? "pass" : r.status == CheckStatus::kSkip ? "skip" : "FAIL";
  char head[96];
  std::snprintf(head, sizeof head, "  %s  %-25s ", tag, r.check.c_str());
  return head + r.reason;
}

int check_plugin_command(const std::vector<std::string> &files, const PluginCheckOptions &opt, std::FILE *out) {
  for (const auto &c : opt.checks) {
    const bool known =
        std::any_of(kChecks.begin(), kChecks.end(), [&](const PluginCheckInfo &i) { return c == i.name; });
    if (!known) {
      std::string names;
      for (const auto &i : kChecks) names += (names.empty() ? "" : ", ") + std::string(i.name);
      std::fprintf(stderr, "error: unknown check '%s' (checks: %s)\n", c.c_str(), names.c_str());
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "error: no plugin file given\n");
    return 2;
  }
  for (const auto &f : files) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec)) {
      std::fprintf(stderr, "error: %s: no such plugin file\n", f.c_str());
      return 2;
    }
  }
  bool all_ok = true;
  std::size_t pass = 0, fail = 0, skip = 0;
  for (const auto &f : files) {
    std::fprintf(out, "%s\n", f.c_str());
    std::fflush(out);
    std::string current_filter;
    const PluginCheckReport rep = check_plugin(f, opt, [&](const CheckResult &r) {
      if (r.filter != current_filter) {
        current_filter = r.filter;
        std::fprintf(out, " filter %s\n", r.filter.c_str());
      }
      std::fprintf(out, "%s\n", format_check_result(r).c_str());
      std::fflush(out);
    });
    for (const auto &id : opt.filters)
      if (std::none_of(rep.results.begin(), rep.results.end(), [&](const CheckResult &r) { return r.filter == id; }) &&
          rep.find("", "descriptors") && rep.find("", "descriptors")->status == CheckStatus::kPass) {
        std::fprintf(stderr, "error: %s: no filter '%s' in this library\n", f.c_str(), id.c_str());
        return 2;
      }
    pass += rep.count(CheckStatus::kPass);
    fail += rep.count(CheckStatus::kFail);
    skip += rep.count(CheckStatus::kSkip);
    all_ok = all_ok && rep.passed();
  }
  std::fprintf(out, "%zu passed, %zu failed, %zu skipped: %s\n", pass, fail, skip,
               all_ok ? "conforms" : "does NOT conform");
  return all_ok ? 0 : 1;
}

}  // namespace attitude
