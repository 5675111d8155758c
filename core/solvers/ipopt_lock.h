#pragma once
// Two Ipopt solves running at once in one process crash inside MUMPS (docs/solvers.md, "never
// two Ipopt solves at once"). Every use of Ipopt (and of Bonmin, which calls it) holds this
// one process-wide lock for the whole solve.

#include <mutex>

namespace heatmpc {

std::mutex& IpoptProcessMutex();

}  // namespace heatmpc
