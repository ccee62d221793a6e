// The registry of input and sink kinds: one line per kind. A kind is a file of its own (src/inputs/,
// src/sinks/) that defines the function registered here.
#include "kind_registry.hpp"

namespace attitude {

InputKind broad_input_kind();  // inputs/broad.cpp
InputKind tyrex_input_kind();  // inputs/tyrex.cpp

const std::vector<InputKind> &input_kinds() {
  static const std::vector<InputKind> kinds = {broad_input_kind(), tyrex_input_kind()};
  return kinds;
}

const InputKind *find_input_kind(const std::string &type) {
  for (const auto &k : input_kinds())
    if (k.type == type) return &k;
  return nullptr;
}

std::vector<std::string> input_kind_names() {
  std::vector<std::string> v;
  for (const auto &k : input_kinds()) v.push_back(k.type);
  return v;
}

}  // namespace attitude
