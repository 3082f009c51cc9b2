#pragma once
// Analytical cross-check of the draft of a soil-cutting tool: the universal earthmoving
// equation (Reece 1965) with McKyes' N-factors for a flat blade (McKyes 1985, ch. 4) and
// McKyes & Ali's (1977) side crescents for a narrow tool. No DEM; plain functions of the input.
//
// GEOMETRY AND SIGN CONVENTION (derived here from the free-body diagram of the wedge)
//   x forward (direction of travel), y up. The blade tip is at depth d; the blade face rises
//   backwards from the tip at the rake angle alpha from the horizontal (alpha = 90 deg: vertical
//   wall), so the face meets the surface d cot(alpha) behind the tip and has length d/sin(alpha).
//   The soil fails on a plane from the tip rising forwards at beta from the horizontal, reaching
//   the surface d cot(beta) ahead of the tip. The wedge between them is a triangle of depth d and
//   surface length r = d (cot alpha + cot beta), the rupture distance (measured at the surface
//   from the top of the blade face). The wedge moves up the blade face and up the failure plane.
//   Forces on the wedge, per width w:
//     weight          W  = gamma w d^2 (cot a + cot b) / 2                 (down)
//     surcharge       Q  = q w d (cot a + cot b)                           (down)
//     cohesion        C  = c w d / sin b,  along the plane, (-cos b, -sin b)
//     soil reaction   R,  at phi to the plane normal: R (-sin(b+phi), cos(b+phi))
//     adhesion        Ca = ca w d / sin a, along the face downwards: Ca (cos a, -sin a)
//     blade           P,  at delta to the face normal: P (sin(a+delta), cos(a+delta))
//   Eliminating R from the two equilibrium equations gives
//     P = (gamma d^2 N_gamma + c d N_c + q d N_q + ca d N_ca) w,   D = cos(a+delta) + sin(a+delta) cot(b+phi)
//     N_gamma = (cot a + cot b) / (2 D)      N_c  = (1 + cot b cot(b+phi)) / D
//     N_q     = (cot a + cot b) / D          N_ca = (1 - cot a cot(b+phi)) / D
//   P is the normal-plus-friction resultant of the blade on the soil (at delta to the blade
//   normal); it does NOT include the adhesion force Ca, which acts along the face in addition.
//   (The N_ca term is the share of P that the adhesion on the face makes necessary.) The soil
//   acts on the blade with -(P + Ca), so
//     draft    H = P sin(a+delta) + Ca cos a = P sin(a+delta) + ca d w cot a   (> 0 against travel)
//     vertical V = P cos(a+delta) - Ca sin a = P cos(a+delta) - ca d w         (> 0 pulls the blade down)
//   Ca is the adhesion times the face area w d / sin(a), so its horizontal part is ca d w cot(a)
//   (not ca d w cos a) and its vertical part ca d w. The failure plane is the beta in
//   (0, min(90 deg, 180 deg - a - delta - phi)) that minimises P (D > 0 needs
//   a + delta + beta + phi < 180 deg); it is found by a 2000-point scan and a golden-section
//   refinement. The input is validated; delta <= phi is usual but not required.
//
// NARROW TOOL (McKyes & Ali 1977; McKyes 1985 sec. 4.4): the central wedge of width w plus two side
//   crescents, each a fan of elemental wedges with the same beta and the same section as the
//   central one, spread in plan over the angles 0..rho on a circular arc of radius r about the top
//   of the blade face. The arc ends abreast of the tool tip: r cos(rho) = d cot(a), i.e.
//     cos rho = cot a / (cot a + cot b)      (rho = 90 deg for a vertical tool)
//   Summing the elemental wedges' forces projected on the direction of travel (integral of cos
//   over 0..rho = sin rho; weight centroid at r/3, cohesion and surcharge areas at r/2 from the
//   fan axis) gives the same P formula with
//     N_gamma = (r / 2d) [1 + (2r / 3w) sin rho] / D
//     N_c     = [1 + cot b cot(b+phi)] [1 + (r / w) sin rho] / D
//     N_q     = (r / d) [1 + (r / w) sin rho] / D
//     N_ca    = (1 - cot a cot(b+phi)) / D          (adhesion acts on the blade face only)
//   and the same H and V (adhesion on the face only); beta again minimises P. The disturbed width
//   at the surface is w + 2 r sin(rho). No critical-depth limit (Godwin & Spoor 1977) is applied.
//   Source of the crescent geometry: the arc and cos(rho) as described for McKyes & Ali in McKyes
//   (1985) sec. 4.4, re-derived here from that geometry (the original pages were not at hand);
//   the factor forms are the ones McKyes gives.
//   Artefact: as beta -> 90 deg, cos(rho) -> 1 and the crescents vanish, so for a very narrow
//   INCLINED tool (e.g. w/d < ~0.3 at alpha = 30 deg) the least force can be the crescent-free
//   wedge at beta = 90 deg; the result then reports beta_deg = 90, crescent_angle_deg = 0 and the
//   2D value at that plane. A vertical tool (rho = 90 deg always) never does this.
#include <string>

