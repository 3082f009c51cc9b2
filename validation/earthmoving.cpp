#include "validation/earthmoving.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace trench::validation {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// Room (degrees) the failure plane needs below 180 - alpha - delta - phi.
constexpr double kMinRoomDeg = 1e-3;
constexpr int kScanPoints = 2000;

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

[[noreturn]] void bad(const std::string& field, const std::string& expected, double got) {
  throw std::invalid_argument("EarthmovingInput." + field + ": expected " + expected + ", got " +
                              num(got));
}

void require_finite(const std::string& field, double v) {
  if (!std::isfinite(v)) bad(field, "a finite number", v);
}

void require_positive(const std::string& field, double v) {
  require_finite(field, v);
  if (!(v > 0.0)) bad(field, "a value > 0", v);
}

void require_non_negative(const std::string& field, double v) {
  require_finite(field, v);
  if (!(v >= 0.0)) bad(field, "a value >= 0", v);
}

void require_friction_angle(const std::string& field, double v) {
  require_finite(field, v);
  if (!(v >= 0.0 && v < 90.0)) bad(field, "an angle in [0, 90) degrees", v);
}

double cot(double x) { return std::cos(x) / std::sin(x); }

// P and its parts at one failure angle (radians). total_N is +inf where the wedge is not admissible
// (D <= 0 or a non-finite value).
EarthmovingResult evaluate(const EarthmovingInput& in, double beta, bool three_d) {
  const double a = in.rake_deg * kDeg, phi = in.friction_deg * kDeg, delta = in.tool_friction_deg * kDeg;
  const double d = in.depth_m, w = in.width_m;
  const double cot_a = cot(a), cot_b = cot(beta), cot_bp = cot(beta + phi);
  const double D = std::cos(a + delta) + std::sin(a + delta) * cot_bp;

  EarthmovingResult r;
  r.model = three_d ? "mckyes_ali_3d" : "mckyes_2d";
  r.beta_deg = beta / kDeg;
  r.rupture_distance_m = d * (cot_a + cot_b);
  const double rd = cot_a + cot_b;  // r / d
  double gamma_widen = 1.0, area_widen = 1.0, sin_rho = 0.0;
  if (three_d) {
    // Arc of radius r about the top of the face, ending abreast of the tip: r cos(rho) = d cot(a).
    double cos_rho = rd > 0.0 ? cot_a / rd : 1.0;
    if (cos_rho < 0.0) cos_rho = 0.0;
    if (cos_rho > 1.0) cos_rho = 1.0;
    sin_rho = std::sqrt(1.0 - cos_rho * cos_rho);
    r.crescent_angle_deg = std::acos(cos_rho) / kDeg;
    const double rw = r.rupture_distance_m / w;  // r / w
    gamma_widen = 1.0 + 2.0 * rw * sin_rho / 3.0;
    area_widen = 1.0 + rw * sin_rho;
  }
  r.disturbed_width_m = w + 2.0 * r.rupture_distance_m * sin_rho;
  r.N_gamma = rd / 2.0 * gamma_widen / D;
  r.N_c = (1.0 + cot_b * cot_bp) * area_widen / D;
  r.N_q = rd * area_widen / D;
  r.N_ca = (1.0 - cot_a * cot_bp) / D;
  const double P = (in.unit_weight_N_m3 * d * d * r.N_gamma + in.cohesion_Pa * d * r.N_c +
                    in.surcharge_Pa * d * r.N_q + in.adhesion_Pa * d * r.N_ca) *
                   w;
  if (!(D > 0.0) || !std::isfinite(P)) {
    r.total_N = std::numeric_limits<double>::infinity();
    return r;
  }
  r.total_N = P;
  r.draft_N = P * std::sin(a + delta) + in.adhesion_Pa * d * w * cot_a;
  r.vertical_N = P * std::cos(a + delta) - in.adhesion_Pa * d * w;
  return r;
}

double beta_upper_rad(const EarthmovingInput& in) {
  return max_failure_angle_deg(in) * kDeg;
}

// True where beta = hi itself is admissible (hi = 90 deg below the D = 0 limit).
bool upper_closed(const EarthmovingInput& in) {
  return 180.0 - in.rake_deg - in.tool_friction_deg - in.friction_deg > 90.0;
}

