#include "viz_offscreen/views.hpp"

#include <stdexcept>

namespace viz {

void validate(const ParticleView& p) {
  const auto n = p.position.size();
  auto check = [n](std::size_t m, const char* what, bool optional) {
    if (optional && m == 0) return;
    if (m != n)
      throw std::invalid_argument(std::string("viz::ParticleView: ") + what + " has " +
                                  std::to_string(m) + " entries, position has " +
                                  std::to_string(n));
  };
  check(p.radius.size(), "radius", false);
  check(p.scalar.size(), "scalar", true);
  check(p.velocity.size(), "velocity", true);
  check(p.layer.size(), "layer", true);
  if (!p.scalar.empty() && p.scalar_name.empty())
    throw std::invalid_argument("viz::ParticleView: scalar given without scalar_name");
}

void validate(const MeshView& m) {
  const int nv = static_cast<int>(m.vertices.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k : m.triangles[t])
      if (k < 0 || k >= nv)
        throw std::invalid_argument("viz::MeshView: triangle " + std::to_string(t) +
                                    " refers to vertex " + std::to_string(k) + " of " +
                                    std::to_string(nv));
}

}  // namespace viz
