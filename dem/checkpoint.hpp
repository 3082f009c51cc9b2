#pragma once
// Versioned binary state files with a checksum: settled soil bins, resumable runs, benchmarks.
// Layout: magic "TRENCHST", u32 format version, u64 payload length, payload, u64 FNV-1a checksum
// of the payload. The payload holds a caller-chosen kind string, the material names (checked on
// load against the case), the simulation state (dem::Simulation::State) and an opaque extra
// section for the caller (bonds, tool pose, ...). Files of another version or with a bad
// checksum are refused with a clear error.
#include <string>
#include <vector>

#include "dem/simulation.hpp"

namespace dem {

// 2: contacts carry the JKR warm start (jkr_s). 3: the periodic box (before the extra section) and
// a section after the extra section with the skin and adhesion margin in use (restored instead of
// re-derived: see Simulation::State). 4: the contacts' history by slot name (the records' layout:
// each slot's name, type and offset, then the records; dem/history.hpp), placed by name into the
// reading case's layout: a slot its terms lack is dropped, a slot it has and the file lacks starts
// at zero, a slot no term of the build declares (or of another type) is refused naming the slot.
// Versions 1 to 3 are still read: their fixed fields (shear, roll, flags and, from 2, jkr_s) are
// the slots of those names; 1 and 2 have no periodic axes, their skin and margin are derived from
// the particles.
constexpr unsigned kCheckpointVersion = 4;

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void write_checkpoint(const std::string& path, const std::string& kind, const Simulation& sim,
                      const std::string& extra = {});
// Restores into `sim` (already set up from the same case: materials, walls, params).
// Returns the extra section.
std::string read_checkpoint(const std::string& path, const std::string& kind, Simulation& sim);

}  // namespace dem
