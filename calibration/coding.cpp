#include "calibration/coding.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace calibration {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

double parse_number(std::string_view s, std::string_view item) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v))
    throw std::invalid_argument("coding '" + std::string(item) + "': '" + std::string(s) +
                                "' is not a finite number");
  return v;
}

}  // namespace

void validate(const FactorCoding& c) {
  if (c.name.empty()) throw std::invalid_argument("factor coding with an empty name");
  if (!std::isfinite(c.centre))
    throw std::invalid_argument("factor " + c.name + ": centre is not finite");
  if (!std::isfinite(c.half_range) || c.half_range <= 0.0)
    throw std::invalid_argument("factor " + c.name + ": half-range must be finite and > 0");
}

FactorCoding FactorCoding::from_levels(std::string name, double low, double high) {
  if (!(low < high))
    throw std::invalid_argument("factor " + name + ": low level must be below high level");
  FactorCoding c{std::move(name), 0.5 * (low + high), 0.5 * (high - low)};
  validate(c);
  return c;
}

std::vector<FactorCoding> parse_coding_list(std::string_view spec) {
  std::vector<FactorCoding> out;
  std::size_t pos = 0;
  while (pos <= spec.size()) {
    std::size_t comma = spec.find(',', pos);
    if (comma == std::string_view::npos) comma = spec.size();
    std::string_view item = trim(spec.substr(pos, comma - pos));
    pos = comma + 1;
    if (item.empty()) {
      if (comma == spec.size()) break;
      throw std::invalid_argument("coding list has an empty item");
    }
    const auto eq = item.find('=');
    const auto colon = item.find(':', eq == std::string_view::npos ? 0 : eq);
    if (eq == std::string_view::npos || colon == std::string_view::npos)
      throw std::invalid_argument("coding '" + std::string(item) +
                                  "' is not of the form NAME=centre:half_range");
    FactorCoding c;
    c.name = std::string(trim(item.substr(0, eq)));
    c.centre = parse_number(item.substr(eq + 1, colon - eq - 1), item);
    c.half_range = parse_number(item.substr(colon + 1), item);
    try {
      validate(c);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("coding '" + std::string(item) + "': " + e.what());
    }
    for (const auto& o : out)
      if (o.name == c.name)
        throw std::invalid_argument("coding given twice for factor " + c.name);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace calibration
