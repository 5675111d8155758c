#pragma once
// Bonmin B-BB set up as both references use it (docs/solvers.md: B-BB is one of the two
// algorithms that returned the global optimum; the others can report a worse point as
// optimal; print levels zero so a test's output stays readable).

#include <BonBonminSetup.hpp>

namespace heatmpc {

// B-BB, quiet, tight Ipopt tolerance, the given time limit (s) and gaps: absolute
// allowable_gap and relative 1e-9, well below the comparisons the tests make.
void ConfigureReferenceBonminBb(Bonmin::BonminSetup* bonmin, double time_limit_s,
                                double allowable_gap);

}  // namespace heatmpc
