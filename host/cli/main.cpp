// attitude: the command-line host.
//
//   attitude run GRAPH.yaml [--output-dir DIR] [--threads N] [--shard K/N] [--plugin-path DIR]... [--quiet]
//   attitude merge DIR... [--output-dir DIR] [--graph GRAPH.yaml]
//   attitude report RESULTS_DIR [-o FILE]                  (one self-contained HTML page of the results)
//   attitude plugins [--plugin-path DIR]... [--json]        (fitted to the terminal's width, or JSON)
//   attitude describe FILTER [--plugin-path DIR]... [--json]
//   attitude check-plugin FILE... [--timeout S] [--filter ID]... [--check NAME]...   (conformance checks)
//
// Exit status: 0 success; 1 the run had failures (a recording that could not be read, a filter that
// failed); 2 bad usage or a bad graph (nothing was run); 130 interrupted (SIGINT/SIGTERM: the finished jobs
// are in run.json, `--resume` finishes the run).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <attitude/core/error.hpp>
#include <attitude/core/number_text.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <attitude/hosting/param_text.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/table_writer.hpp>
#include <attitude/report/report.hpp>
#include <attitude/runner/output_dir.hpp>
#include <attitude/runner/journal.hpp>
#include <attitude/runner/runner.hpp>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "plugin_json.hpp"
#include "text_layout.hpp"

namespace {

namespace fs = std::filesystem;

using namespace attitude;

constexpr int kOk = 0, kRunFailed = 1, kBadUsage = 2, kInterrupted = 130;

// Set by SIGINT / SIGTERM: the run starts no new job, keeps the finished ones and writes run.json; a
// second signal ends the program at once.
std::atomic<bool> g_interrupt{false};
extern "C" void on_signal(int sig) {
  if (g_interrupt.exchange(true)) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

PluginRegistry scan(const std::vector<std::string> &extra) {
  PluginRegistry reg;
  std::vector<std::string> dirs = extra;
  for (auto &d : PluginRegistry::default_folders()) dirs.push_back(d);
  reg.scan(dirs);
  return reg;
}

void print_problems(const PluginRegistry &reg) {
  for (const auto &p : reg.problems()) std::fprintf(stderr, "warning: plugin rejected: %s\n", p.message.c_str());
}

int cmd_plugins(const std::vector<std::string> &paths, bool json) {
  const PluginRegistry reg = scan(paths);
  if (json) {
    std::printf("%s", cli::plugins_json(reg).c_str());
    return kOk;
  }
  const std::size_t width = cli::output_width();
  Table t;
  t.columns = {"id", "name", "version", "capabilities", "file"};
  for (const auto &f : reg.filters())
    t.rows.push_back({f.desc->id, f.desc->name, f.desc->version, capability_names(f.desc->capabilities), f.library->path});
  std::printf("%s", cli::table_text(t, width, {false, true, false, true, true}).c_str());
  std::printf("%zu filter(s) in %zu plugin file(s)\n", reg.filters().size(), reg.libraries().size());
  // The files that were rejected (broken ones included: scanned apart, they cost only their scan), each with
  // the reason: part of the listing.
  if (!reg.problems().empty()) std::printf("%zu plugin file problem(s):\n", reg.problems().size());
  for (const auto &p : reg.problems()) std::printf("  %s", cli::wrap_text(p.message, width - 2, "    ").c_str());
  return kOk;
}

int cmd_describe(const std::string &id, const std::vector<std::string> &paths, bool json) {
  const PluginRegistry reg = scan(paths);
  const FilterEntry *f = reg.find(id);
  if (!f) {
    const auto sug = reg.suggestions(id);
    std::fprintf(stderr, "error: no plugin provides filter '%s'%s%s%s; see `attitude plugins`\n", id.c_str(),
                 sug.empty() ? "" : " (did you mean '", sug.empty() ? "" : sug[0].c_str(), sug.empty() ? "" : "'?)");
    print_problems(reg);
    return kBadUsage;
  }
  if (json) {
    std::printf("%s", cli::filter_json(*f).c_str());
    return kOk;
  }
  const std::size_t width = cli::output_width();
  const att_filter_desc &d = *f->desc;
  std::printf(
      "%s",
      cli::wrap_text(std::string(d.id) + ": " + d.name + " " + d.version + " (" + d.vendor + ")", width, "  ").c_str());
  std::printf("%s", cli::wrap_text("file: " + f->library->path + " (interface version " +
                                       std::to_string(f->library->version) + ")",
                                   width, "  ")
                        .c_str());
  std::printf("%s", cli::wrap_text("capabilities: " + capability_names(d.capabilities), width, "  ").c_str());
  std::printf("%s\n", cli::wrap_text(d.description, width).c_str());
  if (d.param_count == 0) {
    std::printf("no parameters\n");
    return kOk;
  }
  Table t;
  t.columns = {"key", "type", "unit", "range", "default", "flags", "description"};
  for (uint32_t i = 0; i < d.param_count; ++i) {
    const att_param_desc &p = d.params[i];
    std::string type = param_type_name(p.type);
    if (p.count > 1) type += "[" + std::to_string(p.count) + "]";
    std::string range;
    if (p.type == ATT_PARAM_ENUM) {
      for (std::size_t k = 0; p.enum_labels[k]; ++k) range += (k ? "|" : "") + std::string(p.enum_labels[k]);
    } else if (p.type == ATT_PARAM_BOOL) {
      range = "true|false";
    } else {
      range = "[" + format_number(p.min_value, 10) + ", " + format_number(p.max_value, 10) + "]";
    }
    const std::string def = param_values_text(p, std::vector<double>(p.default_value, p.default_value + p.count));
    std::string flags = (p.flags & ATT_PF_RUNTIME) ? "runtime" : "";
    if (p.flags & ATT_PF_READONLY) flags += flags.empty() ? "read-only" : ",read-only";
    t.rows.push_back({p.key, type, *p.unit ? p.unit : "-", range, def, flags, p.description});
  }
  std::printf("%s", cli::table_text(t, width, {false, false, false, false, true, false, true}).c_str());
  return kOk;
}

bool parse_shard(const std::string &text, RunOptions &opt) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t a = 0, b = 0;
    const unsigned long k = std::stoul(text.substr(0, slash), &a), n = std::stoul(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1 || n < 1 || k >= n) return false;
    opt.shard = k;
    opt.shards = n;
    return true;
  } catch (const std::exception &) {
    return false;
  }
}

