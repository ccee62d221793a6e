#include <attitude/core/error.hpp>
#include <attitude/hosting/plugin_call.hpp>
#include <attitude/hosting/plugin_description.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/hosting/plugin_scan.hpp>

#include <attitude/core/edit_distance.hpp>
#include <attitude/core/number_text.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>
#include <unistd.h>

#ifndef ATTITUDE_PLUGIN_DIR_FROM_BIN
#define ATTITUDE_PLUGIN_DIR_FROM_BIN "../lib/attitude/plugins"
#endif

namespace attitude {
namespace {

namespace fs = std::filesystem;

bool same_filter(const att_filter_desc &scanned, const att_filter_desc &now) {
  if (scanned.param_count != now.param_count) return false;
  for (uint32_t i = 0; i < scanned.param_count; ++i) {
    const att_param_desc &a = scanned.params[i], &b = now.params[i];
    if (a.id != b.id || a.type != b.type || a.count != b.count || std::strcmp(a.key, b.key) != 0) return false;
  }
  return true;
}

bool valid_id(const char *s) {
  if (!s || !*s) return false;
  if (!(std::islower(static_cast<unsigned char>(s[0])) || std::isdigit(static_cast<unsigned char>(s[0])))) return false;
  for (const char *p = s; *p; ++p) {
    const unsigned char c = static_cast<unsigned char>(*p);
    if (!(std::islower(c) || std::isdigit(c) || c == '.' || c == '_' || c == '-')) return false;
  }
  return std::strlen(s) <= 128;
}

bool valid_key(const char *s) {
  if (!s || !*s || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  for (const char *p = s; *p; ++p) {
    const unsigned char c = static_cast<unsigned char>(*p);
    if (!(std::islower(c) || std::isdigit(c) || c == '_')) return false;
  }
  return std::strlen(s) <= 64;
}

bool valid_text(const char *s, std::size_t max = 4096) {
  if (!s) return false;
  return std::strlen(s) <= max;  // a NUL within max bytes; strlen on a wild pointer cannot be guarded
}

void ATT_CALL host_log(void *host_data, int32_t level, const char *msg) {
  static const char *names[] = {"debug", "info", "warning", "error"};
  const char *lv = (level >= 0 && level <= 3) ? names[level] : "log";
  if (level < ATT_LOG_WARN && !std::getenv("ATTITUDE_PLUGIN_DEBUG")) return;
  std::fprintf(stderr, "[plugin %s] %s: %s\n", host_data ? static_cast<const char *>(host_data) : "?", lv,
               msg ? msg : "(null)");
}

std::string exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

}  // namespace

std::string validate_filter_desc(const att_filter_desc *d) {
  if (!d) return "descriptor: NULL";
  if (d->size < sizeof(att_filter_desc)) return "descriptor.size: " + std::to_string(d->size) + ", expected at least " + std::to_string(sizeof(att_filter_desc));
  if (!valid_id(d->id)) return std::string("descriptor.id: '") + (d->id ? d->id : "(null)") + "' is not a valid id ([a-z0-9][a-z0-9._-]*, at most 128 characters)";
  const std::string who = std::string("filter '") + d->id + "'";
  if (!valid_text(d->name, 256) || !*d->name) return who + ": name: missing";
  if (!valid_text(d->version, 64) || !*d->version) return who + ": version: missing";
  if (!valid_text(d->vendor, 256)) return who + ": vendor: missing";
  if (!valid_text(d->description)) return who + ": description: missing";
  if (d->param_count > 1024) return who + ": param_count: " + std::to_string(d->param_count) + " (at most 1024)";
  if (d->param_count && !d->params) return who + ": params: NULL with param_count " + std::to_string(d->param_count);
  std::set<uint32_t> ids;
  std::set<std::string> keys;
  for (uint32_t i = 0; i < d->param_count; ++i) {
    const att_param_desc &p = d->params[i];
    const std::string pw = who + ": parameter #" + std::to_string(i) + (valid_key(p.key) ? std::string(" '") + p.key + "'" : std::string());
    if (!valid_key(p.key)) return pw + ": key: '" + (p.key ? std::string(p.key).substr(0, 64) : "(null)") + "' is not a valid key ([a-z][a-z0-9_]*)";
    if (!ids.insert(p.id).second) return pw + ": id " + std::to_string(p.id) + " is used twice";
    if (!keys.insert(p.key).second) return pw + ": key is used twice";
    if (p.type < ATT_PARAM_F64 || p.type > ATT_PARAM_ENUM) return pw + ": type " + std::to_string(p.type) + " is unknown";
    if (p.count < 1 || p.count > 64) return pw + ": count " + std::to_string(p.count) + " outside [1, 64]";
    if (!valid_text(p.unit, 64)) return pw + ": unit: missing (use \"\" for dimensionless)";
    if (!valid_text(p.description)) return pw + ": description: missing";
    if (!std::isfinite(p.min_value) || !std::isfinite(p.max_value)) return pw + ": range is not finite";
    if (p.min_value > p.max_value)
      return pw + ": min " + format_number(p.min_value, 10) + " > max " + format_number(p.max_value, 10);
    if (!p.default_value) return pw + ": default_value: NULL";
    for (uint32_t k = 0; k < p.count; ++k) {
      const double v = p.default_value[k];
      if (!(v >= p.min_value && v <= p.max_value))
        return pw + ": default " + format_number(v, 10) + " outside [" + format_number(p.min_value, 10) + ", " +
               format_number(p.max_value, 10) + "]";
      if (p.type != ATT_PARAM_F64 && v != std::floor(v))
        return pw + ": default " + format_number(v, 10) + " is not an integer";
    }
    if (p.type == ATT_PARAM_BOOL && (p.min_value < 0 || p.max_value > 1)) return pw + ": a bool's range must lie in [0, 1]";
    if (p.type == ATT_PARAM_ENUM) {
      if (!p.enum_labels) return pw + ": enum_labels: NULL for an enum";
      std::size_t n = 0;
      while (n < 256 && p.enum_labels[n]) {
        if (!valid_text(p.enum_labels[n], 64) || !*p.enum_labels[n]) return pw + ": enum label #" + std::to_string(n) + " is empty";
        ++n;
      }
      if (n == 0 || n >= 256) return pw + ": enum_labels: expected 1 to 255 labels, NULL-terminated";
      if (p.min_value != 0 || p.max_value != static_cast<double>(n - 1))
        return pw + ": an enum's range must be [0, " + std::to_string(n - 1) + "] for its " + std::to_string(n) + " labels";
    }
  }
  return {};
}

std::string validate_library(const att_library *lib, uint32_t version) {
  (void)version;
  if (!lib) return "negotiate: library is NULL";
  if (lib->size < sizeof(att_library)) return "library.size: " + std::to_string(lib->size) + ", expected at least " + std::to_string(sizeof(att_library));
  if (!lib->get_filter || !lib->create) return "library: get_filter or create is NULL";
  if (lib->filter_count == 0) return "library.filter_count: 0 (a plugin must provide at least one filter)";
  if (lib->filter_count > 4096) return "library.filter_count: " + std::to_string(lib->filter_count) + " (at most 4096)";
  std::set<std::string> ids;
  for (uint32_t i = 0; i < lib->filter_count; ++i) {
    const att_filter_desc *d = lib->get_filter(i);
    if (!d) return "get_filter(" + std::to_string(i) + "): NULL below filter_count";
    std::string why = validate_filter_desc(d);
    if (!why.empty()) return why;
    if (!ids.insert(d->id).second) return std::string("filter '") + d->id + "': id is used twice in this library";
  }
  if (lib->get_filter(lib->filter_count) != nullptr) return "get_filter(filter_count): not NULL";
  return {};
}

std::mutex &plugin_load_mutex() {
  static std::mutex m;
  return m;
}

std::shared_ptr<const PluginLibrary> PluginRegistry::load_file(const std::string &path, std::string &problem) {
  std::lock_guard<std::mutex> lock(plugin_load_mutex());
  return load_file_unlocked(path, problem);
}

std::shared_ptr<const PluginLibrary> load_file_unlocked(const std::string &path, std::string &problem) {
  void *h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char *e = dlerror();
    problem = path + ": cannot load: " + (e ? e : "dlopen failed");
    return nullptr;
  }
  void *sym = dlsym(h, ATT_ENTRY_SYMBOL);
  if (!sym) {
    problem = path + ": entry symbol '" ATT_ENTRY_SYMBOL "' not found (not an attitude plugin)";
    return nullptr;  // never dlclose: a half-initialised library may have registered atexit handlers
  }
  att_negotiate_fn negotiate = nullptr;
  std::memcpy(&negotiate, &sym, sizeof negotiate);
  // The host API and the path string live as long as the process (libraries are never unloaded).
  auto lib = std::make_shared<PluginLibrary>();
  lib->path = path;
  static std::vector<std::unique_ptr<std::string>> names;  // guarded by plugin_load_mutex()
  static std::vector<std::unique_ptr<att_host_api>> apis;
  names.push_back(std::make_unique<std::string>(fs::path(path).filename().string()));
  apis.push_back(std::make_unique<att_host_api>(att_host_api{sizeof(att_host_api), 0, names.back()->data(), &host_log}));
  att_negotiate_in in{};
  in.hdr.type = ATT_T_NEGOTIATE_IN;
  in.hdr.size = sizeof in;
  in.min_version = kMinInterfaceVersion;
  in.max_version = ATT_INTERFACE_VERSION;
  in.host = apis.back().get();
  in.plugin_path = path.c_str();
  att_negotiate_out out{};
  out.hdr.type = ATT_T_NEGOTIATE_OUT;
  out.hdr.size = sizeof out;
  att_result r = ATT_OK;
  {
    const PluginCall call(names.back()->c_str(), "attitude_negotiate");
    r = negotiate(&in, &out);
  }
  if (r != ATT_OK) {
    problem = path + ": negotiate: returned " + std::to_string(r) +
              (r == ATT_E_UNSUPPORTED ? " (no interface version in [" + std::to_string(in.min_version) + ", " +
                                            std::to_string(in.max_version) + "] supported)"
                                      : std::string());
    return nullptr;
  }
  if (out.version < in.min_version || out.version > in.max_version) {
    problem = path + ": negotiate: chose interface version " + std::to_string(out.version) + ", outside the offered [" +
              std::to_string(in.min_version) + ", " + std::to_string(in.max_version) + "]";
    return nullptr;
  }
  std::string why;
  {
    const PluginCall call(names.back()->c_str(), "get_filter");
    why = validate_library(out.library, out.version);
  }
  if (!why.empty()) {
    problem = path + ": " + why;
    return nullptr;
  }
  lib->version = out.version;
  lib->library = out.library;
  for (uint32_t i = 0; i < out.library->filter_count; ++i) lib->filters.push_back(out.library->get_filter(i));
  return lib;
}

std::vector<std::string> PluginRegistry::default_folders() {
  std::vector<std::string> dirs;
  if (const char *env = std::getenv("ATTITUDE_PLUGIN_PATH")) {
    std::string s(env);
    std::size_t b = 0;
    while (b <= s.size()) {
      const std::size_t e = s.find(':', b);
      const std::string part = s.substr(b, e == std::string::npos ? std::string::npos : e - b);
      if (!part.empty()) dirs.push_back(part);
      if (e == std::string::npos) break;
      b = e + 1;
    }
  }
  const std::string bin = exe_dir();
  if (!bin.empty()) dirs.push_back((fs::path(bin) / ATTITUDE_PLUGIN_DIR_FROM_BIN).lexically_normal().string());
  return dirs;
}

const att_library &entry_points(const PluginLibrary &lib) {
  if (lib.library) return *lib.library;
  if (const att_library *l = lib.loaded.load(std::memory_order_acquire)) return *l;
  std::string problem;
  std::shared_ptr<const PluginLibrary> now;
  {
    std::lock_guard<std::mutex> lock(plugin_load_mutex());
    if (const att_library *l = lib.loaded.load(std::memory_order_acquire)) return *l;
    now = load_file_unlocked(lib.path, problem);
    if (!now) throw Error(problem);
    // The code must provide what the scan described: the registry's copies are what the host checks values
    // against.
    for (const att_filter_desc *d : lib.filters) {
      const auto it = std::find_if(now->filters.begin(), now->filters.end(),
                                   [&](const att_filter_desc *n) { return std::strcmp(n->id, d->id) == 0; });
      if (it == now->filters.end() || !same_filter(*d, **it))
        throw Error(lib.path + ": filter '" + d->id +
                    "' is not what its scan described (the file changed or its "
                    "descriptors differ from one load to the next); run again to scan it anew");
    }
    lib.loaded.store(now->library, std::memory_order_release);
  }
  return *now->library;
}

void PluginRegistry::scan(const std::vector<std::string> &folders) {
  const std::string cache_path = scan_cache_path();
  ScanCache cache = read_scan_cache(cache_path);
  bool cache_changed = false;
  const double timeout = scan_timeout_s();
  for (const auto &dir : folders) {
    std::error_code ec;
    const bool is_dir = fs::is_directory(dir, ec);
    const std::string entry = is_dir ? dir : dir + " (missing)";
    if (std::find(searched_.begin(), searched_.end(), entry) == searched_.end()) searched_.push_back(entry);
    if (!is_dir) continue;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path p = it->path();
      if (p.extension() == ".so" && fs::is_regular_file(p, ec)) files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    for (const auto &p : files) {
      const std::string canon = fs::weakly_canonical(p, ec).string();
      if (std::find(loaded_paths_.begin(), loaded_paths_.end(), canon) != loaded_paths_.end()) continue;
      loaded_paths_.push_back(canon);
      FileKey key;
      ScanRecord rec;
      if (file_key(p.string(), key) && cache.count(key)) {
        rec = cache[key];
        // The cache names the canonical path; messages name the file as found.
        if (!rec.ok && rec.problem.compare(0, key.path.size(), key.path) == 0 && key.path != p.string())
          rec.problem = p.string() + rec.problem.substr(key.path.size());
      } else {
        rec = scan_in_child(p.string(), timeout);
        if (!key.path.empty()) {
          ScanRecord stored = rec;
          if (!stored.ok && stored.problem.compare(0, p.string().size(), p.string()) == 0)
            stored.problem = key.path + stored.problem.substr(p.string().size());
          cache[key] = std::move(stored);
          cache_changed = true;
        }
      }
      std::shared_ptr<PluginLibrary> lib;
      if (rec.ok) {
        try {
          auto copies = std::make_shared<DescriptorCopies>();
          lib = std::make_shared<PluginLibrary>();
          lib->path = p.string();
          lib->version = deserialise_descriptors(rec.description, *copies);
          lib->filters = copies->all();
          lib->copies = copies;
          // Checked again here, on host memory: the child's answer crossed a pipe from a process running plugin
          // code, and the cache is a file.
          std::set<std::string> ids;
          for (const att_filter_desc *d : lib->filters) {
            const std::string why = validate_filter_desc(d);
            if (!why.empty()) throw Error(why);
            if (!ids.insert(d->id).second)
              throw Error(std::string("filter '") + d->id + "': id is used twice in this library");
          }
          if (lib->filters.empty()) throw Error("no filter");
          if (lib->version < kMinInterfaceVersion || lib->version > ATT_INTERFACE_VERSION)
            throw Error("interface version " + std::to_string(lib->version));
        } catch (const Error &e) {
          rec.ok = false;
          rec.problem = p.string() + ": broken: its scan's description is not valid: " + e.what();
          lib.reset();
        }
      }
      if (!lib) {
        problems_.push_back({p.string(), rec.problem});
        continue;
      }
      libraries_.push_back(lib);
      for (const att_filter_desc *d : lib->filters) {
        const auto dup = std::find_if(filters_.begin(), filters_.end(),
                                      [&](const FilterEntry &f) { return std::strcmp(f.desc->id, d->id) == 0; });
        if (dup != filters_.end()) {
          problems_.push_back({p.string(), p.string() + ": filter '" + d->id + "' is already provided by " +
                                               dup->library->path + " (this one is ignored)"});
          continue;
        }
        filters_.push_back({d, lib});
      }
    }
  }
  if (cache_changed) write_scan_cache(cache_path, cache);
}

const FilterEntry *PluginRegistry::find(const std::string &id) const {
  for (const auto &f : filters_)
    if (id == f.desc->id) return &f;
  const FilterEntry *hit = nullptr;
  for (const auto &f : filters_) {
    const char *dot = std::strrchr(f.desc->id, '.');
    if (dot && id == dot + 1) {
      if (hit) return nullptr;  // ambiguous
      hit = &f;
    }
  }
  return hit;
}

std::vector<std::string> PluginRegistry::suggestions(const std::string &id) const {
  std::vector<std::string> ids;
  for (const auto &f : filters_) ids.emplace_back(f.desc->id);
  return similar_names(id, ids);
}

std::string capability_names(uint64_t caps) {
  static const std::pair<uint64_t, const char *> names[] = {
      {ATT_CAP_USES_GYRO, "gyro"},          {ATT_CAP_USES_ACCEL, "accel"},
      {ATT_CAP_USES_MAG, "mag"},            {ATT_CAP_OUT_COVARIANCE, "covariance"},
      {ATT_CAP_OUT_GYRO_BIAS, "gyro-bias"}, {ATT_CAP_USES_QSF, "qsf"},
      {ATT_CAP_REALTIME_SAFE, "realtime"},  {ATT_CAP_DETERMINISTIC, "deterministic"},
      {ATT_CAP_FRAME_NED, "ned"},           {ATT_CAP_USES_DEVICE_ATTITUDE, "device-attitude"},
      {ATT_CAP_NON_CAUSAL, "non-causal"}};
  std::string s;
  uint64_t known = 0;
  for (const auto &n : names) {
    known |= n.first;
    if (caps & n.first) s += (s.empty() ? "" : ",") + std::string(n.second);
  }
  if (caps & ~known) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%llx", static_cast<unsigned long long>(caps & ~known));
    s += (s.empty() ? "" : ",") + std::string(buf);
  }
  return s;
}

const char *param_type_name(uint32_t type) {
  switch (type) {
    case ATT_PARAM_F64: return "real";
    case ATT_PARAM_I64: return "integer";
    case ATT_PARAM_BOOL: return "bool";
    case ATT_PARAM_ENUM: return "enum";
    default: return "?";
  }
}

}  // namespace attitude
