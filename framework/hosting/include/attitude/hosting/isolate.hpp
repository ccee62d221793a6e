// Running work in child processes, so that code that crashes, aborts or hangs (a misbehaving plugin)
// costs only its own piece of work. POSIX fork(): call it from a single-threaded point of the program.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace attitude {

class IsolatedPool {
 public:
  struct Outcome {
    bool completed = false;  // the child finished and sent its payload
    std::string payload;     // what the child's work produced
    std::string failure;     // otherwise: how it ended ("crashed with signal 11 (SIGSEGV)", a time limit, ...)
  };

  // At most max_children at a time; a child running longer than timeout_s (> 0) is killed.
  IsolatedPool(unsigned max_children, double timeout_s);

  // For each k in [0, n) with want(k) true when its turn comes: a child runs work(k, payload) and sends the
  // payload back; the parent then calls done(k, outcome). want, done and this function run in the parent.
  void run(std::size_t n, const std::function<bool(std::size_t)> &want,
           const std::function<void(std::size_t, std::string &)> &work,
           const std::function<void(std::size_t, const Outcome &)> &done);

 private:
  unsigned max_children_;
  double timeout_s_;
};

}  // namespace attitude
