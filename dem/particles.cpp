#include "dem/particles.hpp"

#include <numbers>

namespace dem {

void ParticleStore::reserve(std::size_t n) {
  for (auto* a : {&x, &v, &w, &f, &t}) a->reserve(n);
  for (auto* a : {&radius, &mass, &inertia}) a->reserve(n);
  material.reserve(n);
  id.reserve(n);
  layer.reserve(n);
}

Index ParticleStore::add(Id pid, double r, double density, int mat, const Vec3& pos, const Vec3& vel,
                         const Vec3& omega, int layer_index) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  x.push_back(pos);
  v.push_back(vel);
  w.push_back(omega);
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  material.push_back(mat);
  id.push_back(pid);
  layer.push_back(layer_index);
  return static_cast<Index>(x.size() - 1);
}

namespace {
template <class T>
void apply(std::vector<T>& a, const std::vector<Index>& order) {
  std::vector<T> b(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
  a.swap(b);
}
template <class T>
void drop(std::vector<T>& a, const std::vector<char>& flag) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!flag[i]) a[k++] = a[i];
  a.resize(k);
}
}  // namespace

void ParticleStore::permute(const std::vector<Index>& order) {
  apply(x, order); apply(v, order); apply(w, order); apply(f, order); apply(t, order);
  apply(radius, order); apply(mass, order); apply(inertia, order);
  apply(material, order); apply(id, order); apply(layer, order);
}

void ParticleStore::remove_if(const std::vector<char>& flag) {
  drop(x, flag); drop(v, flag); drop(w, flag); drop(f, flag); drop(t, flag);
  drop(radius, flag); drop(mass, flag); drop(inertia, flag);
  drop(material, flag); drop(id, flag); drop(layer, flag);
}

}  // namespace dem
