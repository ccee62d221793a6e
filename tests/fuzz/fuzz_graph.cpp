// Fuzz target: the YAML experiment graph (parse_graph_text + resolve_graph, framework/experiment/src/graph.cpp), resolved
// against a registry of the plugins this build made, so plugin ids and parameter values (types, counts,
// ranges, enums, sweeps) are checked too. The graph's folder is a per-process temporary folder holding fixed
// files for `base:`: common.yaml (configs/paper/common.yaml), benchmark.yaml (configs/tyrex/benchmark.yaml)
// and loop.yaml (a graph whose base is itself: the depth limit).
// Seeds: corpus/graph/ (the project's configs/ and graphs of docs/graph.md's forms).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/text_reader.hpp>

namespace {

struct Fixture {
  attitude::PluginRegistry registry;
  std::string dir;
  Fixture() {
    registry.scan({ATTITUDE_FUZZ_PLUGIN_DIR});
    if (registry.filters().empty()) std::abort();  // the harness needs the built plugins
    dir = attitude_fuzz::temp_dir().path();
    const std::string configs = std::string(ATTITUDE_FUZZ_SOURCE_DIR) + "/../../configs/";
    attitude_fuzz::write_file(dir + "/common.yaml", attitude::read_file(configs + "paper/common.yaml"));
    attitude_fuzz::write_file(dir + "/benchmark.yaml", attitude::read_file(configs + "tyrex/benchmark.yaml"));
    attitude_fuzz::write_file(dir + "/loop.yaml", "base: loop.yaml\nexperiment: loop\n");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static Fixture fx;
  try {
    attitude::Graph g = attitude::parse_graph_text(attitude_fuzz::as_string(data, size), "fuzz.yaml", fx.dir);
    attitude::resolve_graph(g, fx.registry);
  } catch (const attitude::GraphError &) {
  } catch (const attitude::Error &) {
  }
  return 0;
}
