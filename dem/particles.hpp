#pragma once
// Particle state as a structure of arrays (DESIGN.md §4). Hot state (x, v, w, f, t, radius,
// mass) is read every step by the force loop; cold state (id, layer) only at rebuilds and output.
#include <vector>

#include "dem/types.hpp"

namespace dem {

struct ParticleStore {
  // hot
  std::vector<Vec3> x, v, w, f, t;   // position m, velocity m/s, angular velocity rad/s, force N, torque N m
  std::vector<double> radius, mass, inertia;   // m, kg, kg m^2 (solid sphere: 2/5 m r^2)
  std::vector<int> material;
  // cold
  std::vector<Id> id;
  std::vector<int> layer;           // soil layer index, -1 = none

  std::size_t size() const { return x.size(); }
  void reserve(std::size_t n);
  // Adds a solid sphere of the given density; returns its index.
  Index add(Id pid, double r, double density, int mat, const Vec3& pos, const Vec3& vel = Vec3::Zero(),
            const Vec3& omega = Vec3::Zero(), int layer_index = -1);
  // Reorders every array: new[k] = old[order[k]].
  void permute(const std::vector<Index>& order);
  // Removes the particles whose flag is set (keeps order of the rest).
  void remove_if(const std::vector<char>& flag);
};

}  // namespace dem
