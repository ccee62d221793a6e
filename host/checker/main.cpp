// attitude-check-plugin: the conformance checker for plugin authors (attitude/checker/plugin_check.hpp), the
// program `attitude check-plugin` runs.
//
//   attitude-check-plugin FILE... [--timeout S] [--filter ID]... [--check NAME]...
//
// Exit status: 0 every check passed (or was skipped); 1 a check failed; 2 bad usage.
#include <attitude/checker/plugin_check.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char **argv) {
  using namespace attitude;
  CLI::App app{"attitude check-plugin: run the conformance checks on plugin files (exit 0: all pass)"};
  std::vector<std::string> files;
  PluginCheckOptions opt;
  app.add_option("file", files, "plugin file(s) (.so)")->required();
  app.add_option("--timeout", opt.timeout_s, "seconds per check before its process is killed (default 10)");
  app.add_option("--filter", opt.filters, "check only this filter id (repeatable)");
  app.add_option("--check", opt.checks, "run only this check (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    return check_plugin_command(files, opt);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
