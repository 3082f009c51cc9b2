#pragma once
// The DEM solver: particles, materials, walls, neighbour lists with contact history, the force
// loop and the velocity-Verlet integrator. One object is the user's face (DESIGN.md §7, Chrono).
//
// A step, by named stage (timed in `timers`):
//   Integrate   first half kick + drift, walls moved, largest displacement tracked
//   Neighbor    rebuild (and periodic Morton re-sort) when some particle or wall moved > skin/2,
//               history records carried over by particle ids (simulation_rebuild.cpp)
//   Pair        particle–particle contacts over the half list, per-thread force buffers reduced
//               in a fixed order (deterministic for a given thread count) (simulation_forces.cpp)
//   Wall        particle–wall contacts (simulation_forces.cpp)
//   External    registered force providers (bonds, the tool mesh, ...)
//   Kick        second half kick
// Each contact's history is one record of a flat store (dem/history.hpp) whose layout holds the
// slots of the terms that can act here; capture / restore and the saved contacts are in
// simulation_state.cpp.
#include <array>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "dem/contact_geometry.hpp"
#include "dem/history.hpp"
#include "dem/material.hpp"
#include "dem/neighbor.hpp"
#include "dem/particles.hpp"
#include "dem/periodic.hpp"
#include "dem/timestep.hpp"
#include "dem/walls.hpp"

namespace dem {

struct SimulationParams {
  double dt = 1e-5;                       // s
  Vec3 gravity = Vec3(0, 0, -9.81);       // m/s^2
  double skin = 0;                        // m; 0 = 0.2 x the largest diameter
  int sort_every_rebuilds = 10;           // Morton re-sort every this many rebuilds (0 = never)
  int threads = 1;
  std::size_t parallel_min_particles = 8000;   // smaller systems run on one thread (barrier cost)
  double time_step_fraction = 0.3;        // dt must not exceed this fraction of the stable step
  bool force_time_step = false;           // accept a dt beyond the fraction (prints a warning)
  double max_impact_velocity = 2.0;       // m/s, sets the overlap used for the Hertz step limit
  std::string dt_set_by = "given";        // what chose dt (dem::choose_time_step), for reports
  PeriodicBox periodic;                   // periodic axes and their bounds (dem/periodic.hpp)
};

enum class Stage { Integrate, Neighbor, Pair, Wall, External, Kick, Count };
const char* stage_name(Stage s);

struct StageTimers {
  std::array<double, static_cast<int>(Stage::Count)> seconds{};
  double total() const;
};

// Contacts with one wall: the particles within reach at the last build, with their history
// records (the simulation's wall layout).
struct WallContactList {
  std::vector<Index> particle;
  HistoryStore history;
};

class Simulation {
 public:
  ParticleStore particles;
  MaterialTable materials;
  std::vector<Wall> walls;
  SimulationParams params;
  double time = 0;
  long long step_count = 0;
  StageTimers timers;
  long long rebuilds = 0;

  // Checks the set-up (materials, interactions, time step) and builds the lists. Throws
  // std::invalid_argument with a clear message on any inconsistency.
  void initialize();
  bool initialized() const { return initialized_; }
  void step();
  void run(long long steps, const std::function<void(const Simulation&)>& every_step = {});

  const TimeStepReport& time_step_report() const { return ts_report_; }
  // Which material pairs can carry bonds; set by the bond model (dem/bonds.hpp). Without one, no
  // bond can act and no bond limit enters the stable step.
  void set_bond_scope(BondScope s) { bond_scope_ = std::move(s); }
  const BondScope& bond_scope() const { return bond_scope_; }
  // The time-step report of the present particles, walls and bond scope at the given dt.
  TimeStepReport time_step_report_at(double dt) const;
  // Recomputes the report (after bonds formed or were loaded) and refuses an unsafe dt as
  // initialize() does; a no-op before initialize().
  void recheck_time_step();
  double skin() const { return skin_; }
  double adhesion_margin() const { return margin_; }

  // Force providers run in the External stage, after pair and wall forces, before the kick.
  using ForceProvider = std::function<void(Simulation&)>;
  void add_force_provider(ForceProvider f) { providers_.push_back(std::move(f)); }
  // Called after each neighbour rebuild (old index -> new index map, or empty if no re-sort).
  using RebuildListener = std::function<void(Simulation&, const std::vector<Index>& new_of_old)>;
  void add_rebuild_listener(RebuildListener f) { listeners_.push_back(std::move(f)); }
  // Particles moved, added or removed by the caller: forces a full rebuild next step; contact
  // history follows the particles by id.
  void invalidate_lists() { dirty_ = true; }

