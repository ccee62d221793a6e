#include <unistd.h>

#include <atomic>
#include <attitude/hosting/plugin_call.hpp>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace attitude {
namespace {

// Process-wide by nature: exit() ends the whole process, whichever thread calls it.
std::atomic<int> g_calls{0};
std::atomic<int> g_exit_status{1};
std::atomic<bool> g_print{true};
// The innermost call of this thread (exit handlers run on the thread that called exit()).
thread_local const char *t_who = nullptr;
thread_local const char *t_what = nullptr;

extern "C" void on_exit_during_call() {
  if (g_calls.load() <= 0) return;
  if (!g_print.load()) {
  } else if (t_who)
    std::fprintf(stderr,
                 "error: %s: the plugin called exit() during %s: the run is abandoned and its results are not "
                 "written (run with --isolate to contain it)\n",
                 t_who, t_what ? t_what : "a call");
  else
    std::fprintf(stderr,
                 "error: exit() was called while plugin code was running on another thread: the run is "
                 "abandoned and its results are not written (run with --isolate to contain it)\n");
  std::fflush(stderr);
  ::_exit(g_exit_status.load());
}

}  // namespace

PluginCall::PluginCall(const char *who, const char *what) : prev_who_(t_who), prev_what_(t_what) {
  static std::once_flag installed;
  std::call_once(installed, [] { std::atexit(on_exit_during_call); });
  t_who = who;
  t_what = what;
  g_calls.fetch_add(1);
}

PluginCall::~PluginCall() {
  g_calls.fetch_sub(1);
  t_who = prev_who_;
  t_what = prev_what_;
}

void set_plugin_exit_status(int status, bool print_message) {
  g_exit_status.store(status);
  g_print.store(print_message);
}

}  // namespace attitude
