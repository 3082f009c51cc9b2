#pragma once
// Bonded particles (Bonding V2, dem/terms/bond_v2.hpp): the bond list of a Simulation, formed once
// between every pair whose contact spheres overlap, advanced every step in the External stage,
// broken by the strength criterion, carried across neighbour re-sorts and saved in checkpoints.
//
// Formation rule: a bond joins particles i, j (any materials whose interaction has bond.enabled)
// when |x_i - x_j| <= (r_i + r_j) x contact_radius_factor of that interaction. Found with a cell
// grid (O(N)), so it serves soil bins of 10^5-10^6 particles.
// Per-bond spread: bonds sorted by (lower id, higher id); for each, in that order, two numbers u1,
// u2 in [0, 1) are drawn from std::mt19937_64(seed) (53-bit mantissa, platform independent): the
// stiffness factor 1 + s_k (2 u1 - 1) multiplies S_n and S_t, the strength factor
// 1 + s_s (2 u2 - 1) multiplies sigma_max and tau_max (s_k, s_s the interaction's spreads).
// Parallel force loop: each bond's force and torques are computed independently (OpenMP over
// bonds), then every particle sums its bonds' contributions in bond order (OpenMP over
// particles): the result is the same bit for bit for any thread count.
// Particles removed from the store: their bonds are dropped (state Orphaned, counted neither as
// broken nor as active).
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dem/simulation.hpp"
#include "dem/terms/bond_v2.hpp"

namespace dem {

enum class BondStatus : unsigned char { Active = 0, Broken = 1, Orphaned = 2 };

struct Bond {
  Id a = 0, b = 0;              // particle ids, a < b; forces stored act on a ("i")
  Index ia = 0, ib = 0;         // current indices in the particle store
  terms::BondCoeffs coeffs;     // R_b and the per-bond stiffness and strength
  terms::BondState state;       // axis, Fn, Ft, Mn, Mt
  double sigma = 0, tau = 0;    // stresses at the last update (at break: the breaking values), Pa
  BondStatus status = BondStatus::Active;
  double broken_time = -1;      // s, when it broke
  bool separated = false;       // broke by separation (beyond the contact radii), not by stress
};

// Stress ratios of one bond (tests, pictures).
struct BondStress {
  Id a, b;
  double sigma, tau;            // Pa
  double sigma_ratio, tau_ratio;   // sigma / sigma_max, tau / tau_max
  BondStatus status;
};

class BondModel {
 public:
  // Registers a force provider and a rebuild listener on sim; sim must outlive the model and the
  // model must not be moved after construction (the callbacks refer to it).
  BondModel(Simulation& sim, std::uint64_t seed);
  BondModel(const BondModel&) = delete;
  BondModel& operator=(const BondModel&) = delete;

  // Forms the bonds (once: a second call, or a call after deserialize of a formed state, forms
  // nothing and returns 0). Returns the number formed.
  std::size_t form_bonds();
  // Forms automatically at the first step whose time >= t (s); t < 0: never (the default).
  void set_formation_time(double t) { formation_time_ = t; }
  // Whether bonds between materials a and b exist or can form (the simulation's bond scope).
  bool can_bond(int a, int b) const;
  double formation_time() const { return formation_time_; }
  bool is_formed() const { return formed_flag_; }

  std::size_t formed() const { return formed_; }
  std::size_t broken() const { return broken_; }
  // Of broken(): those that broke by separation (BondParams::break_on_separation).
  std::size_t broken_by_separation() const { return broken_sep_; }
  std::size_t active() const { return active_; }
  // Broken bonds by soil layer (particles.layer): element k counts the broken bonds whose lower
  // layer index is k (a bond with one unlayered particle, layer -1, counts in the other's layer;
  // bonds between two unlayered particles are not in it). Sized to the largest layer seen + 1.
  const std::vector<std::size_t>& broken_by_layer() const { return broken_by_layer_; }
  // The same by the layer pair (min layer, max layer), -1 included: cross-layer bonds separate.
  const std::map<std::pair<int, int>, std::size_t>& broken_by_layer_pair() const { return broken_by_pair_; }
  // Mean active bonds per particle, 2 active / N.
  double bonds_per_particle() const;
  // Active bonds of each particle, by current particle index.
  std::vector<int> bonds_of_particle() const;
  // Fraction of each particle's bonds that broke (0 with no bonds), by current particle index.
  std::vector<double> damage() const;

  const std::vector<Bond>& bonds() const { return bonds_; }
  std::vector<BondStress> stresses() const;

  // Whole bond state for dem/checkpoint.hpp's extra section. deserialize validates (format,
  // version, sizes, finite values, particle ids present) and throws std::runtime_error.
  std::string serialize() const;
  void deserialize(const std::string& data);

  // The force provider (public for tests that drive the kinematics themselves): advances every
  // active bond by one step of sim.params.dt and adds the forces to particles.f / particles.t.
  void add_forces();

 private:
  void on_rebuild(const std::vector<Index>& new_of_old);
  void resolve_by_id();      // recompute indices from ids; orphan bonds whose particles vanished
  void build_adjacency();
  void recount();            // active_ from statuses
  void count_break(const Bond& b);

  Simulation& sim_;
  std::uint64_t seed_;
  double formation_time_ = -1;
  bool formed_flag_ = false;
  std::vector<Bond> bonds_;
  std::size_t formed_ = 0, broken_ = 0, active_ = 0, broken_sep_ = 0;
  std::vector<std::size_t> broken_by_layer_;
  std::map<std::pair<int, int>, std::size_t> broken_by_pair_;
  // per-bond contributions of the last update, and particle -> (bond, side) adjacency
  std::vector<Vec3> bf_, bta_, btb_;
  std::vector<std::uint32_t> adj_start_;
  std::vector<std::uint32_t> adj_;   // bond index * 2 + side (0 = a, 1 = b)
  std::vector<unsigned char> just_;  // bonds broken in the current update
};

}  // namespace dem
