#pragma once
// The one shape of validation (STYLE.md point 3, issue 25): a check returns every problem it
// found, each naming the field to blame and the rule it breaks; empty means valid. The field
// is a JSON pointer into the caller's input for what came from a file or a request
// ("/rooms/2/area_m2"), and the option's name for an options struct ("step_s"), which is how
// the struct's own header and the command line call it.
// Thread-safety: plain values and free functions.

#include <string>
#include <vector>

#include "core/common/status.h"

namespace heatmpc {

struct FieldProblem {
  std::string path;     // the field: a JSON pointer or an option's name
  std::string message;  // the rule it breaks: "must be in (0, 900]"
};
using FieldProblems = std::vector<FieldProblem>;

// "path: message; path: message" (empty for none): for logs and command lines.
std::string JoinProblems(const FieldProblems& problems);

// Ok for none; else InvalidArgument "context: path: message[; ...]" with the first
// problem's field attached (Status::field), so an API error names it too.
Status ProblemsStatus(const std::string& context, const FieldProblems& problems);

}  // namespace heatmpc
