#pragma once
// The one reader of interaction parameters (issue #22), driven by the contact terms' declarations
// (dem/terms/registry.hpp): every key, its type, range and the words of a refusal come from the
// term that declares it. Used by the scene's [[interactions]] entries, the soil bin's layers and
// cross-layer pairs and the lab cases' [lab.soil].
#include <string>

#include "case_io/case_reader.hpp"
#include "dem/material.hpp"

namespace trench::cases {

struct InteractionReading {
  enum class Mode {
    // a [[interactions]] entry: unset keys take the declared defaults, required keys must be given,
    // a term with a switch (the bond) is on where any of its required keys is given
    Entry,
    // overrides of values already set (a soil bin layer, a lab soil, a cross-layer pair): unset
    // keys keep their values, a term's switch is a key (bond = true | false)
    Overrides,
  };
  Mode mode = Mode::Entry;
  std::string prefix;   // before every key: "steel_" for a soil bin layer's soil-steel pair
  bool bonds = true;    // read the bond's keys (false: the pair cannot be bonded)
};

// Reads the interaction keys of r's table into p (r remembers them for finish()); then checks the
// combination of terms. Every refusal is a CaseError naming the file, line, key and what was
// expected; pair_name (e.g. "'soil'-'steel'") names the pair in a refused combination.
void read_interaction(TableReader& r, dem::InteractionParams& p, const InteractionReading& how,
                      const std::string& pair_name);

}  // namespace trench::cases
