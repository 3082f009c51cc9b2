#include "dem/material.hpp"

#include "dem/terms/damping_tsuji.hpp"
#include "common/text.hpp"
#include "dem/terms/plugin.hpp"
#include "dem/terms/registry.hpp"

#include <algorithm>
#include <numbers>
#include <sstream>

namespace dem {

namespace {
bool finite_pos(double v) { return std::isfinite(v) && v > 0; }
[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }
}  // namespace

void Material::complete() {
  if (!std::isfinite(poisson) || poisson <= -1.0 || poisson >= 0.5)
    fail("material '" + name + "': poisson must be in (-1, 0.5), got " + std::to_string(poisson));
  if (!finite_pos(density)) fail("material '" + name + "': density must be > 0 kg/m^3");
  if (youngs_modulus > 0 && shear_modulus > 0) {
    double e = 2 * shear_modulus * (1 + poisson);
    if (std::abs(e - youngs_modulus) > 1e-6 * youngs_modulus)
      fail("material '" + name + "': youngs_modulus and shear_modulus given but inconsistent with poisson "
           "(E must equal 2 G (1 + nu)); give only one of them");
  }
  if (youngs_modulus <= 0 && shear_modulus <= 0)
    fail("material '" + name + "': give youngs_modulus or shear_modulus (Pa, > 0)");
  if (youngs_modulus <= 0) youngs_modulus = 2 * shear_modulus * (1 + poisson);
  if (shear_modulus <= 0) shear_modulus = youngs_modulus / (2 * (1 + poisson));
  if (!finite_pos(youngs_modulus) || !finite_pos(shear_modulus))
    fail("material '" + name + "': moduli must be finite and > 0");
}

const double* TermValues::find(std::string_view key) const {
  for (const auto& [k, v] : items)
    if (k == key) return &v;
  return nullptr;
}

void TermValues::set(std::string_view key, double v) {
  for (auto& [k, x] : items)
    if (k == key) {
      x = v;
      return;
    }
  items.emplace_back(key, v);
}

const char* to_string(RollingModel m) {
  switch (m) {
    case RollingModel::None: return "none";
    case RollingModel::ConstantTorque: return "constant_torque";
    case RollingModel::ElasticPlastic: return "elastic_plastic";
  }
  return "?";
}

std::optional<RollingModel> rolling_model_from_string(const std::string& s) {
  if (s == "none") return RollingModel::None;
  if (s == "constant_torque" || s == "cdt") return RollingModel::ConstantTorque;
  if (s == "elastic_plastic" || s == "epsd") return RollingModel::ElasticPlastic;
  return std::nullopt;
}

double damping_beta(double e, DampingRule rule) {
  if (e >= 1.0) return 0.0;
  if (rule == DampingRule::Exact) return terms::DampingTsuji::beta_exact(e);
  double l = std::log(e);
  return -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

int MaterialTable::add_material(Material m) {
  if (m.name.empty()) fail("material without a name");
  if (find(m.name) >= 0) fail("material '" + m.name + "' defined twice");
  m.complete();
  materials_.push_back(std::move(m));
  resize();
  return n_ - 1;
}

int MaterialTable::find(const std::string& name) const {
  for (int i = 0; i < n_; ++i)
    if (materials_[i].name == name) return i;
  return -1;
}

void MaterialTable::resize() {
  int n = static_cast<int>(materials_.size());
  std::vector<std::optional<InteractionParams>> p(n * n);
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) p[a * n + b] = params_[a * n_ + b];
  params_ = std::move(p);
  n_ = n;
  laws_.assign(n * n, ContactLaw{});
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b)
      if (params_[a * n_ + b]) resolve(a, b);
}

