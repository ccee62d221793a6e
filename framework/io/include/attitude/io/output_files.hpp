// Files a run writes into its results folder (docs/robustness.md, "Outputs"):
//   - each written whole or not at all, and durably: a temporary file beside it, fsynced, renamed over the
//     file, then the folder fsynced;
//   - the temporaries a killed run left behind removed by the next run into that folder;
//   - one run at a time per folder (a lock file);
//   - names derived from data (recordings, filters) made safe as file names.
#pragma once

#include <attitude/core/error.hpp>

#include <cstddef>
#include <string>

namespace attitude {

// Writes `content` to `path` so that `path` is either absent/old or complete: the data goes to a
// temporary file "<path>.tmp-<pid>-<n>" in the same folder, is fsynced, and is renamed over `path`; the
// folder is then fsynced. Creates parent folders. Throws Error "<path>: ..." on failure (and removes the
// temporary file).
void write_file_atomic(const std::string &path, const std::string &content);

// Whether `name` is one of write_file_atomic's temporaries ("<anything>.tmp-<digits>-<digits>").
bool is_atomic_temporary(const std::string &name);

// Removes the temporaries under `dir` (recursively, not into a subfolder with a lock file of its own: another
// run's) that write_file_atomic left when its process was killed; returns how many. Call with the folder's
// lock held (no other run is writing there).
std::size_t remove_stale_temporaries(const std::string &dir);

// `name` as a file name: every byte but letters, digits and - _ . = , becomes '_' (so no separator, no
// control character, nothing outside ASCII); a leading '.' becomes '_' (no ".", "..", or hidden file); an
// empty name becomes "_"; a name longer than 200 bytes keeps its first 183 and gets '~' and 16 hex digits
// of a hash of the whole name.
std::string safe_file_name(const std::string &name);

// Another run holds the folder's lock.
class OutputBusy : public Error {
 public:
  using Error::Error;
};

// An exclusive lock on a results folder: the file "<dir>/.attitude.lock" locked with fcntl (a process's
// lock: released when the process ends however it ends, not held by its children), removed when the lock
// is released (a killed run leaves the file, unlocked: the next run takes it). Creates the folder. Throws
// OutputBusy naming the other run's process, or Error if the folder cannot be used.
class OutputLock {
 public:
  explicit OutputLock(const std::string &dir);
  ~OutputLock();
  OutputLock(const OutputLock &) = delete;
  OutputLock &operator=(const OutputLock &) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace attitude
