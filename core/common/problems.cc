#include "core/common/problems.h"

namespace heatmpc {

std::string JoinProblems(const FieldProblems& problems) {
  std::string joined;
  for (const FieldProblem& p : problems) {
    if (!joined.empty()) joined += "; ";
    joined += p.path.empty() ? p.message : p.path + ": " + p.message;
  }
  return joined;
}

Status ProblemsStatus(const std::string& context, const FieldProblems& problems) {
  if (problems.empty()) return Status::Ok();
  std::string message = JoinProblems(problems);
  if (!context.empty()) message = context + ": " + message;
  return InvalidArgument(std::move(message)).WithField(problems.front().path);
}

}  // namespace heatmpc