namespace trench::validation {

struct EarthmovingInput {
  double width_m = 0.0;            // w, tool width across the travel, > 0
  double depth_m = 0.0;            // d, working depth of the tip, > 0
  double rake_deg = 90.0;          // alpha, blade face from the horizontal, (0, 90]
  double unit_weight_N_m3 = 0.0;   // gamma = rho g, > 0
  double cohesion_Pa = 0.0;        // c, >= 0
  double adhesion_Pa = 0.0;        // ca, soil-tool adhesion, >= 0
  double friction_deg = 0.0;       // phi, soil internal friction, [0, 90)
  double tool_friction_deg = 0.0;  // delta, soil-tool friction, [0, 90)
  double surcharge_Pa = 0.0;       // q, on the surface ahead, >= 0
};

struct EarthmovingResult {
  double beta_deg = 0.0;            // failure-plane angle from the horizontal
  double rupture_distance_m = 0.0;  // r = d (cot alpha + cot beta)
  double crescent_angle_deg = 0.0;  // rho (0 for the 2D model)
  double disturbed_width_m = 0.0;   // w (2D) or w + 2 r sin rho (3D), at the surface
  double N_gamma = 0.0, N_c = 0.0, N_q = 0.0, N_ca = 0.0;
  double total_N = 0.0;     // P, the blade's normal-plus-friction force on the soil (at delta to the normal)
  double draft_N = 0.0;     // H, horizontal, against the travel
  double vertical_N = 0.0;  // V, vertical, > 0 pulls the tool down
  std::string model;        // "mckyes_2d" or "mckyes_ali_3d"
};

// Throws std::invalid_argument naming the field ("EarthmovingInput.width_m: ...") and what was
// expected: NaN/inf anywhere, width/depth/unit weight <= 0, rake outside (0, 90], friction angles
// outside [0, 90), cohesion/adhesion/surcharge < 0, or rake + tool friction + friction >= 180 deg
// less a margin (no admissible failure plane).
void validate(const EarthmovingInput& in);

// Wide blade: width times the 2D wedge, beta minimising P.
EarthmovingResult mckyes_2d(const EarthmovingInput& in);
// Narrow tool: central wedge plus two side crescents (McKyes & Ali 1977), beta minimising P.
EarthmovingResult mckyes_ali_3d(const EarthmovingInput& in);

// The same at a given failure-plane angle (degrees, inside the admissible interval; otherwise
// std::invalid_argument naming beta_deg). For checking the minimum and the factors.
EarthmovingResult mckyes_2d_at(const EarthmovingInput& in, double beta_deg);
EarthmovingResult mckyes_ali_3d_at(const EarthmovingInput& in, double beta_deg);

// Largest admissible beta (degrees, exclusive when below 90): min(90, 180 - alpha - delta - phi).
double max_failure_angle_deg(const EarthmovingInput& in);

// The Mohr-Coulomb envelope through one measured point that makes the equation give a target draft.
// A shear test at one normal stress (the paper's 100 kPa) fixes one point (sigma_ref, tau_ref) of
// the envelope tau = c + sigma tan(phi); every line through it has c = tau_ref - sigma_ref tan(phi).
// Along that family (phi from 0 to atan(tau_ref / sigma_ref), where c reaches 0) the draft falls as
// phi rises (the cohesion term dominates near the surface), so the target draft picks one (c, phi):
// the split of the measured strength between cohesion and friction that the target requires.
// The other fields of `base` (geometry, unit weight, tool friction, adhesion, surcharge) are kept;
// its cohesion and friction are ignored. The scan (200 points) brackets the first crossing and a
// bisection refines phi to 1e-9 degrees. found = false, with `why`, when the target lies outside
// the family's range (both ends are reported in draft_at_zero_friction_N / draft_at_zero_cohesion_N).
// Throws std::invalid_argument naming the argument for a non-finite or non-positive sigma_ref,
// tau_ref or target, or a base that `validate` refuses.
struct EnvelopeForDraft {
  bool found = false;
  double friction_deg = 0.0;   // phi on the envelope through (sigma_ref, tau_ref)
  double cohesion_Pa = 0.0;    // c = tau_ref - sigma_ref tan(phi)
  double draft_at_zero_friction_N = 0.0;  // the family's ends: phi = 0 (c = tau_ref) ...
  double draft_at_zero_cohesion_N = 0.0;  // ... and c = 0 (phi = atan(tau_ref / sigma_ref))
  EarthmovingResult result;    // the equation at the found envelope
  std::string why;             // when not found
};
EnvelopeForDraft envelope_for_draft(const EarthmovingInput& base, double sigma_ref_Pa, double tau_ref_Pa,
                                    double target_draft_N, bool three_d);

// The equations above in Markdown (with the sign convention and references), for a report.
std::string earthmoving_formula_markdown();

}  // namespace trench::validation
