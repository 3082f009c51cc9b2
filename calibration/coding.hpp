#pragma once
// Natural <-> coded units of a design factor: coded = (natural - centre) / half_range.
#include <string>
#include <string_view>
#include <vector>

namespace calibration {

struct FactorCoding {
  std::string name;
  double centre = 0.0;
  double half_range = 1.0;  // natural units per coded unit; > 0

  double to_coded(double natural) const { return (natural - centre) / half_range; }
  double to_natural(double coded) const { return centre + coded * half_range; }

  // Coding that maps low -> -1 and high -> +1. Throws std::invalid_argument unless low < high.
  static FactorCoding from_levels(std::string name, double low, double high);
};

// Throws std::invalid_argument unless the name is non-empty and half_range is finite and > 0.
void validate(const FactorCoding& c);

// Parses "NAME=centre:half_range[,NAME=centre:half_range...]". Whitespace around items is
// ignored. Throws std::invalid_argument naming the offending item.
std::vector<FactorCoding> parse_coding_list(std::string_view spec);

}  // namespace calibration
