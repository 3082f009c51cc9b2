#pragma once
// Particle–tool contact: the force provider that lets a rigid triangle mesh (the shovel) act on
// the particles of a dem::Simulation with the same composed contact law as a wall
// (dem::evaluate_contact, DESIGN.md §3), and sums the reaction on the tool.
//
// GEOMETRY. The mesh and its AABB tree live in the tool's own frame and are never rebuilt; the
// tool's pose (tool frame -> world) moves it. Particle centres are transformed into the tool
// frame for every query, contact points and normals back into the world.
//
// CANDIDATE LISTS and how they follow the moving tool. At every neighbour rebuild of the
// simulation (rebuild listener) and, in between, whenever the tool has moved by more than half
// the skin since the last candidate build, the candidate triangles of every particle near the
// tool are found again, here and now, in the tool frame. A tool-only move does NOT call
// sim.invalidate_lists(): that would rebuild the whole particle–particle list for a motion
// that concerns only the tool, and it would act only from the next step on, leaving the
// current step with stale candidates. Rebuilding only the tool candidates at once costs one
// pass over the particles (a transform and a box test each) plus tree queries for those near.
// Validity: between two candidate builds a particle's centre moves by at most skin/2 since the
// simulation's last rebuild (the simulation's own trigger), but our build may lie after that
// rebuild, so up to skin relative to our build; the tool moves at most skin/2 at any point
// within reach. Candidates are therefore queried with radius + adhesion margin + 1.5 x skin,
// which keeps every triangle within radius + margin in the list until the next build
// (MeshContactFinder's contract). "Moved" is bounded over the whole reach: translation of the
// tool-frame origin plus 2 sin(theta/2) x (largest distance of a reachable point from it).
//
// CONTACTS, each step. For each particle near the tool, MeshContactFinder::contacts gives one
// contact per touched face / edge / vertex (no double counting). The contacts are sorted by
// distance; if the nearest one is on the front side (the centre is outside the tool), every
// front-side contact acts and back-side ones are ignored (they are the far faces of a plate
// thinner than the particle, seen through the material). If the nearest one is on the back side
// the centre has tunnelled into the tool: only that contact acts, with its normal reversed
// (outwards), overlap r + distance and lever arm -distance, as a plane wall treats a centre
// behind it. Geometry as for a wall: n = world normal surface point -> centre, delta = r - d,
// R = r, m = m_i, li = d, lj = 0; relative velocity at the contact point p
//   v_rel = v_i + w_i x (p - x_i) - (v_tool + w_tool x (p - x_ref)),
// rolling from w_i - w_tool without its normal part, I_roll = I_i + m_i li^2.
//
// HISTORY (one record of the simulation's wall layout, dem/history.hpp: the slots of the terms
// that can act, without warm starts, as for a wall) is kept per (particle id, feature key),
// carried from step to step and across neighbour rebuilds and re-sorts (matched by particle id,
// so a re-sort only renumbers), and dropped when the contact ends. When a particle's contact
// moves from one feature to an adjacent one (face -> edge of the same flat region or over a
// convex edge, a new key appearing in the same step as an old key of that particle ends), the
// new contact inherits the nearest ending contact's history: friction stays continuous when a
// sphere slides across triangle boundaries. The Mindlin term turns the spring into the new
// tangent plane itself.
//
// REACTION. The tool receives minus what the particles receive: force F_tool = -sum f_i and
// moment about the reference point M_tool = -sum [(x_i - x_ref) x f_i + t_i] (t_i includes the
// rolling torque), so linear and angular momentum are conserved exactly. It is also split by
// term (normal elastic, normal damping, tangential; DESIGN.md §7.9) and by soil layer
// (particles.layer).
//
// THREADS. With sim.params.threads > 1 and enough particles near the tool, the near particles
// are split into contiguous chunks, one per thread; every particle is written by one thread
// only and the tool sums are reduced in chunk order: deterministic for a fixed thread count.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "tool/contact_finder.hpp"

namespace tool {

using Pose = Eigen::Isometry3d;   ///< tool frame -> world

/// Reaction on the tool, world frame; moments about the reference point.
struct ToolLoad {
  Vec3 force = Vec3::Zero();           ///< N, total force of the particles on the tool
  Vec3 moment = Vec3::Zero();          ///< N m, about the reference point
  // per term, force on the tool (they sum to `force`)
  Vec3 normal_elastic = Vec3::Zero();  ///< Hertz / JKR elastic normal part
  Vec3 normal_damping = Vec3::Zero();  ///< normal damping part
  Vec3 tangential = Vec3::Zero();      ///< Mindlin tangential part
  std::size_t contacts = 0;            ///< acting contacts
  std::size_t particles_touching = 0;  ///< particles with at least one acting contact
  std::size_t particles_near = 0;      ///< particles with candidate triangles
  std::size_t tunnelled = 0;           ///< particles whose centre was inside the tool
};

/// Part of the load from the particles of one soil layer.
struct LayerLoad {
  int layer = -1;                      ///< particles.layer (-1: none)
  Vec3 force = Vec3::Zero();           ///< N, on the tool
  Vec3 moment = Vec3::Zero();          ///< N m, about the reference point
  std::size_t contacts = 0;
};

/// One contact's carried state (tests and checkpoints): its history is record `record` of
/// ToolContact::history().
struct ToolContactState {
  dem::Id particle;
  FeatureKey feature;
  std::size_t record;
};

class ToolContact {
 public:
  /// `mesh` in the tool frame; `material` the tool's index in the simulation's material table.
  ToolContact(TriangleMesh mesh, int material);
  ToolContact(const ToolContact&) = delete;
  ToolContact& operator=(const ToolContact&) = delete;

