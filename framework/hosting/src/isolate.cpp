#include <attitude/core/error.hpp>
#include <attitude/hosting/isolate.hpp>
#include <attitude/hosting/plugin_call.hpp>
#include <attitude/hosting/sample_guard.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

namespace attitude {
namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::size_t index = 0;
  Clock::time_point start;
  std::string data;
  bool killed = false;
  bool eof = false;     // the pipe is closed (by the child and anything it forked)
  bool exited = false;  // the child ended (a zombie until reaped: its process group stays reserved)
};

// The payload is framed by its length, so that its end is known without an end of file: a process the child
// forked may keep the pipe open.
constexpr std::size_t kFrame = 8;

bool framed(const std::string &data, std::string &payload) {
  if (data.size() < kFrame) return false;
  uint64_t n = 0;
  std::memcpy(&n, data.data(), kFrame);
  if (n != data.size() - kFrame) return false;
  payload = data.substr(kFrame);
  return true;
}

bool write_all(int fd, const char *p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

std::string describe_status(int status) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == kPluginCalledExitStatus)
    return "a plugin called exit() during a call into it (its process ended)";
  if (WIFEXITED(status) && WEXITSTATUS(status) == kPluginWroteSamplesStatus)
    return "the plugin wrote into its input samples, which are read-only while it runs (its process ended)";
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char *name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGABRT ? "SIGABRT" : sig == SIGBUS ? "SIGBUS"
                       : sig == SIGFPE ? "SIGFPE" : sig == SIGILL ? "SIGILL" : sig == SIGKILL ? "SIGKILL" : "";
    return "crashed with signal " + std::to_string(sig) + (*name ? std::string(" (") + name + ")" : std::string());
  }
  if (WIFEXITED(status)) return "its process exited with status " + std::to_string(WEXITSTATUS(status)) + " without a result";
  return "its process ended abnormally";
}

}  // namespace

IsolatedPool::IsolatedPool(unsigned max_children, double timeout_s)
    : max_children_(max_children ? max_children : 1), timeout_s_(timeout_s) {}

void IsolatedPool::run(std::size_t n, const std::function<bool(std::size_t)> &want,
                       const std::function<void(std::size_t, std::string &)> &work,
                       const std::function<void(std::size_t, const Outcome &)> &done) {
  std::vector<Child> active;
  std::size_t next = 0;
  auto launch = [&](std::size_t k) {
    int fds[2];
    if (::pipe(fds) != 0) throw Error(std::string("isolation: pipe failed: ") + std::strerror(errno));
    std::fflush(nullptr);  // nothing buffered is written twice (by a child that calls exit())
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      throw Error(std::string("isolation: fork failed: ") + std::strerror(errno));
    }
    if (pid == 0) {  // the child: crash signals end it (whatever handlers the parent had), SIGINT is the parent's
      // Its own process group, so that a time limit kills whatever it starts too; no terminal input.
      ::setpgid(0, 0);
      set_plugin_exit_status(kPluginCalledExitStatus, false);
      set_sample_write_status(kPluginWroteSamplesStatus, false);
      for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTERM}) ::signal(sig, SIG_DFL);
      ::signal(SIGINT, SIG_IGN);
      ::close(fds[0]);
      if (const int null = ::open("/dev/null", O_RDONLY); null >= 0) {
        ::dup2(null, 0);
        if (null != 0) ::close(null);
      }
      int code = 0;
      try {
        std::string payload;
        work(k, payload);
        const uint64_t size = payload.size();
        char frame[kFrame];
        std::memcpy(frame, &size, kFrame);
        if (!write_all(fds[1], frame, kFrame) || !write_all(fds[1], payload.data(), payload.size())) code = 4;
      } catch (...) {
        code = 3;
      }
      ::close(fds[1]);
      ::_exit(code);
    }
    ::setpgid(pid, pid);  // as the child does (whichever runs first)
    ::close(fds[1]);
    Child c;
    c.pid = pid;
    c.fd = fds[0];
    c.index = k;
    c.start = Clock::now();
    active.push_back(std::move(c));
  };
  // The child has ended (c.exited, not reaped yet): what it forked is killed with its process group (the group
  // is still reserved by the zombie), then it is reaped.
  auto finish = [&](Child &c) {
    ::kill(-c.pid, SIGKILL);
    int status = 0;
    while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
    Outcome o;
    if (c.killed) {
      o.failure = "exceeded the time limit of " + std::to_string(timeout_s_) + " s (its process group was killed)";
    } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && framed(c.data, o.payload)) {
      o.completed = true;
    } else {
      o.failure = describe_status(status);
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !c.data.empty())
        o.failure = "its process sent a truncated result";
    }
    done(c.index, o);
  };
  auto read_some = [](Child &c) {
    char buf[65536];
    const ssize_t got = ::read(c.fd, buf, sizeof buf);
    if (got > 0)
      c.data.append(buf, static_cast<std::size_t>(got));
    else if (got == 0 || (errno != EINTR && errno != EAGAIN))
      c.eof = true;
    return got > 0;
  };
  while (true) {
    while (active.size() < max_children_ && next < n) {
      const std::size_t k = next++;
      if (want(k)) launch(k);
    }
    if (active.empty()) break;
    std::vector<pollfd> fds(active.size());
    for (std::size_t i = 0; i < active.size(); ++i) fds[i] = {active[i].fd, POLLIN, 0};
    const int r = ::poll(fds.data(), fds.size(), 50);
    if (r < 0 && errno != EINTR) throw Error(std::string("isolation: poll failed: ") + std::strerror(errno));
    for (std::size_t i = active.size(); i-- > 0;) {
      Child &c = active[i];
      if (r > 0 && (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) && !c.eof) read_some(c);
      if (!c.exited) {
        siginfo_t info{};
        c.exited =
            ::waitid(P_PID, static_cast<id_t>(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == c.pid;
      }
      if (c.exited && !c.eof) {
        // Everything the child wrote is in the pipe: read what is there without waiting for an end of file.
        ::fcntl(c.fd, F_SETFL, ::fcntl(c.fd, F_GETFL) | O_NONBLOCK);
        while (read_some(c)) {
        }
        c.eof = true;
      }
      if (!c.exited && !c.killed && timeout_s_ > 0 &&
          std::chrono::duration<double>(Clock::now() - c.start).count() > timeout_s_) {
        ::kill(-c.pid, SIGKILL);
        ::kill(c.pid, SIGKILL);
        c.killed = true;
      }
      if (c.exited && c.eof) {
        ::close(c.fd);
        finish(c);
        active.erase(active.begin() + static_cast<std::ptrdiff_t>(i));
      }
    }
  }
}

}  // namespace attitude