int cmd_merge(const std::vector<std::string> &dirs, const std::string &output_dir, const std::string &graph_override) {
  RunSummary merged;
  try {
    std::vector<RunSummary> shards;
    for (const auto &d : dirs) shards.push_back(read_run_json(d + "/run.json"));
    merged = merge_runs(shards, dirs);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadUsage;  // nothing merged
  }
  const std::string graph_path = graph_override.empty() ? merged.graph_path : graph_override;
  Graph g;
  try {
    g = parse_graph(graph_path);
  } catch (const GraphError &e) {
    for (const auto &p : e.problems()) std::fprintf(stderr, "error: %s\n", p.c_str());
    return kBadUsage;
  }
  RunOptions opt;
  opt.output_dir = output_dir;
  const std::string out = output_dir_of(g, opt);
  merged.selections = selection_records(g, merged);
  write_file_atomic(out + "/run.json", run_to_json(merged));
  merged.files.push_back(out + "/run.json");
  // The shards' journals, when every shard has one (shards written before the journal existed have none).
  bool journals = true;
  for (const auto &d : dirs) journals = journals && std::filesystem::exists(d + "/" + kJournalFile);
  if (journals) {
    try {
      RunSummary header = merged;
      header.shard = 0;
      header.shards = 1;
      merge_journals(dirs, out, journal_run(header));
      merged.files.push_back(out + "/" + kJournalFile);
    } catch (const std::exception &e) {
      merged.problems.push_back(std::string("results journal: ") + e.what());
    }
  } else {
    std::fprintf(stderr, "note: a shard has no %s: the merged folder gets none\n", kJournalFile);
  }
  // The series files stay in the shards' folders.
  finish_run(g, merged, out, [](const std::string &text) { std::printf("%s\n", text.c_str()); }, dirs);
  for (const auto &f : merged.files) std::fprintf(stderr, "wrote %s\n", f.c_str());
  for (const auto &p : merged.problems) std::fprintf(stderr, "error: %s\n", p.c_str());
  return merged.ok() ? kOk : kRunFailed;
}

