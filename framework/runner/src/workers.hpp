// The worker threads of a run: a parallel loop, the progress messages, and the pool of recordings read
// on demand and released after their last job.
#pragma once

#include <algorithm>
#include <atomic>
#include <attitude/core/recording.hpp>
#include <attitude/runner/runner.hpp>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace attitude {

// Progress messages, one per finished job, through the run's log.
class Progress {
 public:
  Progress(std::size_t total, const RunLog &log) : total_(total), log_(log), start_(clock::now()) {}
  // A job that needs no run (its stored result is reused): one fewer to wait for.
  void skip() { --total_; }
  void step() {
    const std::size_t d = ++done_;
    if (!log_) return;
    std::lock_guard<std::mutex> lock(m_);
    const double el = std::chrono::duration<double>(clock::now() - start_).count();
    const std::size_t total = total_.load();
    const double eta = d ? el / static_cast<double>(d) * static_cast<double>(total - d) : 0.0;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%zu/%zu jobs, %.1f s elapsed, ~%.1f s left", d, total, el, eta);
    log_(RunMessage::progress, buf);
  }

 private:
  using clock = std::chrono::steady_clock;
  std::atomic<std::size_t> total_;
  const RunLog &log_;
  clock::time_point start_;
  std::atomic<std::size_t> done_{0};
  std::mutex m_;
};

template <class Fn>
void parallel_for(std::size_t n, unsigned threads, Fn &&fn) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) fn(i);
  };
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto &t : pool) t.join();
}

// The recordings of a run, each read when first asked for and released once the jobs expected to use it
// have all released it. Thread-safe: a thread asking for a recording another one is reading waits for it.
class RecordingPool {
 public:
  using Loader = std::function<std::shared_ptr<const Recording>(std::size_t)>;
  RecordingPool(std::size_t n, Loader load) : slots_(n), load_(std::move(load)) {}

  // One more job will acquire and release item i (call before any job runs).
  void expect(std::size_t i) { ++slots_[i].expected; }
  bool expected(std::size_t i) const { return slots_[i].expected > 0; }

  // The recording (read on the first call; null if it could not be read).
  std::shared_ptr<const Recording> acquire(std::size_t i) {
    Slot &s = slots_[i];
    std::lock_guard<std::mutex> lock(s.mutex);
    if (!s.read) {
      s.read = true;
      s.recording = load_(i);
    }
    return s.recording;
  }

  // A job expected on item i is finished (or will not run): the last one drops the pool's reference.
  void release(std::size_t i) {
    Slot &s = slots_[i];
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.expected > 0 && --s.expected == 0) s.recording.reset();
  }

 private:
  struct Slot {
    std::mutex mutex;
    bool read = false;
    std::size_t expected = 0;
    std::shared_ptr<const Recording> recording;
  };
  std::vector<Slot> slots_;
  Loader load_;
};

}  // namespace attitude
