// Shared helpers of the test suite.
#pragma once

#include <attitude/core/recording.hpp>
#include <attitude/core/rotation.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/hosting/filter_instance.hpp>
#include <attitude/hosting/plugin_registry.hpp>

#include <map>
#include <string>
#include <vector>

namespace attitude::test {

// The plugins of this build (scanned once).
const PluginRegistry &plugins();
const FilterEntry &filter(const std::string &id);  // fails the test if absent

// The shared datasets folder (ATTITUDE_DATASETS, else ../shared/datasets beside the checkout), or "" if
// it does not exist. Data tests call require_datasets() first.
std::string datasets();
// Path of a file under datasets(); throws if datasets() is empty.
std::string dataset_file(const std::string &relative);
// The development set of the smartphone benchmark (84 recordings) as tools/dev-datasets.sh unpacked it
// (<attitude cache>/tyrex-dev/tyrex; CTest's "dev-set: unpack" fixture runs the script first), or "" if it is
// not there (no archive in the shared datasets).
std::string tyrex_dev();
// The fields of one CSV line: split at commas outside double quotes, the quotes dropped (the reference
// scores quote the algorithm names that contain commas).
std::vector<std::string> csv_fields(const std::string &line);
// The folder the built test plugins (misbehaving ones included) are in.
std::string test_plugin_dir();
// The first filter of test plugin `name` (test_plugin_dir()/<name>.so, e.g. "sdk_probe"), loaded once;
// fails the test if it does not load.
const FilterEntry &test_plugin_filter(const std::string &name);
std::string source_dir();

// Creates `id` with scalar parameters set by key.
FilterInstance make_filter(const std::string &id, const std::map<std::string, double> &params = {},
                           uint32_t frame = ATT_FRAME_ENU);

// Runs a filter over a recording (initialize(init) first) and returns the attitude per sample (NaN where
// the filter had none). Fails the test if the run fails.
std::vector<Quat> run_filter(FilterInstance &f, const Recording &r, const att_init_info *init = nullptr,
                             std::vector<att_output> *outputs = nullptr);

// Writes `yaml` as <temp_dir(name)>/graph.yaml, resolves it against this build's plugins and runs it, the
// results under <temp_dir(name)>/out.
RunSummary run_graph_text(const std::string &name, const std::string &yaml);

// Writes a synthetic recording (with truth) as a BROAD CSV beside its .meta.json (rate, the samples from
// `first_scored` on scored).
void write_broad_csv(const Recording &r, const std::string &path, std::size_t first_scored = 0);

// Runs the `attitude` program with `args` (a shell command line's arguments) and returns its exit status
// (-1 if it did not exit). `out` gets its standard output followed by its standard error; `err` the standard
// error alone.
int run_cli(const std::string &args, std::string *out = nullptr, std::string *err = nullptr);

// The problems parse_graph_text (and, with `resolve`, resolve_graph against test::plugins()) reports for a
// graph's text (as "g.yaml" in "/graphs"); empty when it is accepted.
std::vector<std::string> graph_problems(const std::string &yaml, bool resolve = true);

// A fresh folder for files a test writes (under the system temp folder, unique per process and name).
std::string temp_dir(const std::string &name);

// An init info holding only an initial attitude.
att_init_info init_with_attitude(const Quat &q);

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// The test programs' main: runs Catch2; with needs_datasets, exits 77 (CTest: skipped) with a message
// when the shared datasets are absent.
int run_catch(int argc, char **argv, bool needs_datasets);
// The angle between two attitudes, degrees.
double angle_deg(const Quat &a, const Quat &b);

// A magnet near a static device (the seed paper's Fig. 11 setting), in the world frame, uT, to add to the
// Earth field: between t = 6 s and 12 s (0.5 s ramps) 180/-140/150 uT plus fluctuations of 20-30 uT at
// 0.7-2.1 Hz, so the field's norm rises to about 240 uT.
Vec3 magnet_near_static_device(double t);

}  // namespace attitude::test
