#pragma once
// Materials and the pairwise interaction table (DESIGN.md §5).
// Every pair of materials (particle–particle and particle–wall alike) has one entry;
// the entry's resolved form (ContactLaw) is what the contact kernel reads.
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dem {

namespace terms {
struct TermDecl;
}

// The values of the parameters a plug-in term stores itself (dem/terms/plugin.hpp), by key: a
// key that was never set reads as its declared default.
struct TermValues {
  std::vector<std::pair<std::string, double>> items;
  const double* find(std::string_view key) const;
  void set(std::string_view key, double v);
};

struct Material {
  std::string name;
  double density = 0;          // kg/m^3
  double youngs_modulus = 0;   // Pa
  double shear_modulus = 0;    // Pa
  double poisson = 0;          // -
  // Fills whichever of E or G is missing: E = 2 G (1 + nu).
  void complete();
};

enum class RollingModel { None, ConstantTorque, ElasticPlastic };
enum class DampingRule { Exact, Edem };   // see dem/terms/damping_tsuji.hpp
const char* to_string(RollingModel m);
std::optional<RollingModel> rolling_model_from_string(const std::string& s);

// Bonding V2 parameters of a material pair (used by dem/terms/bond_v2.hpp).
struct BondParams {
  bool enabled = false;
  double normal_stiffness = 0;    // S_n, N/m^3
  double shear_stiffness = 0;     // S_t, N/m^3
  double normal_strength = 0;     // sigma_max, Pa
  double shear_strength = 0;      // tau_max, Pa
  double disk_scale = 1.0;        // R_b = disk_scale * min(r_i, r_j)
  double contact_radius_factor = 1.0;  // bonds form where (r_i+r_j)*factor >= distance
  // EDEM keeps a bond in the contact of the two contact spheres (radius = factor x r): when the
  // centres move farther apart than (r_i + r_j) x factor the contact, and the bond with it, is
  // gone. true (the default) applies that rule; false keeps only the stress criterion.
  bool break_on_separation = true;
  double stiffness_spread = 0.0;  // uniform +-fraction per bond, drawn from the seed
  double strength_spread = 0.0;   // uniform +-fraction per bond
};

// User-facing interaction entry (one per unordered pair of material names).
struct InteractionParams {
  double restitution = 0.5;          // e, -
  double static_friction = 0.5;      // mu_s, -
  double rolling_friction = 0.0;     // mu_r, -
  RollingModel rolling_model = RollingModel::ConstantTorque;
  double rolling_damping = 0.3;      // eta_r of the elastic-plastic model, -
  double surface_energy = 0.0;       // gamma, J/m^2 (paper convention: work of adhesion 2 gamma)
  DampingRule damping_rule = DampingRule::Exact;
  // the normal slot's model: 0 = hertz (with cohesion:jkr where surface_energy > 0), k > 0 = the
  // k-th plug-in normal term of the registry (terms::normal_plugin)
  int normal_model = 0;
  TermValues values;                 // the plug-in terms' own parameters (terms::stored_get)
  BondParams bond;
};

// Resolved, per material pair, independent of particle radii.
struct ContactLaw {
  double E_star = 0;      // 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double G_star = 0;      // 1/G* = (2-nu1)/G1 + (2-nu2)/G2
  double beta = 0;        // damping coefficient of dem/terms/damping_tsuji.hpp (>= 0)
  double mu_s = 0;
  double mu_r = 0;
  RollingModel rolling = RollingModel::None;
  double eta_r = 0.3;
  double gamma = 0;       // surface energy; > 0 switches the JKR cohesion term on
  bool jkr = false;
  // JKR constants of the pair (cohesion_jkr.hpp: the contact radius in closed form from jkr_c):
  double jkr_c = 0;          // c = 2 sqrt(pi gamma / E*), m^0.5
  double jkr_dc3 = 0;        // 27 pi^2 gamma^2 / (16 E*^2): delta_c^3 = jkr_dc3 R* (tested without a cube root)
  double jkr_f = 0;          // 4 sqrt(pi gamma E*): adhesive force coefficient
  // A plug-in normal term in place of Hertz + Tsuji (dem/terms/plugin.hpp), null for none, and
  // the constants its resolve hook computed for this pair:
  const terms::TermDecl* normal_plugin = nullptr;
  double plugin_law[4] = {0, 0, 0, 0};
  BondParams bond;
};

class MaterialTable {
 public:
  int add_material(Material m);   // returns the material index; throws on bad values
  int find(const std::string& name) const;   // -1 if absent
  const Material& material(int i) const { return materials_.at(i); }
  int size() const { return static_cast<int>(materials_.size()); }

  void set_interaction(int a, int b, const InteractionParams& p);  // throws on bad values
  bool has_interaction(int a, int b) const;
  const InteractionParams& interaction(int a, int b) const;
  const ContactLaw& law(int a, int b) const { return laws_[a * n_ + b]; }

  // Throws with the names of the first pair of materials lacking an interaction entry,
  // restricted to the pairs flagged in `used` (n*n booleans), or all pairs when empty.
  void check_complete(const std::vector<bool>& used = {}) const;
  bool any_jkr() const;
  bool any_rolling(RollingModel m) const;
  bool any_bond() const;
  double max_surface_energy() const;

 private:
  void resize();
  void resolve(int a, int b);
  std::vector<Material> materials_;
  int n_ = 0;
  std::vector<std::optional<InteractionParams>> params_;
  std::vector<ContactLaw> laws_;
};

// beta for a coefficient of restitution e in (0, 1]; 0 for e = 1.
double damping_beta(double restitution, DampingRule rule);

}  // namespace dem
