#pragma once
// Analytic walls: an infinite one-sided plane, a finite cylindrical shell (lateral surface, no
// caps, touched from either side and on its rims) and an axis-aligned box made of six inward
// planes. A wall is a contact partner of infinite radius and mass with its own material, moved
// with a prescribed velocity between start and end times.
#include <limits>
#include <string>
#include <vector>

#include "dem/types.hpp"

namespace dem {

enum class WallType { Plane, Cylinder };

struct Wall {
  std::string name;
  WallType type = WallType::Plane;
  int material = 0;
  // plane: a point and the unit normal pointing into the particles' side
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  // cylinder: base centre, unit axis, radius, height along the axis
  Vec3 base = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0, height = 0;
  // prescribed motion: translation at `velocity` while start_time <= t < end_time
  Vec3 velocity = Vec3::Zero();
  double start_time = 0, end_time = std::numeric_limits<double>::infinity();

  Vec3 current_velocity(double t) const {
    return (t >= start_time && t < end_time) ? velocity : Vec3::Zero();
  }
  void translate(const Vec3& d) {
    point += d;
    base += d;
  }
  // Closest point of the wall to p; returns false when p is on the wall's back side (plane).
  // n: unit vector from the wall point to p; dist: distance (>= 0; for a plane, the signed
  // distance, which may be negative for a centre that passed the plane).
  bool closest(const Vec3& p, Vec3& n, double& dist) const {
    if (type == WallType::Plane) {
      n = normal;
      dist = (p - point).dot(normal);
      return true;
    }
    const Vec3 d = p - base;
    const double h = d.dot(axis);
    Vec3 rho = d - h * axis;
    const double rr = rho.norm();
    if (rr < 1e-300) return false;   // on the axis: no unique closest point
    const double hc = h < 0 ? 0 : (h > height ? height : h);
    const Vec3 cp = base + hc * axis + (radius / rr) * rho;
    const Vec3 dv = p - cp;
    dist = dv.norm();
    if (dist < 1e-300) return false;
    n = dv / dist;
    return true;
  }
};

// Six planes facing into the box [lo, hi].
std::vector<Wall> make_box(const std::string& name, const Vec3& lo, const Vec3& hi, int material,
                           const Vec3& velocity = Vec3::Zero());

}  // namespace dem
