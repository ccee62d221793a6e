// Parameter values as text: the one codec behind the graph files (YAML), the C host API
// (atth_filter_set_text) and the command line (`attitude describe`).
//
// Accepted text, for a parameter of descriptor d:
//   real (f64), integer (i64)  a number in strtod's syntax ("0.12", "-3", "1e-3"), finite; an integer
//                              parameter needs a whole number;
//   bool                       true, false, yes, no, on, off, 1, 0 (any case);
//   enum                       one of its labels, exactly as the plugin spells it;
// and every value lies in [d.min_value, d.max_value]. The messages say what was given and what is accepted.
#pragma once

#include <attitude/plugin.h>

#include <string>
#include <vector>

namespace attitude {

// One value of `d` written as `text` (no surrounding white space): "" with `v` set, else why not, e.g.
// "'fast': expected a finite number" or "12 is outside [0, 10] rad/s".
std::string param_value_from_text(const att_param_desc &d, const std::string &text, double &v);

// All d.count values of `d` from one line: "0.5", "[1, 2, 3]" or "1, 2, 3" (items trimmed). "" with `v`
// set, else why not (the first bad item, or the number of values).
std::string param_values_from_text(const att_param_desc &d, const std::string &text, std::vector<double> &v);

// Why value `v` cannot be given to `d` ("value is not finite", "2.5 is not an integer", "0.5 is not an
// integer (bool)", "2 is outside [0, 1]"), or "" when it can. Values are shown with 12 significant digits,
// or 17 when 12 do not read back as the value.
std::string param_value_problem(const att_param_desc &d, double v);

// One value as text: its label (enum; "?" for an index without one), true or false (bool), or the number
// with 10 significant digits.
std::string param_value_text(const att_param_desc &d, double v);

// Values as text: one value alone, several as "[a,b,c]".
std::string param_values_text(const att_param_desc &d, const std::vector<double> &v);

// The accepted words of a boolean, for messages and help: "true, false, yes, no, on, off, 1 or 0".
const char *bool_words();

}  // namespace attitude
