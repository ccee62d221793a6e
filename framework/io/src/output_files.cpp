#include <attitude/io/output_files.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// Writes all of `data` to fd; false on an error.
bool write_all(int fd, const char *data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// fsync of a folder, so that a rename in it is durable. Some file systems refuse it (EINVAL): ignored.
void sync_folder(const fs::path &dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::string &path, const std::string &content) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  if (ec) throw Error(path + ": cannot create folder " + p.parent_path().string() + ": " + ec.message());
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
  const bool written = write_all(fd, content.data(), content.size());
  const int write_errno = errno;
  const bool synced = written && ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!written || !synced || !closed) {
    ::unlink(tmp.c_str());
    throw Error(path + ": write failed (" + std::strerror(written ? errno : write_errno) + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot rename the finished file into place (" + std::strerror(e) + ")");
  }
  sync_folder(p.parent_path());
}

bool is_atomic_temporary(const std::string &name) {
  const std::size_t t = name.rfind(".tmp-");
  if (t == std::string::npos || t == 0) return false;
  std::size_t i = t + 5, digits = 0, dashes = 0;
  for (; i < name.size(); ++i) {
    if (name[i] == '-') {
      if (digits == 0 || ++dashes > 1) return false;
      digits = 0;
    } else if (name[i] >= '0' && name[i] <= '9') {
      ++digits;
    } else {
      return false;
    }
  }
  return dashes == 1 && digits > 0;
}

std::size_t remove_stale_temporaries(const std::string &dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end; !ec && it != end;
       it.increment(ec)) {
    std::error_code e2;
    if (it->is_directory(e2) && !it->is_symlink(e2) && fs::exists(it->path() / ".attitude.lock", e2)) {
      it.disable_recursion_pending();  // another run's folder (a shard's): its own run cleans it
      continue;
    }
    if (it->is_symlink(e2) || !it->is_regular_file(e2)) continue;  // never follows a link out of the folder
    if (!is_atomic_temporary(it->path().filename().string())) continue;
    if (fs::remove(it->path(), e2)) ++removed;
  }
  return removed;
}

std::string safe_file_name(const std::string &name) {
  std::string s = name;
  for (char &c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == '=' || c == ','))
      c = '_';
  if (s.empty()) s = "_";
  if (s[0] == '.') s[0] = '_';
  constexpr std::size_t kMax = 200;
  if (s.size() > kMax) {
    uint64_t h = 1469598103934665603ull;  // FNV-1a of the original name: distinct long names stay distinct
    for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
    char buf[20];
    std::snprintf(buf, sizeof buf, "~%016llx", static_cast<unsigned long long>(h));
    s = s.substr(0, kMax - 17) + buf;
  }
  return s;
}

namespace {

// "<dir>: another run is writing ..." for the lock held on fd (its holder's process and start, when known).
std::string busy_message(int fd, const std::string &dir) {
  struct flock who {};
  who.l_type = F_WRLCK;
  who.l_whence = SEEK_SET;
  const bool known = ::fcntl(fd, F_GETLK, &who) == 0 && who.l_type != F_UNLCK;
  char since[128] = "";
  const ssize_t n = ::pread(fd, since, sizeof since - 1, 0);
  since[n > 0 ? n : 0] = '\0';
  if (char *nl = std::strchr(since, '\n')) *nl = '\0';
  return dir + ": another run is writing into this results folder" +
         (known ? " (process " + std::to_string(who.l_pid) + (*since ? ", " + std::string(since) : "") + ")"
                : std::string()) +
         "; wait for it to finish, or give this run another folder with -o";
}

}  // namespace

OutputLock::OutputLock(const std::string &dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the results folder: " + ec.message());
  path_ = (fs::path(dir) / ".attitude.lock").string();
  // The holder removes the file when it ends: a run that opened it just before then holds a lock on a file
  // no longer in the folder, so it checks that the file it locked is still the folder's, and else retries.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(path_ + ": cannot open the results folder's lock file (" + std::strerror(errno) + ")");
    struct flock fl {};
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (::fcntl(fd_, F_SETLK, &fl) != 0) {
      const int e = errno;
      const std::string busy = busy_message(fd_, dir);
      ::close(fd_);
      fd_ = -1;
      if (e != EACCES && e != EAGAIN) throw Error(path_ + ": cannot lock the results folder (" + std::strerror(e) + ")");
      throw OutputBusy(busy);
    }
    struct stat held {}, named {};
    if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
        held.st_ino == named.st_ino)
      break;
    ::close(fd_);
    fd_ = -1;
  }
  if (fd_ < 0) throw Error(path_ + ": cannot lock the results folder (its lock file keeps changing)");
  // Who holds it, for the message another run prints.
  char text[128];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  const int len = std::snprintf(text, sizeof text, "started %s\n", when);
  if (::ftruncate(fd_, 0) == 0 && len > 0) (void)!::pwrite(fd_, text, static_cast<std::size_t>(len), 0);
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still locked: the folder is left as the run made it
  ::close(fd_);             // releases the lock
}

}  // namespace attitude