EarthmovingResult at(const EarthmovingInput& in, double beta_deg, bool three_d) {
  validate(in);
  const double hi = max_failure_angle_deg(in);
  const bool ok = std::isfinite(beta_deg) && beta_deg > 0.0 &&
                  (beta_deg < hi || (beta_deg == hi && upper_closed(in)));
  if (!ok) {
    throw std::invalid_argument("beta_deg: expected a failure-plane angle in (0, " + num(hi) +
                                (upper_closed(in) ? "]" : ")") + " degrees, got " + num(beta_deg));
  }
  return evaluate(in, beta_deg * kDeg, three_d);
}

EarthmovingResult minimise(const EarthmovingInput& in, bool three_d) {
  validate(in);
  const double hi = beta_upper_rad(in);
  const int last = upper_closed(in) ? kScanPoints : kScanPoints - 1;
  auto P = [&](double b) { return evaluate(in, b, three_d).total_N; };

  // Scan: beta_i = hi i / n, i = 1..last.
  int best_i = 1;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= last; ++i) {
    const double v = P(hi * i / kScanPoints);
    if (v < best) {
      best = v;
      best_i = i;
    }
  }
  if (!std::isfinite(best)) {
    throw std::invalid_argument(
        "EarthmovingInput: no admissible failure plane (the wedge force is not finite for any beta)");
  }

  // Golden-section refinement between the scan neighbours of the best point.
  double lo_b = hi * (best_i - 1) / kScanPoints;
  double hi_b = hi * std::min(best_i + 1, kScanPoints) / kScanPoints;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi_b - g * (hi_b - lo_b), x2 = lo_b + g * (hi_b - lo_b);
  double f1 = P(x1), f2 = P(x2);
  for (int it = 0; it < 200 && (hi_b - lo_b) > 1e-14; ++it) {
    if (f1 < f2) {
      hi_b = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi_b - g * (hi_b - lo_b);
      f1 = P(x1);
    } else {
      lo_b = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo_b + g * (hi_b - lo_b);
      f2 = P(x2);
    }
  }
  double beta = 0.5 * (lo_b + hi_b);
  if (!(P(beta) <= best)) beta = hi * best_i / kScanPoints;
  EarthmovingResult r = evaluate(in, beta, three_d);
  if (!(r.total_N > 0.0)) {
    throw std::invalid_argument("EarthmovingInput.adhesion_Pa: the least wedge force is not positive (" +
                                num(r.total_N) +
                                " N); expected an adhesion small enough for the blade to push the soil");
  }
  return r;
}

}  // namespace

void validate(const EarthmovingInput& in) {
  require_positive("width_m", in.width_m);
  require_positive("depth_m", in.depth_m);
  require_finite("rake_deg", in.rake_deg);
  if (!(in.rake_deg > 0.0 && in.rake_deg <= 90.0)) bad("rake_deg", "an angle in (0, 90] degrees", in.rake_deg);
  require_positive("unit_weight_N_m3", in.unit_weight_N_m3);
  require_non_negative("cohesion_Pa", in.cohesion_Pa);
  require_non_negative("adhesion_Pa", in.adhesion_Pa);
  require_friction_angle("friction_deg", in.friction_deg);
  require_friction_angle("tool_friction_deg", in.tool_friction_deg);
  require_non_negative("surcharge_Pa", in.surcharge_Pa);
  const double sum = in.rake_deg + in.tool_friction_deg + in.friction_deg;
  if (!(sum < 180.0 - kMinRoomDeg)) {
    bad("rake_deg + tool_friction_deg + friction_deg",
        "a sum below 180 degrees (a failure plane at beta needs alpha + delta + beta + phi < 180)", sum);
  }
}

double max_failure_angle_deg(const EarthmovingInput& in) {
  const double limit = 180.0 - in.rake_deg - in.tool_friction_deg - in.friction_deg;
  return limit < 90.0 ? limit : 90.0;
}

