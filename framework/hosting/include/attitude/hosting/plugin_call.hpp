// Calls into plugin code are marked (PluginCall, a scope), so that a plugin that ends the process with exit()
// during one is reported instead of passing for a normal end: an exit handler, installed with the first call,
// finds a call in progress, prints "error: <filter>: the plugin called exit() during <call>; ..." and ends
// the process with _exit(plugin_exit_status()) (1, the status of a failed run; IsolatedPool's children use
// kPluginCalledExitStatus, which the parent reports). Other threads' calls count too. _exit() and a kill by a
// signal cannot be caught this way (with --isolate they are a failed job).
#pragma once

namespace attitude {

constexpr int kPluginCalledExitStatus = 87;

class PluginCall {
 public:
  // who: the filter id or the plugin file; what: the call ("update", "negotiate", ...). Both must outlive it.
  PluginCall(const char *who, const char *what);
  ~PluginCall();
  PluginCall(const PluginCall &) = delete;
  PluginCall &operator=(const PluginCall &) = delete;

 private:
  const char *prev_who_, *prev_what_;
};

// The status the exit handler ends the process with, and whether it prints its message (set by an isolated
// child process at its start: its parent reports the failure).
void set_plugin_exit_status(int status, bool print_message);

}  // namespace attitude
