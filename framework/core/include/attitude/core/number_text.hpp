// Numbers as text: the one formatter and the one parser of the framework and the host programs.
#pragma once

#include <string>

namespace attitude {

// `v` as printf's "%.<digits>g": 17 digits (the default) read back to the same double; fewer digits are
// for messages and tables ("%.10g" of 0.1 is "0.1"). Non-finite values are "nan", "inf" and "-inf".
std::string format_number(double v, int digits = 17);

enum class NonFinite { rejected, accepted };

// The whole of `s` as a number (strtod's syntax: "1", "-2.5e-3", "0x1p-2"; leading white space is skipped,
// trailing characters are not allowed). False, with `v` unspecified, for an empty string, trailing characters, or
// (unless `non_finite` is accepted) "nan", "inf" and a value too large for a double.
bool parse_number(const std::string &s, double &v, NonFinite non_finite = NonFinite::rejected);

}  // namespace attitude