EarthmovingResult mckyes_2d(const EarthmovingInput& in) { return minimise(in, false); }
EarthmovingResult mckyes_ali_3d(const EarthmovingInput& in) { return minimise(in, true); }
EarthmovingResult mckyes_2d_at(const EarthmovingInput& in, double beta_deg) { return at(in, beta_deg, false); }
EarthmovingResult mckyes_ali_3d_at(const EarthmovingInput& in, double beta_deg) {
  return at(in, beta_deg, true);
}

EnvelopeForDraft envelope_for_draft(const EarthmovingInput& base, double sigma_ref_Pa, double tau_ref_Pa,
                                    double target_draft_N, bool three_d) {
  for (const auto& [name, v] : {std::pair<const char*, double>{"sigma_ref_Pa", sigma_ref_Pa},
                                {"tau_ref_Pa", tau_ref_Pa},
                                {"target_draft_N", target_draft_N}}) {
    if (!(std::isfinite(v) && v > 0.0))
      throw std::invalid_argument(std::string("envelope_for_draft: ") + name + ": expected a finite value > 0, got " + num(v));
  }
  const double phi_max_deg = std::atan(tau_ref_Pa / sigma_ref_Pa) / kDeg;
  auto on_line = [&](double phi_deg) {
    EarthmovingInput in = base;
    in.friction_deg = phi_deg;
    in.cohesion_Pa = std::max(0.0, tau_ref_Pa - sigma_ref_Pa * std::tan(phi_deg * kDeg));
    return in;
  };
  auto draft = [&](double phi_deg) {
    const EarthmovingInput in = on_line(phi_deg);
    return (three_d ? mckyes_ali_3d(in) : mckyes_2d(in)).draft_N;
  };
  validate(on_line(0.0));
  validate(on_line(phi_max_deg));
  EnvelopeForDraft out;
  out.draft_at_zero_friction_N = draft(0.0);
  out.draft_at_zero_cohesion_N = draft(phi_max_deg);
  constexpr int kEnvelopeScan = 200;
  double lo = 0.0, f_lo = out.draft_at_zero_friction_N - target_draft_N;
  bool bracketed = f_lo == 0.0;
  double hi = 0.0;
  for (int i = 1; i <= kEnvelopeScan && !bracketed; ++i) {
    const double p = phi_max_deg * i / kEnvelopeScan;
    const double f = draft(p) - target_draft_N;
    if ((f_lo > 0.0) != (f > 0.0) || f == 0.0) {
      hi = p;
      bracketed = true;
    } else {
      lo = p;
      f_lo = f;
    }
  }
  if (!bracketed) {
    out.why = "the target draft " + num(target_draft_N) + " N lies outside the drafts of the envelopes through (" +
              num(sigma_ref_Pa) + " Pa, " + num(tau_ref_Pa) + " Pa): " + num(out.draft_at_zero_friction_N) +
              " N at phi = 0 to " + num(out.draft_at_zero_cohesion_N) + " N at c = 0";
    return out;
  }
  if (hi > lo) {
    while (hi - lo > 1e-9) {
      const double mid = 0.5 * (lo + hi);
      if ((draft(mid) - target_draft_N > 0.0) == (f_lo > 0.0))
        lo = mid;
      else
        hi = mid;
    }
  }
  const double phi = hi > lo ? 0.5 * (lo + hi) : lo;
  const EarthmovingInput in = on_line(phi);
  out.found = true;
  out.friction_deg = phi;
  out.cohesion_Pa = in.cohesion_Pa;
  out.result = three_d ? mckyes_ali_3d(in) : mckyes_2d(in);
  return out;
}