void MaterialTable::set_interaction(int a, int b, const InteractionParams& p) {
  std::string who = "interaction '" + materials_.at(a).name + "'–'" + materials_.at(b).name + "': ";
  if (!std::isfinite(p.restitution) || p.restitution <= 0 || p.restitution > 1)
    fail(who + "restitution must be in (0, 1]");
  if (!std::isfinite(p.static_friction) || p.static_friction < 0) fail(who + "static_friction must be >= 0");
  if (!std::isfinite(p.rolling_friction) || p.rolling_friction < 0) fail(who + "rolling_friction must be >= 0");
  if (!std::isfinite(p.surface_energy) || p.surface_energy < 0) fail(who + "surface_energy must be >= 0 J/m^2");
  if (!std::isfinite(p.rolling_damping) || p.rolling_damping < 0) fail(who + "rolling_damping must be >= 0");
  if (!terms::valid_normal_model(p.normal_model))
    fail(who + "normal_model " + std::to_string(p.normal_model) + " names no model of the normal slot");
  if (const terms::TermDecl* t = terms::normal_plugin(p.normal_model))
    for (const terms::ParamSpec& s : t->params)
      if (!s.material() && !s.admits(s.get(p)))
        fail(who + s.key + " must be " + s.expected_text() + " " + s.unit + " with normal_model " + t->model +
             " (got " + trench::text::fmt(s.get(p), 6) + ")");
  terms::check_combination(p, "'" + materials_.at(a).name + "'-'" + materials_.at(b).name + "'");
  if (p.bond.enabled) {
    const BondParams& b = p.bond;
    for (auto [v, n] : {std::pair{b.normal_stiffness, "bond_normal_stiffness"},
                        std::pair{b.shear_stiffness, "bond_shear_stiffness"},
                        std::pair{b.normal_strength, "bond_normal_strength"},
                        std::pair{b.shear_strength, "bond_shear_strength"},
                        std::pair{b.disk_scale, "bond_disk_scale"},
                        std::pair{b.contact_radius_factor, "bond_contact_radius_factor"}})
      if (!finite_pos(v)) fail(who + n + " must be finite and > 0");
    if (!(b.stiffness_spread >= 0 && b.stiffness_spread < 1) || !(b.strength_spread >= 0 && b.strength_spread < 1))
      fail(who + "bond spreads must be in [0, 1)");
  }
  params_[a * n_ + b] = p;
  params_[b * n_ + a] = p;
  resolve(a, b);
  resolve(b, a);
}

bool MaterialTable::has_interaction(int a, int b) const { return params_.at(a * n_ + b).has_value(); }

const InteractionParams& MaterialTable::interaction(int a, int b) const {
  const auto& p = params_.at(a * n_ + b);
  if (!p) fail("no interaction defined between '" + materials_[a].name + "' and '" + materials_[b].name + "'");
  return *p;
}

void MaterialTable::resolve(int a, int b) {
  const Material& m1 = materials_[a];
  const Material& m2 = materials_[b];
  const InteractionParams& p = *params_[a * n_ + b];
  ContactLaw L;
  L.E_star = 1.0 / ((1 - m1.poisson * m1.poisson) / m1.youngs_modulus +
                    (1 - m2.poisson * m2.poisson) / m2.youngs_modulus);
  L.G_star = 1.0 / ((2 - m1.poisson) / m1.shear_modulus + (2 - m2.poisson) / m2.shear_modulus);
  L.beta = damping_beta(p.restitution, p.damping_rule);
  L.mu_s = p.static_friction;
  L.mu_r = p.rolling_friction;
  L.rolling = p.rolling_friction > 0 ? p.rolling_model : RollingModel::None;
  L.eta_r = p.rolling_damping;
  L.gamma = p.surface_energy;
  L.jkr = p.surface_energy > 0;
  if (L.jkr) {
    const double pi = std::numbers::pi;
    L.jkr_c = 2.0 * std::sqrt(pi * L.gamma / L.E_star);
    L.jkr_dc3 = 27.0 * pi * pi * L.gamma * L.gamma / (16.0 * L.E_star * L.E_star);
    L.jkr_f = 4.0 * std::sqrt(pi * L.gamma * L.E_star);
  }
  if (const terms::TermDecl* t = terms::normal_plugin(p.normal_model)) {
    L.normal_plugin = t;
    t->hooks->resolve(p, "interaction '" + m1.name + "'–'" + m2.name + "': ", L.plugin_law);
  }
  L.bond = p.bond;
  laws_[a * n_ + b] = L;
}

void MaterialTable::check_complete(const std::vector<bool>& used) const {
  for (int a = 0; a < n_; ++a)
    for (int b = a; b < n_; ++b) {
      if (!used.empty() && !used[a * n_ + b]) continue;
      if (!params_[a * n_ + b])
        fail("no [[interactions]] entry for materials '" + materials_[a].name + "' and '" + materials_[b].name +
             "' (expected a = \"" + materials_[a].name + "\", b = \"" + materials_[b].name + "\")");
    }
}

bool MaterialTable::any_jkr() const {
  return std::any_of(laws_.begin(), laws_.end(), [](const ContactLaw& l) { return l.jkr; });
}
bool MaterialTable::any_rolling(RollingModel m) const {
  return std::any_of(laws_.begin(), laws_.end(), [m](const ContactLaw& l) { return l.rolling == m; });
}
bool MaterialTable::any_bond() const {
  return std::any_of(laws_.begin(), laws_.end(), [](const ContactLaw& l) { return l.bond.enabled; });
}
double MaterialTable::max_surface_energy() const {
  double g = 0;
  for (const auto& l : laws_) g = std::max(g, l.gamma);
  return g;
}

}  // namespace dem