  /// Registers the force provider and the rebuild listener. The object must outlive `sim`'s
  /// use of them (it is captured by reference). Checks that every particle material has an
  /// interaction with the tool material (throws std::invalid_argument otherwise, and when
  /// called a second time: one ToolContact serves one simulation).
  void attach(dem::Simulation& sim);
  bool attached() const { return attached_; }

  // --- motion (set by the caller, e.g. coupling::Coupler, before each step) ---
  void set_pose(const Pose& tool_to_world) { pose_ = tool_to_world; }
  const Pose& pose() const { return pose_; }
  /// Velocity field of the tool: v(p) = v_ref + omega x (p - x_ref), x_ref the reference point.
  void set_velocity(const Vec3& v_ref, const Vec3& omega) {
    v_ref_ = v_ref;
    omega_ = omega;
  }
  const Vec3& velocity() const { return v_ref_; }
  const Vec3& angular_velocity() const { return omega_; }
  /// Reference point for velocities and moments, in the TOOL frame (moves with the tool);
  /// default: the tool-frame origin. coupling::Coupler sets it to the shovel's centre of mass.
  void set_reference_point(const Vec3& p_tool) { ref_tool_ = p_tool; }
  const Vec3& reference_point() const { return ref_tool_; }
  Vec3 reference_point_world() const { return pose_ * ref_tool_; }

  // --- results of the last force evaluation ---
  const ToolLoad& load() const { return load_; }
  /// Sorted by layer.
  const std::vector<LayerLoad>& layer_loads() const { return layers_; }
  /// Candidate builds so far: total, and those triggered by the tool's own motion.
  long long candidate_builds() const { return builds_; }
  long long motion_builds() const { return motion_builds_; }
  /// Carried contact states after the last evaluation, ordered by near-particle entry.
  std::vector<ToolContactState> contact_states() const;
  /// Their history records (ToolContactState::record), by slot name through the layout.
  const dem::HistoryStore& history() const { return hist_rec_; }
  double last_build_seconds() const { return build_seconds_; }

  /// The provider's body: (re)builds candidates if due, then computes and adds the contact
  /// forces and torques to sim.particles.f / .t and fills load(). attach() registers it; tests
  /// may call it directly on an initialised simulation.
  void compute(dem::Simulation& sim);
  /// Rebuilds the candidate lists now (what the rebuild listener does).
  void build_candidates(const dem::Simulation& sim);

  const MeshContactFinder& finder() const { return finder_; }
  int material() const { return material_; }

  /// Fewest near particles for a threaded evaluation (default 1500; tests lower it so that small
  /// systems take the threaded path).
  void set_parallel_min_entries(std::size_t n) { parallel_min_entries_ = n; }

  /// Checkpoints: everything compute() carries from one step to the next (the candidate lists
  /// with the pose, reach and largest radius of their build, the contact history with its
  /// hand-over points, the last load and the build counters). Pose, velocity and reference point
  /// are the caller's (set before each step). restore_state() on an attached ToolContact of the
  /// same mesh, with the simulation restored to the state saved with it, continues bit for bit.
  std::string serialize_state() const;
  void restore_state(const std::string& s);   // throws std::runtime_error on a bad state

 private:
  struct Entry {
    dem::Index i;              // particle index at the build (remapped on re-sort)
    dem::Id id;
    std::uint32_t cand_begin, cand_end;   // into cand_
    std::uint32_t hist_begin, hist_end;   // into hist_
  };
  struct Hist {                // a carried contact; its record is hist_rec_[same index]
    FeatureKey key;
    Vec3 point = Vec3::Zero();   // contact point, tool frame, for history hand-over
  };
  struct Partial {            // per-chunk sums
    ToolLoad load;
    std::vector<LayerLoad> layers;
    std::vector<Hist> hist;
    dem::HistoryStore rec;               // the records of hist
    std::vector<std::uint32_t> count;    // contacts kept per entry of the chunk
  };

  bool tool_moved_beyond_half_skin(double skin) const;
  // The records in the simulation's wall layout (moved by slot name when it differs: after a
  // restore of a state saved under another layout, or before the simulation was set up).
  void use_layout(const dem::Simulation& sim);
  void evaluate_chunk(dem::Simulation& sim, std::size_t e0, std::size_t e1, Partial& out) const;

  MeshContactFinder finder_;
  int material_;
  Pose pose_ = Pose::Identity();
  Vec3 v_ref_ = Vec3::Zero(), omega_ = Vec3::Zero(), ref_tool_ = Vec3::Zero();
  double mesh_radius_ = 0;        // largest |vertex| in the tool frame
  Eigen::AlignedBox3d mesh_box_;  // tool frame

  bool built_ = false, attached_ = false;
  Pose pose_build_ = Pose::Identity();
  double reach_build_ = 0;        // query reach beyond the radius at the build
  double rmax_build_ = 0;
  std::vector<Entry> entries_;
  std::vector<int> cand_;
  std::vector<Hist> hist_;
  dem::HistoryStore hist_rec_;
  std::vector<Partial> parts_;
  ToolLoad load_;
  std::vector<LayerLoad> layers_;
  long long builds_ = 0, motion_builds_ = 0;
  double build_seconds_ = 0;
  std::size_t parallel_min_entries_ = 1500;
};

}  // namespace tool