std::string earthmoving_formula_markdown() {
  return R"md(### Analytical draft: the universal earthmoving equation

A flat blade of width $w$, rake angle $\alpha$ (blade face from the horizontal, $90^\circ$ = vertical),
tip at depth $d$, moves forward through soil of unit weight $\gamma$, cohesion $c$, internal friction
$\phi$, soil–tool friction $\delta$ and soil–tool adhesion $c_a$, with a surcharge $q$ on the surface.
The soil ahead fails as a rigid wedge on a plane from the tip at $\beta$ from the horizontal; the wedge's
surface length is the rupture distance $r = d(\cot\alpha + \cot\beta)$.

**Force on the blade** (Reece 1965; McKyes 1985, ch. 4):

$$P = \left(\gamma d^2 N_\gamma + c\,d\,N_c + q\,d\,N_q + c_a d\,N_{ca}\right) w$$

$$D = \cos(\alpha+\delta) + \sin(\alpha+\delta)\cot(\beta+\phi)$$

$$N_\gamma = \frac{\cot\alpha + \cot\beta}{2D},\quad
N_c = \frac{1 + \cot\beta\,\cot(\beta+\phi)}{D},\quad
N_q = \frac{\cot\alpha + \cot\beta}{D},\quad
N_{ca} = \frac{1 - \cot\alpha\,\cot(\beta+\phi)}{D}$$

**Convention.** These follow from the horizontal and vertical equilibrium of the wedge under its
weight, the surcharge, cohesion $c\,w\,d/\sin\beta$ along the failure plane, the soil reaction at
$\phi$ to the plane's normal, the adhesion force $C_a = c_a w d/\sin\alpha$ along the blade face, and
the blade force $P$ at $\delta$ to the face normal. $P$ is the normal-plus-friction resultant only;
the adhesion acts along the face in addition. The soil's force on the tool is $-(P + C_a)$:

$$H = P\sin(\alpha+\delta) + c_a d\,w\cot\alpha \quad\text{(draft, against the travel)}$$

$$V = P\cos(\alpha+\delta) - c_a d\,w \quad\text{(vertical, positive pulling the tool down)}$$

The failure plane is the $\beta \in (0, \min(90^\circ, 180^\circ - \alpha - \delta - \phi))$ that
minimises $P$ ($D > 0$ needs $\alpha + \delta + \beta + \phi < 180^\circ$), found by a scan and a
golden-section refinement. For a smooth vertical wall ($\alpha = 90^\circ$, $\delta = 0$) the minimum
is Rankine's passive state: $\beta = 45^\circ - \phi/2$, $N_\gamma = K_p/2$, $N_c = 2\sqrt{K_p}$,
$N_q = K_p$ with $K_p = \tan^2(45^\circ + \phi/2)$; with wall friction it is Coulomb's passive thrust.

**Narrow tool** (McKyes & Ali 1977; McKyes 1985, sec. 4.4): the central wedge plus two side
crescents, fans of elemental wedges with the same $\beta$ on a circular arc of radius $r$ about the top
of the blade face, each spanning the angle $\rho$ that brings the arc abreast of the tip:

$$\cos\rho = \frac{\cot\alpha}{\cot\alpha + \cot\beta}$$

$$N_\gamma = \frac{r}{2d}\,\frac{1 + \frac{2r}{3w}\sin\rho}{D},\quad
N_c = \left[1 + \cot\beta\cot(\beta+\phi)\right]\frac{1 + \frac{r}{w}\sin\rho}{D},\quad
N_q = \frac{r}{d}\,\frac{1 + \frac{r}{w}\sin\rho}{D},\quad
N_{ca} = \frac{1 - \cot\alpha\cot(\beta+\phi)}{D}$$

with the same $P$, $H$, $V$ (adhesion on the blade face only) and $\beta$ again minimising $P$. The
disturbed width at the surface is $w + 2r\sin\rho$. No critical-depth limit is applied (below it a
narrow tine's soil flows round it sideways, Godwin & Spoor 1977, and the model overestimates). As
$\beta \to 90^\circ$, $\rho \to 0$ and the crescents vanish: for a very narrow inclined tool the least
force can be this crescent-free wedge at $\beta = 90^\circ$ (reported as such); a vertical tool keeps
$\rho = 90^\circ$.

**Limits.** Planar failure surface, rigid wedge, quasi-static (no acceleration term), homogeneous
soil, flat tool.

References: A. R. Reece (1965), The fundamental equation of earth-moving mechanics, *Proc. IMechE*
179 (3F), 16–22. E. McKyes, O. S. Ali (1977), The cutting of soil by narrow blades, *J. Terramechanics*
14 (2), 43–58. E. McKyes (1985), *Soil Cutting and Tillage*, Elsevier. R. J. Godwin, G. Spoor (1977),
Soil failure with narrow tines, *J. Agric. Eng. Res.* 22, 213–228.
)md";
}

}  // namespace trench::validation