int cmd_report(const std::string &dir, const std::string &out_file) {
  const std::string out = out_file.empty() ? dir + "/report.html" : out_file;
  try {
    write_report(dir, out);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadUsage;  // nothing written
  }
  std::fprintf(stderr, "wrote %s\n", out.c_str());
  return kOk;
}

// What the run tells, as this program prints it: tables on stdout; notes, warnings and (on a terminal) the
// progress line on stderr, unless --quiet.
RunLog print_log(bool quiet) {
  const bool terminal = ::isatty(2) != 0;
  return [quiet, terminal](RunMessage kind, const std::string &text) {
    switch (kind) {
      case RunMessage::table: std::printf("%s\n", text.c_str()); break;
      case RunMessage::note: if (!quiet) std::fprintf(stderr, "note: %s\n", text.c_str()); break;
      case RunMessage::warning: if (!quiet) std::fprintf(stderr, "warning: %s\n", text.c_str()); break;
      case RunMessage::progress: {
        if (quiet || !terminal) break;
        std::fprintf(stderr, "\r%s   ", text.c_str());
        // The last job's message ends the line ("N/N jobs").
        const std::size_t slash = text.find('/'), space = text.find(' ');
        if (slash != std::string::npos && space != std::string::npos &&
            text.compare(0, slash, text, slash + 1, space - slash - 1) == 0)
          std::fprintf(stderr, "\n");
        break;
      }
    }
  };
}

int cmd_run(const std::string &graph_path, const std::vector<std::string> &paths, const RunOptions &opt, bool quiet) {
  Graph g;
  try {
    g = parse_graph(graph_path);
  } catch (const GraphError &e) {
    for (const auto &p : e.problems()) std::fprintf(stderr, "error: %s\n", p.c_str());
    return kBadUsage;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadUsage;
  }
  std::vector<std::string> dirs = g.plugin_paths;
  dirs.insert(dirs.end(), paths.begin(), paths.end());
  const PluginRegistry reg = scan(dirs);
  try {
    resolve_graph(g, reg);
  } catch (const GraphError &e) {
    for (const auto &p : e.problems()) std::fprintf(stderr, "error: %s\n", p.c_str());
    print_problems(reg);
    return kBadUsage;
  }
  // Before any job: a folder the results cannot be written to fails now, not after the last job.
  if (const auto bad = check_output_dir(g, output_dir_of(g, opt)); !bad.empty()) {
    for (const auto &p : bad) std::fprintf(stderr, "error: %s\n", p.c_str());
    return kBadUsage;
  }
  RunOptions o = opt;
  o.log = print_log(quiet);
  o.interrupt = &g_interrupt;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunSummary sum;
  try {
    sum = run_graph(g, o);
  } catch (const GraphError &e) {  // refused before any job ran (too many jobs)
    for (const auto &p : e.problems()) std::fprintf(stderr, "error: %s\n", p.c_str());
    return kBadUsage;
  } catch (const OutputBusy &e) {  // refused before any job ran (another run writes there)
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadUsage;
  }
  if (!quiet)
    for (const auto &f : sum.files)
      if (f.find("/estimates/") == std::string::npos && f.find("/series/") == std::string::npos)
        std::fprintf(stderr, "wrote %s\n", f.c_str());
  for (const auto &p : sum.problems) std::fprintf(stderr, "error: %s\n", p.c_str());
  if (sum.interrupted) return kInterrupted;
  return sum.ok() ? kOk : kRunFailed;
}

}  // namespace

// `attitude check-plugin ARGS`: the conformance checker is a program of its own, attitude-check-plugin, beside
// this one (it carries the allocation counter of its "realtime" check, which interposes malloc: this program
// must not). Replaces this process; returns only if that program cannot be run.
int run_checker(int argc, char **argv) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const std::string checker = ((ec ? fs::path(argv[0]).parent_path() : self.parent_path()) / "attitude-check-plugin").string();
  std::vector<char *> args;
  args.push_back(const_cast<char *>("attitude check-plugin"));
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  std::fflush(stdout);
  ::execv(checker.c_str(), args.data());
  std::fprintf(stderr, "error: cannot run the plugin checker %s: %s\n", checker.c_str(), std::strerror(errno));
  return kBadUsage;
}

