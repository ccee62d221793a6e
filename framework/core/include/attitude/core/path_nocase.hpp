// Resolving a relative path under a root folder with each component matched case-insensitively (ASCII),
// for datasets recorded on case-insensitive file systems: the smartphone benchmark's code asks for
// "Jakob_iPhone4S_NoDist_BackPocket" where the folder is spelled "..._Backpocket".
#pragma once

#include <optional>
#include <string>

namespace attitude {

// root / relative, where every component of `relative` ('/'-separated; "." and empty components are
// skipped, ".." is refused) names an existing entry: the entry of exactly that name if there is one,
// else the only entry equal to it ignoring ASCII case. std::nullopt if some component has no match.
// Throws Error if a component matches several entries that differ only in case (and none exactly), if
// `relative` is absolute or contains "..", or if a folder on the way cannot be listed.
std::optional<std::string> find_path_nocase(const std::string &root, const std::string &relative);

// The same, but a missing component is an Error "<root>/<relative>: not found (no entry '<component>' in
// <folder>, in any letter case)".
std::string resolve_path_nocase(const std::string &root, const std::string &relative);

// ASCII case-insensitive equality.
bool iequals(const std::string &a, const std::string &b);

}  // namespace attitude
