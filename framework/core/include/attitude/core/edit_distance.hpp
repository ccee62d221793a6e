// The edit distance behind every "did you mean" hint (unknown keys, filter ids, parameter names).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace attitude {

// Levenshtein distance: the fewest single-character insertions, deletions and substitutions that turn
// `a` into `b`.
std::size_t edit_distance(const std::string &a, const std::string &b);

// The first of `names` at the smallest edit distance from `s` below `max_distance`, or "" when none is.
std::string closest_name(const std::string &s, const std::vector<std::string> &names, std::size_t max_distance);

// The names worth suggesting for a misspelled `s`: those within 3 edits of it or containing it, the
// closest first (ties in alphabetical order).
std::vector<std::string> similar_names(const std::string &s, const std::vector<std::string> &names);

}  // namespace attitude
