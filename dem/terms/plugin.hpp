#pragma once
// Plug-in contact terms (issue #22: adding a term is its file, one registry row and its test).
//
// The shipped terms (Hertz, JKR, Tsuji, Mindlin, the rolling models, Bonding V2) are composed at
// compile time in dem/contact_law.hpp. A term added later brings everything the engine needs from
// it in its own file, as a TermHooks that its TermDecl points to:
//   * its parameters, stored by key in InteractionParams::values (stored_get / stored_set below as
//     the ParamSpec accessors, so the reader, the mixer, the writers and the calibration keys see
//     them like any other key);
//   * resolve: the pair's constants from the entry, into ContactLaw::plugin_law (at most
//     kPluginLawWords numbers), called once per material pair by MaterialTable;
//   * the kernel: for the normal slot, the elastic force (a NormalResult the shipped tangential
//     and rolling terms read) and the damping force that replace Hertz and Tsuji;
//   * its explicit-integration limit for dem/timestep.cpp.
// Selection: a plug-in normal term is a choice of the normal slot's selector (normal_model); the
// registry numbers the choices in row order (terms::normal_plugin). A pair that does not use a
// plug-in pays one predictable branch on a pointer of its resolved law (evaluate_contact).
#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"

namespace dem::terms {

inline constexpr std::size_t kPluginLawWords = sizeof(ContactLaw::plugin_law) / sizeof(double);

struct TermHooks {
  // The pair's constants from its entry (law has kPluginLawWords numbers, zeroed). Values the
  // declared ranges admit but the term cannot use throw std::invalid_argument starting with who.
  void (*resolve)(const InteractionParams& p, const std::string& who, double* law) = nullptr;
  // Normal slot: the elastic part (g.delta > 0) and the damping force along n, N.
  NormalResult (*normal)(const ContactGeometry& g, const double* law) = nullptr;
  double (*damping)(const ContactGeometry& g, const double* law, const NormalResult& nr) = nullptr;
  // The explicit-integration limit for a pair of reduced mass m* (s), reported as
  // "<limit_name> <pair>"; null: the term adds none.
  double (*stable_step)(const double* law, double mstar) = nullptr;
  const char* limit_name = nullptr;
};

// A key as a template argument (stored_get<"normal_stiffness">).
template <std::size_t N>
struct Key {
  char s[N];
  constexpr Key(const char (&v)[N]) { std::copy_n(v, N, s); }
};

// The declared default of a stored key (the registry's declaration); throws for an unknown key.
double declared_default(std::string_view key);

template <Key K>
double stored_get(const InteractionParams& p) {
  const double* v = p.values.find(K.s);
  return v ? *v : declared_default(K.s);
}
template <Key K>
void stored_set(InteractionParams& p, double v) {
  p.values.set(K.s, v);
}

}  // namespace dem::terms
