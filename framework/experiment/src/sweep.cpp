#include <attitude/experiment/sweep.hpp>

#include <limits>

namespace attitude {

std::size_t saturating_mul(std::size_t a, std::size_t b) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  if (a != 0 && b > kMax / a) return kMax;
  return a * b;
}

std::size_t param_set_count(const FilterSpec &f) {
  std::size_t n = 1;
  for (const auto &p : f.params) n = saturating_mul(n, p.alternatives.size());
  return n;
}

std::vector<ParamSet> param_sets(const FilterSpec &f, std::size_t max_sets) {
  const std::size_t n = param_set_count(f);
  if (n > max_sets)
    throw GraphError(
        {f.pos.str() + ": filter '" + f.name +
         "': " + (n == std::numeric_limits<std::size_t>::max() ? std::string("more than 2^64") : std::to_string(n)) +
         " parameter sets, more than the limit of " + std::to_string(max_sets)});
  std::vector<ParamSet> sets(1);
  for (const auto &p : f.params) {
    std::vector<ParamSet> next;
    next.reserve(sets.size() * p.alternatives.size());
    for (const auto &s : sets)
      for (std::size_t a = 0; a < p.alternatives.size(); ++a) {
        ParamSet ps = s;
        ps.values.emplace_back(p.desc, p.alternatives[a]);
        if (p.alternatives.size() > 1) ps.swept.emplace_back(p.key, p.labels[a]);
        next.push_back(std::move(ps));
      }
    sets = std::move(next);
  }
  return sets;
}

std::string param_set_label(const FilterSpec &f, const ParamSet &s) {
  if (s.swept.empty()) return f.name;
  std::string l = f.name + "[";
  for (std::size_t i = 0; i < s.swept.size(); ++i) l += (i ? "," : "") + s.swept[i].first + "=" + s.swept[i].second;
  return l + "]";
}

std::size_t job_count(const Graph &g, std::size_t recordings) {
  std::size_t n = 0;
  for (const auto &f : g.filters) {
    const std::size_t k = saturating_mul(param_set_count(f), recordings);
    n = k > std::numeric_limits<std::size_t>::max() - n ? std::numeric_limits<std::size_t>::max() : n + k;
  }
  return n;
}

}  // namespace attitude
