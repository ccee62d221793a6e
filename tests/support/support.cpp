#include "support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <attitude/core/error.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace attitude::test {

namespace fs = std::filesystem;

const PluginRegistry &plugins() {
  static const PluginRegistry reg = [] {
    PluginRegistry r;
    r.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
    return r;
  }();
  return reg;
}

const FilterEntry &filter(const std::string &id) {
  const FilterEntry *e = plugins().find(id);
  if (!e) FAIL("plugin '" << id << "' not found in " << ATTITUDE_TEST_BUILD_PLUGIN_DIR);
  return *e;
}

std::string datasets() {
  std::string d;
  if (const char *env = std::getenv("ATTITUDE_DATASETS"); env && *env)
    d = env;
  else
    d = ATTITUDE_TEST_DEFAULT_DATASETS;
  std::error_code ec;
  return fs::is_directory(d, ec) ? d : std::string();
}

std::string tyrex_dev() {
  const fs::path root = fs::path(attitude_cache_dir()) / "tyrex-dev" / "tyrex";
  std::error_code ec;
  return fs::is_regular_file(root / "manifest.csv", ec) ? root.string() : std::string();
}

std::vector<std::string> csv_fields(const std::string &line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"')
      quoted = !quoted;
    else if (ch == ',' && !quoted) {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  f.push_back(cur);
  return f;
}

std::string dataset_file(const std::string &relative) {
  const std::string d = datasets();
  if (d.empty()) throw Error("shared datasets not found");
  return (fs::path(d) / relative).string();
}

std::string test_plugin_dir() {
  return ATTITUDE_TEST_PLUGIN_DIR;
}

const FilterEntry &test_plugin_filter(const std::string &name) {
  static std::map<std::string, FilterEntry> loaded;
  auto it = loaded.find(name);
  if (it == loaded.end()) {
    std::string why;
    const auto lib = PluginRegistry::load_file(test_plugin_dir() + "/" + name + ".so", why);
    if (!lib || lib->filters.empty()) FAIL("test plugin '" << name << "' did not load: " << why);
    it = loaded.emplace(name, FilterEntry{lib->filters[0], lib}).first;
  }
  return it->second;
}
std::string source_dir() {
  return ATTITUDE_SOURCE_DIR;
}

FilterInstance make_filter(const std::string &id, const std::map<std::string, double> &params, uint32_t frame) {
  FilterInstance f(filter(id), frame);
  for (const auto &[k, v] : params) f.set_param(k, {v});
  return f;
}

std::vector<Quat> run_filter(FilterInstance &f, const Recording &r, const att_init_info *init,
                             std::vector<att_output> *outputs) {
  f.initialize(init);
  std::vector<att_output> outs;
  const auto st = f.run(r.samples, outs);
  INFO(st.message);
  REQUIRE(st.ok);
  std::vector<Quat> q(outs.size());
  for (std::size_t i = 0; i < outs.size(); ++i)
    q[i] = (outs[i].valid & ATT_O_ATTITUDE) ? to_quat(outs[i].q) : nan_quat();
  if (outputs) *outputs = std::move(outs);
  return q;
}

std::string temp_dir(const std::string &name) {
  const fs::path d = fs::temp_directory_path() / ("attitude-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void write_broad_csv(const Recording &r, const std::string &path, std::size_t first_scored) {
  std::ofstream f(path);
  f << "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n";
  f.precision(12);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const att_sample &s = r.samples[i];
    const Quat &q = r.truth[i];
    f << static_cast<double>(s.t_ns) * 1e-9 << "," << s.gyro.x << "," << s.gyro.y << "," << s.gyro.z << "," << s.accel.x
      << "," << s.accel.y << "," << s.accel.z << "," << s.mag.x << "," << s.mag.y << "," << s.mag.z << "," << q.w()
      << "," << q.x() << "," << q.y() << "," << q.z() << "\n";
  }
  fs::path meta(path);
  meta.replace_extension(".meta.json");
  std::ofstream(meta) << "{\"sampling_rate_hz\": " << r.rate_hz << ", \"movement_intervals_samples_half_open\": [["
                      << first_scored << ", " << r.size() << "]]}";
}

std::vector<std::string> graph_problems(const std::string &yaml, bool resolve) {
  try {
    Graph g = parse_graph_text(yaml, "g.yaml", "/graphs");
    if (resolve) resolve_graph(g, plugins());
  } catch (const GraphError &e) {
    return e.problems();
  }
  return {};
}

int run_cli(const std::string &args, std::string *out, std::string *err) {
  static const std::string dir = temp_dir("cli");
  const std::string cmd = std::string(ATTITUDE_CLI) + " " + args + " > " + dir + "/out 2> " + dir + "/err";
  const int rc = std::system(cmd.c_str());
  if (out) *out = read_file(dir + "/out") + read_file(dir + "/err");
  if (err) *err = read_file(dir + "/err");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

RunSummary run_graph_text(const std::string &name, const std::string &yaml) {
  const std::string dir = temp_dir(name);
  const std::string path = dir + "/graph.yaml";
  write_file_atomic(path, yaml);
  Graph g = parse_graph(path);
  PluginRegistry reg;
  reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
  resolve_graph(g, reg);
  RunOptions opt;
  opt.output_dir = dir + "/out";
  return run_graph(g, opt);
}

att_init_info init_with_attitude(const Quat &q) {
  att_init_info i = make_init_info();
  i.valid = ATT_I_ATTITUDE;
  i.q0 = to_att(q.normalized());
  return i;
}

double angle_deg(const Quat &a, const Quat &b) {
  return qad(a, b) * kDeg;
}

Vec3 magnet_near_static_device(double t) {
  if (t < 6.0 || t > 12.0) return Vec3::Zero();
  constexpr double pi = 3.14159265358979323846;
  const double s = std::min({1.0, (t - 6.0) / 0.5, (12.0 - t) / 0.5});
  const Vec3 fl(25 * std::sin(2 * pi * 1.3 * t), 20 * std::sin(2 * pi * 0.7 * t + 1),
                30 * std::sin(2 * pi * 2.1 * t + 2));
  return s * (Vec3(180, -140, 150) + fl);
}

}  // namespace attitude::test
