#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <attitude/core/error.hpp>
#include <attitude/hosting/sample_guard.hpp>
#include <cerrno>
#include <cstring>

namespace attitude {
namespace {

// The read-only block of this thread while a plugin runs on it (a fault is delivered to the faulting thread).
thread_local const char *t_lo = nullptr;
thread_local const char *t_hi = nullptr;
thread_local const char *t_who = nullptr;
// Process-wide by nature (signal dispositions are): the previous handler, and the process it was installed in
// (a forked child installs its own).
struct sigaction g_previous;
std::atomic<pid_t> g_installed_in{0};
std::atomic<int> g_status{1};
std::atomic<bool> g_print{true};

void write_text(const char *s) {
  const ssize_t ignored = ::write(2, s, std::strlen(s));
  (void)ignored;
}

extern "C" void on_fault(int sig, siginfo_t *info, void *context) {
  const char *addr = static_cast<const char *>(info->si_addr);
  if (t_lo && addr >= t_lo && addr < t_hi) {
    if (!g_print.load()) ::_exit(g_status.load());
    write_text("error: ");
    write_text(t_who ? t_who : "a plugin");
    write_text(
        ": wrote into its input samples, which are read-only while it runs (a bug in the plugin): the run "
        "is abandoned and its results are not written (run with --isolate to contain it)\n");
    ::_exit(g_status.load());
  }
  // Not ours: the previous disposition handles it (the faulting instruction runs again).
  if ((g_previous.sa_flags & SA_SIGINFO) && g_previous.sa_sigaction) {
    g_previous.sa_sigaction(sig, info, context);
    return;
  }
  if (g_previous.sa_handler != SIG_DFL && g_previous.sa_handler != SIG_IGN && g_previous.sa_handler) {
    g_previous.sa_handler(sig);
    return;
  }
  ::sigaction(SIGSEGV, &g_previous, nullptr);
}

void install() {
  const pid_t self = ::getpid();
  if (g_installed_in.load() == self) return;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_sigaction = on_fault;
  sa.sa_flags = SA_SIGINFO | SA_NODEFER;
  sigemptyset(&sa.sa_mask);
  struct sigaction previous;
  if (::sigaction(SIGSEGV, &sa, &previous) == 0) {
    // Installed again in the same process (another thread raced here): keep the first previous handler.
    if (previous.sa_sigaction != on_fault) g_previous = previous;
    g_installed_in.store(self);
  }
}

}  // namespace

ReadOnlySamples::ReadOnlySamples(std::size_t capacity) : capacity_(capacity ? capacity : 1) {
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  bytes_ = (capacity_ * sizeof(att_sample) + page - 1) / page * page;
  base_ = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base_ == MAP_FAILED) {
    base_ = nullptr;
    throw Error(std::string("cannot map ") + std::to_string(bytes_) +
                " bytes for the samples: " + std::strerror(errno));
  }
  install();
}

ReadOnlySamples::~ReadOnlySamples() {
  done();
  if (base_) ::munmap(base_, bytes_);
}

const att_sample *ReadOnlySamples::load(const att_sample *samples, std::size_t n, const char *who) {
  return load_with(n, who, [&](att_sample *to) { std::memcpy(to, samples, n * sizeof(att_sample)); });
}

const att_sample *ReadOnlySamples::load_with(std::size_t n, const char *who,
                                             const std::function<void(att_sample *)> &write) {
  if (n > capacity_)
    throw Error("a block of " + std::to_string(n) + " samples (at most " + std::to_string(capacity_) + ")");
  if (::mprotect(base_, bytes_, PROT_READ | PROT_WRITE) != 0)
    throw Error(std::string("mprotect: ") + std::strerror(errno));
  write(static_cast<att_sample *>(base_));
  if (::mprotect(base_, bytes_, PROT_READ) != 0) throw Error(std::string("mprotect: ") + std::strerror(errno));
  t_who = who;
  t_lo = static_cast<const char *>(base_);
  t_hi = t_lo + bytes_;
  return static_cast<const att_sample *>(base_);
}

void ReadOnlySamples::done() {
  t_lo = t_hi = nullptr;
  t_who = nullptr;
}

void set_sample_write_status(int status, bool print_message) {
  g_status.store(status);
  g_print.store(print_message);
}

}  // namespace attitude
