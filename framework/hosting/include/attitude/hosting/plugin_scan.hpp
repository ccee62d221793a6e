// Plugin discovery in a child process, GStreamer's plugin scanner as the model: the host never loads a plugin
// file to learn what it provides. For each file a forked child (its own process group) loads it, negotiates,
// validates everything the plugin returned and sends back a serialised copy of the descriptors; a plugin that
// crashes, hangs (ATTITUDE_PLUGIN_SCAN_TIMEOUT seconds, default 10), exits or returns garbage costs only that
// child and is reported as broken with its file and the reason.
//
// The results are cached in <attitude cache>/plugin-scan.bin (ATTITUDE_CACHE, else $XDG_CACHE_HOME/attitude,
// else ~/.cache/attitude), keyed by the file's canonical path, size and modification time (to the nanosecond):
// the cache describes plugin files, not runs, so it is shared by every command and results folder. Broken files
// are cached too (a hanging plugin costs its timeout once, not on every command). ATTITUDE_PLUGIN_CACHE=off
// disables it. A cache that cannot be read or written is ignored.
#pragma once

#include <attitude/hosting/plugin_registry.hpp>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace attitude {

struct ScanRecord {
  bool ok = false;
  std::string problem;      // !ok: "<path>: <what is wrong>"
  std::string description;  // ok: serialise_descriptors' bytes
};

// Scans one file in a child process.
ScanRecord scan_in_child(const std::string &path, double timeout_s);
// The scan time limit: ATTITUDE_PLUGIN_SCAN_TIMEOUT, else 10 s.
double scan_timeout_s();

struct FileKey {
  std::string path;  // canonical
  uint64_t size = 0;
  int64_t mtime_ns = 0;
  bool operator<(const FileKey &o) const;
};
// The key of a file; false if it cannot be stat'ed.
bool file_key(const std::string &path, FileKey &key);

// The cache file ("" when disabled).
std::string scan_cache_path();
using ScanCache = std::map<FileKey, ScanRecord>;
// The cache's entries; an empty cache when the file is missing, unreadable or of another format.
ScanCache read_scan_cache(const std::string &path);
// Writes the entries whose file is unchanged (same key) atomically; false if it could not.
bool write_scan_cache(const std::string &path, const ScanCache &cache);

// The in-process loader behind PluginRegistry::load_file, without its lock (for the scanning child, which
// inherits the lock held), and that lock.
std::shared_ptr<const PluginLibrary> load_file_unlocked(const std::string &path, std::string &problem);
std::mutex &plugin_load_mutex();

}  // namespace attitude