int main(int argc, char **argv) {
  if (argc >= 2 && std::strcmp(argv[1], "check-plugin") == 0) return run_checker(argc, argv);
  CLI::App app{"attitude: run attitude-estimation filter plugins on recordings and score them"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "attitude 0.1.0 (plugin interface version " + std::to_string(ATT_INTERFACE_VERSION) + ")");

  std::vector<std::string> plugin_paths, merge_dirs;
  RunOptions opt;
  bool quiet = false;
  std::string graph, filter_id, shard, merge_out, merge_graph;

  CLI::App *run = app.add_subcommand("run", "run an experiment graph (YAML) and print its tables");
  run->add_option("graph", graph, "the graph file")->required();
  run->add_option("-o,--output-dir", opt.output_dir, "where result files go (default: results/<experiment>)");
  run->add_option("-j,--threads", opt.threads, "worker threads (default: all cores)");
  run->add_option("--block", opt.block, "samples per batch call into a plugin")->check(CLI::Range(1, 1 << 24));
  run->add_option("-p,--plugin-path", plugin_paths, "extra folder to search for plugins (repeatable)");
  run->add_flag("-q,--quiet", quiet, "no notices or progress on stderr");
  run->add_flag("--isolate", opt.isolate, "run each job in a child process: a plugin that crashes or hangs fails only its job");
  run->add_option("--job-timeout", opt.job_timeout_s, "seconds after which a job fails (with --isolate its process is killed)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--max-jobs", opt.max_jobs,
                  "refuse a graph making more jobs than this (default " + std::to_string(kDefaultMaxJobs) +
                      "; counted over all shards)")
      ->check(CLI::PositiveNumber);
  run->add_flag("--resume", opt.resume, "keep the finished jobs of the output folder's run.json (after an interruption)");
  run->add_option("--shard", shard, "run only the K-th of N disjoint slices of the jobs (K/N, 0 <= K < N); "
                                    "results go to <output>/shard-K-of-N unless -o is given; combine with `attitude merge`");

  CLI::App *merge = app.add_subcommand("merge", "combine the result folders of the shards of one run into its tables");
  merge->add_option("dirs", merge_dirs, "the shard result folders (each holds a run.json)")->required();
  merge->add_option("-o,--output-dir", merge_out, "where the merged results go (default: results/<experiment>)");
  merge->add_option("-g,--graph", merge_graph, "the graph file, if it moved since the shards ran");

  std::string report_dir, report_out;
  CLI::App *report = app.add_subcommand("report", "write a results folder's tables and plots as one self-contained HTML file");
  report->add_option("dir", report_dir, "the results folder (holds run.json)")->required();
  report->add_option("-o,--output", report_out, "the HTML file (default: <dir>/report.html)");

  CLI::App *plugins = app.add_subcommand("plugins", "list the filters of every plugin found");
  plugins->add_option("-p,--plugin-path", plugin_paths, "extra folder to search for plugins (repeatable)");
  bool json = false;
  plugins->add_flag("--json", json, "print JSON (format attitude-plugins/1, docs/cli-json.md) instead of a table");

  CLI::App *describe = app.add_subcommand("describe", "show a filter's parameters (type, unit, range, default)");
  describe->add_option("filter", filter_id, "filter id, e.g. madgwick")->required();
  describe->add_option("-p,--plugin-path", plugin_paths, "extra folder to search for plugins (repeatable)");
  describe->add_flag("--json", json, "print JSON (format attitude-filter/1, docs/cli-json.md) instead of a table");

  // Listed for --help; `attitude check-plugin ...` runs the checker's program (see run_checker).
  app.add_subcommand("check-plugin", "run the conformance checks on plugin files (exit 0: all pass; "
                                     "`attitude check-plugin --help` for its options)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadUsage;
  }
  if (*run && !shard.empty() && !parse_shard(shard, opt)) {
    std::fprintf(stderr, "error: --shard %s: expected K/N with 0 <= K < N\n", shard.c_str());
    return kBadUsage;
  }
  try {
    if (*run) return cmd_run(graph, plugin_paths, opt, quiet);
    if (*merge) return cmd_merge(merge_dirs, merge_out, merge_graph);
    if (*report) return cmd_report(report_dir, report_out);
    if (*plugins) return cmd_plugins(plugin_paths, json);
    if (*describe) return cmd_describe(filter_id, plugin_paths, json);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kRunFailed;
  }
  return kBadUsage;
}
