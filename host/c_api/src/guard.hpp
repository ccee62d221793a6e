// The error machinery shared by the entry points of libattitude_host (host_api.cpp, host_data.cpp): every
// body runs inside guard(), which turns any exception into a result code and the thread-local message.
#pragma once

#include <attitude/host.h>
#include <attitude/hosting/filter_instance.hpp>

#include <exception>
#include <new>
#include <string>

namespace attitude_host {

extern thread_local std::string t_error;  // atth_last_error()'s text on this thread

// The error raised inside an entry point: a code and the message (the function name is prefixed later).
struct Failure {
  atth_result code;
  std::string message;
};

[[noreturn]] inline void fail(atth_result code, std::string message) {
  throw Failure{code, std::move(message)};
}

inline void set_error(const char *fn, const char *a, const char *b = "") noexcept {
  try {
    t_error.assign(fn).append(": ").append(a).append(b);
  } catch (...) {
    t_error.clear();  // no memory for the message: the code alone must do
  }
}

// Runs `body` (returning atth_result) with every exception caught; sets or clears the thread's message.
template <class Fn>
atth_result guard(const char *fn, Fn &&body) noexcept {
  try {
    const atth_result r = body();
    t_error.clear();
    return r;
  } catch (const Failure &f) {
    set_error(fn, f.message.c_str());
    return f.code;
  } catch (const attitude::InstanceError &e) {  // the instance's own checks, with the ABI's code
    set_error(fn, e.what());
    return e.code();
  } catch (const std::bad_alloc &) {
    set_error(fn, "out of memory");
    return ATT_E_NO_MEMORY;
  } catch (const std::exception &e) {
    set_error(fn, "internal error: ", e.what());
    return ATT_E_INTERNAL;
  } catch (...) {
    set_error(fn, "internal error (unknown exception)");
    return ATT_E_INTERNAL;
  }
}

// For functions returning a pointer or a count: the value, or `fallback` with the message set.
template <class T, class Fn>
T guard_value(const char *fn, T fallback, Fn &&body) noexcept {
  T value = fallback;
  const atth_result r = guard(fn, [&] {
    value = body();
    return static_cast<atth_result>(ATT_OK);
  });
  return r == ATT_OK ? value : fallback;
}

inline void need(const void *p, const char *what) {
  if (!p) fail(ATT_E_INVALID_ARG, std::string(what) + " is NULL");
}

}  // namespace attitude_host
