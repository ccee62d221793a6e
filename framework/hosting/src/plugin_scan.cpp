#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/hosting/isolate.hpp>
#include <attitude/hosting/plugin_description.hpp>
#include <attitude/hosting/plugin_scan.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// The child's answer: 'Y' + serialised descriptors, or 'N' + the loader's message.
std::string answer(const std::string &path) {
  std::string problem;
  const auto lib = load_file_unlocked(path, problem);
  if (!lib) return "N" + problem;
  return "Y" + serialise_descriptors(lib->version, lib->filters);
}

// The cache's format: a new scanner or interface version invalidates every entry.
const std::string kCacheMagic =
    "attitude plugin scan cache 1, interface " + std::to_string(ATT_INTERFACE_VERSION) + "\n";
constexpr std::size_t kCacheMaxBytes = 64u << 20;

}  // namespace

bool FileKey::operator<(const FileKey &o) const {
  return std::tie(path, size, mtime_ns) < std::tie(o.path, o.size, o.mtime_ns);
}

bool file_key(const std::string &path, FileKey &key) {
  std::error_code ec;
  const fs::path canon = fs::canonical(path, ec);
  if (ec) return false;
  struct stat st {};
  if (::stat(canon.c_str(), &st) != 0) return false;
  key.path = canon.string();
  key.size = static_cast<uint64_t>(st.st_size);
  key.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return true;
}

double scan_timeout_s() {
  if (const char *e = std::getenv("ATTITUDE_PLUGIN_SCAN_TIMEOUT"); e && *e) {
    double v = 0;
    if (parse_number(e, v) && v > 0 && v < 1e6) return v;
  }
  return 10.0;
}

std::string scan_cache_path() {
  if (const char *e = std::getenv("ATTITUDE_PLUGIN_CACHE"); e && std::string(e) == "off") return {};
  fs::path dir;
  if (const char *e = std::getenv("ATTITUDE_CACHE"); e && *e)
    dir = e;
  else if (const char *x = std::getenv("XDG_CACHE_HOME"); x && *x)
    dir = fs::path(x) / "attitude";
  else if (const char *h = std::getenv("HOME"); h && *h)
    dir = fs::path(h) / ".cache" / "attitude";
  else
    return {};
  return (dir / "plugin-scan.bin").string();
}

ScanCache read_scan_cache(const std::string &path) {
  ScanCache cache;
  if (path.empty()) return cache;
  std::ifstream f(path, std::ios::binary);
  if (!f) return cache;
  std::ostringstream buf;
  buf << f.rdbuf();
  const std::string bytes = buf.str();
  if (bytes.size() > kCacheMaxBytes || bytes.compare(0, kCacheMagic.size(), kCacheMagic) != 0) return cache;
  const std::string body = bytes.substr(kCacheMagic.size());
  try {
    ByteReader r(body);
    const uint32_t n = r.u32();
    for (uint32_t i = 0; i < n; ++i) {
      FileKey k;
      k.path = r.str(4096);
      k.size = r.u64();
      k.mtime_ns = static_cast<int64_t>(r.u64());
      ScanRecord rec;
      rec.ok = r.u32() == 1;
      rec.problem = r.str(1 << 16);
      rec.description = r.blob(16u << 20);
      cache[k] = std::move(rec);
    }
  } catch (const Error &) {
    return {};  // damaged: scanned again
  }
  return cache;
}

bool write_scan_cache(const std::string &path, const ScanCache &cache) {
  if (path.empty()) return false;
  ByteWriter w;
  std::vector<const ScanCache::value_type *> keep;
  for (const auto &e : cache) {
    FileKey now;
    if (file_key(e.first.path, now) && now.size == e.first.size && now.mtime_ns == e.first.mtime_ns) keep.push_back(&e);
  }
  w.u32(static_cast<uint32_t>(keep.size()));
  for (const auto *e : keep) {
    w.str(e->first.path);
    w.u64(e->first.size);
    w.u64(static_cast<uint64_t>(e->first.mtime_ns));
    w.u32(e->second.ok ? 1 : 0);
    w.str(e->second.problem);
    w.str(e->second.description);
  }
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return false;
    f << kCacheMagic << w.bytes();
    if (!f.flush()) {
      fs::remove(tmp, ec);
      return false;
    }
  }
  fs::rename(tmp, path, ec);
  if (!ec) return true;
  std::error_code ignored;
  fs::remove(tmp, ignored);
  return false;
}

ScanRecord scan_in_child(const std::string &path, double timeout_s) {
  ScanRecord rec;
  // The load lock is held across the fork, so that no other thread of this process is inside dlopen (the
  // child's copy of the loader stays consistent); the child inherits it locked and loads without it.
  std::lock_guard<std::mutex> lock(plugin_load_mutex());
  IsolatedPool child(1, timeout_s);
  child.run(
      1, [](std::size_t) { return true; },
      [&](std::size_t, std::string &payload) {
        // What the plugin prints goes to stderr, never into this program's output.
        ::dup2(2, 1);
        payload = answer(path);
      },
      [&](std::size_t, const IsolatedPool::Outcome &o) {
        if (!o.completed) {
          rec.problem = path + ": broken: " + o.failure + " while it was scanned (`attitude check-plugin " + path +
                        "` tells more)";
        } else if (o.payload[0] == 'N') {
          rec.problem = o.payload.substr(1);
        } else if (o.payload[0] == 'Y') {
          rec.ok = true;
          rec.description = o.payload.substr(1);
        } else {
          rec.problem = path + ": broken: its scan sent an unreadable answer";
        }
      });
  return rec;
}

}  // namespace attitude
