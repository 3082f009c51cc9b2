#pragma once
// Small vector types shared by every folder. Eigen fixed-size 3-vectors are not
// vectorisation-aligned, so they can live in std::vector without aligned allocators.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace dem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Index = std::int32_t;   // particle index in the store (changes on re-sort)
using Id = std::int64_t;      // particle id (stable for the particle's life)
}  // namespace dem
