// Fuzz target: a graph through to its jobs. parse_graph_text (with ${NAME} substitution and its 1 MiB
// budget) and resolve_graph against the plugins this build made, as fuzz_graph does, then the expansion the
// runner does before it reads anything: param_set_count and job_count (saturating, never wrapping), and
// param_sets with the run's default limit, which must either build exactly param_set_count sets, each with
// one value per parameter and a label, or refuse with a GraphError. The substituted strings must stay
// within the budget (kMaxExpandedBytes).
// Seeds: corpus/graph_expand/ (sweeps of each form, variables, an expansion bomb, a 10^10 sweep).
#include "fuzz_support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/sweep.hpp>
#include <attitude/hosting/plugin_registry.hpp>

#include <cstdint>
#include <cstdlib>

namespace {

struct Fixture {
  attitude::PluginRegistry registry;
  std::string dir;
  Fixture() {
    registry.scan({ATTITUDE_FUZZ_PLUGIN_DIR});
    if (registry.filters().empty()) std::abort();  // the harness needs the built plugins
    dir = attitude_fuzz::temp_dir().path();
    attitude_fuzz::write_file(dir + "/vars.yaml", "experiment: base\nvars: {A: \"${GRAPH_DIR}/a\", B: \"${A}${A}\"}\n");
  }
};

// The limit of the fuzzed expansion: well below the run's, so that an input stays fast.
constexpr std::size_t kMaxSets = 20000;

void expand(const attitude::Graph &g) {
  // Everything substituted shares one budget.
  std::size_t texts = g.description.size();
  for (const auto &[k, v] : g.vars)
    if (k != "GRAPH_DIR" && k != "ATTITUDE_CACHE") texts += v.size();
  if (texts > attitude::kMaxExpandedBytes + 2 * g.text.size()) std::abort();
  for (std::size_t r : {std::size_t(0), std::size_t(1), std::size_t(126), SIZE_MAX}) {
    const std::size_t jobs = attitude::job_count(g, r);
    if (r == 0 && jobs != 0) std::abort();
    if (r == 1 && !g.filters.empty() && jobs < g.filters.size()) std::abort();  // at least one set per filter
  }
  for (const auto &f : g.filters) {
    const std::size_t n = attitude::param_set_count(f);
    try {
      const auto sets = attitude::param_sets(f, kMaxSets);
      if (sets.size() != n) std::abort();
      for (const auto &s : sets) {
        if (s.values.size() != f.params.size()) std::abort();
        if (attitude::param_set_label(f, s).empty()) std::abort();
      }
    } catch (const attitude::GraphError &) {
      if (n <= kMaxSets) std::abort();  // refused only above the limit
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, std::size_t size) {
  static Fixture fx;
  try {
    attitude::Graph g = attitude::parse_graph_text(attitude_fuzz::as_string(data, size), "fuzz.yaml", fx.dir);
    attitude::resolve_graph(g, fx.registry);
    expand(g);
  } catch (const attitude::GraphError &) {
  } catch (const attitude::Error &) {
  }
  return 0;
}
