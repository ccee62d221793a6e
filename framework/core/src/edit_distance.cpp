#include <attitude/core/edit_distance.hpp>

#include <algorithm>
#include <utility>

namespace attitude {

std::size_t edit_distance(const std::string &a, const std::string &b) {
  // One row of the dynamic programme: d[j] is the distance from a[0, i) to b[0, j).
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return d[b.size()];
}

std::string closest_name(const std::string &s, const std::vector<std::string> &names, std::size_t max_distance) {
  std::string best;
  std::size_t best_d = max_distance;
  for (const auto &n : names) {
    const std::size_t d = edit_distance(s, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  return best;
}

std::vector<std::string> similar_names(const std::string &s, const std::vector<std::string> &names) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto &n : names) {
    const std::size_t d = edit_distance(s, n);
    if (d <= 3 || n.find(s) != std::string::npos) scored.emplace_back(d, n);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (auto &sc : scored) out.push_back(std::move(sc.second));
  return out;
}

}  // namespace attitude
