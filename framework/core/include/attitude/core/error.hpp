// Errors of the framework: one exception type whose message already names where the problem is
// ("file:line:col: ..." or "file: variable 'x': ..."). Nothing here crosses the plugin ABI.
#pragma once

#include <stdexcept>
#include <string>

namespace attitude {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string &message) : std::runtime_error(message) {}
};

}  // namespace attitude