  // Diagnostics
  double kinetic_energy() const;       // translational + rotational, J
  double max_speed() const;
  std::size_t contact_count() const;   // particle–particle contacts touching (last force pass)
  std::size_t wall_contact_count() const;
  std::size_t neighbor_pairs() const { return nl_.pairs(); }
  Vec3 wall_force(std::size_t w) const { return wall_force_.at(w); }   // force on the wall, N

  // Direct access for tests and checkpoints: per-pair history of the current half list (record k
  // belongs to neighbour-list entry k).
  const NeighborList& neighbor_list() const { return nl_; }
  const HistoryStore& pair_history() const { return pairs_; }
  // The history layouts (after initialize()): of the pairs, and of the wall and tool contacts
  // (the same slots without the warm starts). Built from the terms the material table's laws
  // switch on.
  const HistoryLayout& pair_layout() const { return pair_layout_; }
  const HistoryLayout& wall_layout() const { return wall_layout_; }
  // The contacts with history (particle ids) and their records, in the pair layout, sorted by
  // ids; restore_contacts() replaces the current history by them (by slot name: see HistoryMap;
  // throws std::invalid_argument naming a slot it refuses). Used by checkpoints.
  using SavedContacts = dem::SavedContacts;
  SavedContacts save_contacts() const;
  void restore_contacts(const SavedContacts& c);

  // Complete dynamic state for checkpoints (dem/checkpoint.hpp): restoring it into a simulation
  // set up from the same case continues bit for bit as the uninterrupted run would.
  struct State {
    double time = 0;
    long long step_count = 0, rebuilds = 0;
    ParticleStore particles;           // internal order, with the forces of the last step
    std::vector<Vec3> x_build;         // positions at the last neighbour build
    std::vector<Vec3> wall_point, wall_base, wall_shift;
    SavedContacts contacts;
    // Skin and adhesion margin to keep instead of deriving them from the particles present
    // (prepare() does, from the largest radius): a resumed run whose largest particle has left
    // keeps the lists of the uninterrupted one. 0 / < 0: derive (capture() leaves them so).
    double skin = 0, adhesion_margin = -1;
  };
  State capture() const;
  void restore(State s);   // materials, walls and params must already be set

  // Neighbour list built by all-pairs search instead of the grid (tests only).
  bool brute_force_neighbors = false;

 private:
  void prepare(bool strict_box = true);   // validation, time-step check, buffers
  void check_periodic(double rmax, bool strict_box) const;
  // Neighbour stage (simulation_rebuild.cpp): the new lists, then the pairs' and the walls'
  // history carried over (new_of_old: old build index -> new index, -1 gone; empty: unchanged).
  void rebuild(bool allow_sort);
  void build_pair_list();
  void rebuild_wall_lists(const std::vector<Index>& new_of_old);
  void compute_forces();
  // Contacts of particles [i0, i1) with their half-list partners / of entries [k0, k1) of wall
  // wi's list, added into F and T (a thread's buffers, or the particles' own arrays); the
  // reaction on the wall into acc. Return the number touching.
  std::size_t pair_range(std::size_t i0, std::size_t i1, Vec3* F, Vec3* T);
  std::size_t wall_range(std::size_t wi, std::size_t k0, std::size_t k1, Vec3* F, Vec3* T, Vec3& acc);
  void move_walls();

  int nt() const { return particles.size() >= params.parallel_min_particles ? params.threads : 1; }
  bool initialized_ = false, dirty_ = true;
  double skin_ = 0, margin_ = 0;
  TimeStepReport ts_report_;
  BondScope bond_scope_ = no_bonds();
  void check_time_step();
  NeighborList nl_;
  CellGrid grid_;
  HistoryLayout pair_layout_, wall_layout_;
  HistoryStore pairs_;                    // one record per neighbour-list entry
  std::vector<unsigned char> touching_;   // per entry: touching at the last force pass (or carried)
  std::vector<WallContactList> wall_lists_;
  std::vector<Vec3> wall_force_;
  std::vector<Vec3> x_build_;
  std::vector<Id> id_build_;      // particle ids at the last build (detects caller changes)
  std::vector<Vec3> wall_shift_;   // wall displacement since the last build
  std::vector<std::vector<Vec3>> fbuf_, tbuf_;   // per-thread force and torque buffers
  std::size_t contacts_ = 0, wall_contacts_ = 0;
  std::vector<ForceProvider> providers_;
  std::vector<RebuildListener> listeners_;
};

}  // namespace dem
