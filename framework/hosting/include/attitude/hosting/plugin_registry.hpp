// Finding, loading and validating filter plugins.
//
// Finding (scan): every *.so of the folders is scanned in a child process (plugin_scan.hpp), never loaded into
// this one; the registry holds host-owned copies of the descriptors. A scanned library's code is loaded into a
// process only when an instance of one of its filters is created there (entry_points()), so a graph run with
// --isolate loads plugin code in its job processes alone, and a broken plugin no graph uses is never loaded.
//
// Loading: dlopen(RTLD_NOW | RTLD_LOCAL) under one process-wide mutex, the entry symbol looked up with
// dlsym, the interface version negotiated in [kMinInterfaceVersion, ATT_INTERFACE_VERSION], and
// everything the plugin returns validated (table sizes, ids, parameter ranges and defaults) before any
// of it is used. A rejected file gets one message naming the file and the field; the others still load.
// Libraries are never unloaded (dlclose is not called): descriptors and code stay valid for the process.
//
// Search path, in order (the first file that provides an id wins; later duplicates are reported):
// folders named by the caller (e.g. a graph's plugin_paths), then ATTITUDE_PLUGIN_PATH (':'-separated),
// then the default folder next to the executable (<bin>/../<libdir>/attitude/plugins, which is both the
// build tree's and the installed layout).
#pragma once

#include <attitude/plugin.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace attitude {

constexpr uint32_t kMinInterfaceVersion = 1;

class DescriptorCopies;

struct PluginLibrary {
  std::string path;
  uint32_t version = 0;  // negotiated interface version
  // The plugin's tables when load_file() loaded it into this process (valid for the process lifetime); NULL
  // for a scanned library: entry_points() loads it on first use.
  const att_library *library = nullptr;
  std::vector<const att_filter_desc *> filters;  // scanned: into `copies`
  std::shared_ptr<const DescriptorCopies> copies;
  mutable std::atomic<const att_library *> loaded{nullptr};  // set by entry_points()
};

// The library's tables in this process: `library`, or for a scanned library the file loaded (once, under the
// load lock) and checked to provide the filters and parameters the scan found. Throws Error naming the file.
const att_library &entry_points(const PluginLibrary &lib);

struct FilterEntry {
  const att_filter_desc *desc = nullptr;
  std::shared_ptr<const PluginLibrary> library;
};

struct PluginProblem {
  std::string path;
  std::string message;  // "<path>: <field>: <what is wrong>"
};

class PluginRegistry {
 public:
  // Loads one file. Returns nullptr and sets `problem` if the file is rejected.
  static std::shared_ptr<const PluginLibrary> load_file(const std::string &path, std::string &problem);

  // Scans every *.so in the folders (non-recursive, sorted by name) in child processes, through the scan cache;
  // missing folders are ignored. No plugin code runs in this process.
  void scan(const std::vector<std::string> &folders);
  // The folders scan() would use by default: ATTITUDE_PLUGIN_PATH, then the executable's plugin folder.
  static std::vector<std::string> default_folders();

  const std::vector<FilterEntry> &filters() const { return filters_; }
  const std::vector<PluginProblem> &problems() const { return problems_; }
  const std::vector<std::shared_ptr<const PluginLibrary>> &libraries() const { return libraries_; }
  // Every folder scan() was given, in order, each once, with "(missing)" after those that are not folders:
  // what an error about a filter no plugin provides lists.
  const std::vector<std::string> &searched() const { return searched_; }

  // By exact id, or by the part after the last '.' when exactly one filter's id ends that way.
  const FilterEntry *find(const std::string &id) const;
  // Ids "close" to a misspelled one, for "did you mean" hints.
  std::vector<std::string> suggestions(const std::string &id) const;

 private:
  std::vector<std::shared_ptr<const PluginLibrary>> libraries_;
  std::vector<FilterEntry> filters_;
  std::vector<PluginProblem> problems_;
  std::vector<std::string> loaded_paths_;
  std::vector<std::string> searched_;
};

// Validates what a plugin returned; returns "" if valid, else "<field>: <problem>".
std::string validate_library(const att_library *lib, uint32_t version);
std::string validate_filter_desc(const att_filter_desc *d);

// Human-readable names of capability bits and parameter types.
std::string capability_names(uint64_t caps);
const char *param_type_name(uint32_t type);

}  // namespace attitude
