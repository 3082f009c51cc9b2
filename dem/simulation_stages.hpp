#pragma once
// Shared by the files of dem::Simulation (simulation.cpp and the stage files
// simulation_rebuild.cpp, simulation_forces.cpp, simulation_state.cpp); not part of its interface.
#include <chrono>
#include <stdexcept>
#include <string>

#include "dem/simulation.hpp"

namespace dem::detail {

using Clock = std::chrono::steady_clock;

// Adds the time of its scope to one stage's timer.
struct StageTimer {
  StageTimers& t;
  Stage s;
  Clock::time_point t0 = Clock::now();
  ~StageTimer() { t.seconds[static_cast<int>(s)] += std::chrono::duration<double>(Clock::now() - t0).count(); }
};

[[noreturn]] inline void fail(const std::string& m) { throw std::invalid_argument(m); }

}  // namespace dem::detail
