#include "dem/walls.hpp"

namespace dem {

std::vector<Wall> make_box(const std::string& name, const Vec3& lo, const Vec3& hi, int material,
                           const Vec3& velocity) {
  std::vector<Wall> out;
  const char* face[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  for (int k = 0; k < 6; ++k) {
    Wall w;
    w.name = name + "." + face[k];
    w.type = WallType::Plane;
    w.material = material;
    w.velocity = velocity;
    const int ax = k / 2;
    const bool is_max = k % 2;
    w.point = is_max ? hi : lo;
    w.normal = Vec3::Zero();
    w.normal[ax] = is_max ? -1.0 : 1.0;
    out.push_back(w);
  }
  return out;
}

}  // namespace dem
