// Samples handed to a plugin are read-only while it runs: each block is copied into pages of its own that are
// then mprotect'ed PROT_READ, so a plugin writing into its `const` samples faults instead of silently changing
// what the next filter reads. The fault is reported: a SIGSEGV handler (installed once per process) recognises
// an address in the block of the faulting thread, prints "error: <filter>: wrote into its input samples, ..."
// and ends the process with _exit(1) (in an isolated job's process with kPluginWroteSamplesStatus, which the
// parent reports as that job's failure). Other faults go to the handler that was there before.
#pragma once

#include <attitude/plugin.h>

#include <cstddef>
#include <functional>

namespace attitude {

constexpr int kPluginWroteSamplesStatus = 88;

class ReadOnlySamples {
 public:
  explicit ReadOnlySamples(std::size_t capacity);  // samples per block; throws Error if pages cannot be mapped
  ~ReadOnlySamples();
  ReadOnlySamples(const ReadOnlySamples &) = delete;
  ReadOnlySamples &operator=(const ReadOnlySamples &) = delete;

  // Copies n <= capacity samples into the block, makes it read-only and names `who` (which must outlive the
  // block's use) for this thread's fault report until done(). Returns the copy.
  const att_sample *load(const att_sample *samples, std::size_t n, const char *who);
  // The same with the n samples written into the block by `write` (a packed recording's, unpacked there
  // with no other copy).
  const att_sample *load_with(std::size_t n, const char *who, const std::function<void(att_sample *)> &write);
  void done();

 private:
  void *base_ = nullptr;
  std::size_t bytes_ = 0, capacity_ = 0;
};

// The status a write into read-only samples ends the process with, and whether it prints its message (set by
// an isolated child process at its start: its parent reports the failure).
void set_sample_write_status(int status, bool print_message);

}  // namespace attitude
