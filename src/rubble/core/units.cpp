#include "rubble/core/units.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace rubble {

namespace {

struct UnitDef {
  const char* name;
  Dimension dim;
  double factor; // SI value of one unit
};

constexpr double kPi = std::numbers::pi;

// Accepted units. Spelled as engineers write them; "t" is the metric tonne.
const std::vector<UnitDef>& units() {
  static const std::vector<UnitDef> u = {
      {"m", Dimension::Length, 1.0},           {"cm", Dimension::Length, 1e-2},
      {"mm", Dimension::Length, 1e-3},         {"um", Dimension::Length, 1e-6},
      {"µm", Dimension::Length, 1e-6},         {"kg", Dimension::Mass, 1.0},
      {"g", Dimension::Mass, 1e-3},            {"t", Dimension::Mass, 1e3},
      {"s", Dimension::Time, 1.0},             {"ms", Dimension::Time, 1e-3},
      {"us", Dimension::Time, 1e-6},           {"min", Dimension::Time, 60.0},
      {"h", Dimension::Time, 3600.0},          {"kg/s", Dimension::MassRate, 1.0},
      {"kg/h", Dimension::MassRate, 1.0 / 3600}, {"t/h", Dimension::MassRate, 1e3 / 3600},
      {"kg/min", Dimension::MassRate, 1.0 / 60}, {"Pa", Dimension::Pressure, 1.0},
      {"kPa", Dimension::Pressure, 1e3},       {"MPa", Dimension::Pressure, 1e6},
      {"GPa", Dimension::Pressure, 1e9},       {"kg/m3", Dimension::Density, 1.0},
      {"kg/m^3", Dimension::Density, 1.0},     {"g/cm3", Dimension::Density, 1e3},
      {"g/cm^3", Dimension::Density, 1e3},     {"t/m3", Dimension::Density, 1e3},
      {"t/m^3", Dimension::Density, 1e3},      {"m/s", Dimension::Velocity, 1.0},
      {"mm/s", Dimension::Velocity, 1e-3},     {"m/s2", Dimension::Acceleration, 1.0},
      {"m/s^2", Dimension::Acceleration, 1.0}, {"g0", Dimension::Acceleration, 9.80665},
      {"rad/s", Dimension::AngularVelocity, 1.0}, {"rpm", Dimension::AngularVelocity, 2 * kPi / 60}, {"deg/s", Dimension::AngularVelocity, kPi / 180},
      {"rad", Dimension::Angle, 1.0},          {"deg", Dimension::Angle, kPi / 180},
      {"J", Dimension::Energy, 1.0},           {"kJ", Dimension::Energy, 1e3},
      {"mJ", Dimension::Energy, 1e-3},         {"J/kg", Dimension::SpecificEnergy, 1.0},
      {"kJ/kg", Dimension::SpecificEnergy, 1e3}, {"kWh/t", Dimension::SpecificEnergy, 3600.0},
      {"Hz", Dimension::Frequency, 1.0},       {"1/s", Dimension::Frequency, 1.0},
      {"1/min", Dimension::Frequency, 1.0 / 60}, {"cpm", Dimension::Frequency, 1.0 / 60},
  };
  return u;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string accepted(Dimension d) {
  std::string out = si_unit(d);
  for (const auto& u : units())
    if (u.dim == d && u.name != std::string_view(si_unit(d))) out += std::string(", ") + u.name;
  return out;
}

} // namespace

const char* dimension_name(Dimension d) {
  switch (d) {
  case Dimension::Dimensionless: return "a pure number";
  case Dimension::Length: return "length";
  case Dimension::Mass: return "mass";
  case Dimension::Time: return "time";
  case Dimension::MassRate: return "mass rate";
  case Dimension::Pressure: return "pressure";
  case Dimension::Density: return "density";
  case Dimension::Velocity: return "velocity";
  case Dimension::Acceleration: return "acceleration";
  case Dimension::AngularVelocity: return "angular velocity";
  case Dimension::Angle: return "angle";
  case Dimension::Energy: return "energy";
  case Dimension::SpecificEnergy: return "specific energy";
  case Dimension::Frequency: return "frequency";
  }
  return "?";
}

const char* si_unit(Dimension d) {
  switch (d) {
  case Dimension::Dimensionless: return "1";
  case Dimension::Length: return "m";
  case Dimension::Mass: return "kg";
  case Dimension::Time: return "s";
  case Dimension::MassRate: return "kg/s";
  case Dimension::Pressure: return "Pa";
  case Dimension::Density: return "kg/m3";
  case Dimension::Velocity: return "m/s";
  case Dimension::Acceleration: return "m/s2";
  case Dimension::AngularVelocity: return "rad/s";
  case Dimension::Angle: return "rad";
  case Dimension::Energy: return "J";
  case Dimension::SpecificEnergy: return "J/kg";
  case Dimension::Frequency: return "Hz";
  }
  return "?";
}

double parse_quantity(std::string_view text, Dimension d) {
  const std::string_view s = trim(text);
  double v = 0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p == s.data())
    throw std::invalid_argument(fmt::format("'{}' is not a number{}", s,
                                            d == Dimension::Dimensionless ? "" : fmt::format(" with a unit ({})", accepted(d))));
  if (!std::isfinite(v)) throw std::invalid_argument(fmt::format("'{}' is not finite", s));
  const std::string_view unit = trim(std::string_view(p, static_cast<std::size_t>(end - p)));
  if (unit.empty()) return v;
  if (d == Dimension::Dimensionless && unit == "%") return v / 100.0;
  for (const auto& u : units()) {
    if (unit != u.name) continue;
    if (u.dim != d)
      throw std::invalid_argument(fmt::format("'{}': '{}' is a unit of {}, expected a unit of {} ({})", s, unit,
                                              dimension_name(u.dim), dimension_name(d), accepted(d)));
    return v * u.factor;
  }
  throw std::invalid_argument(fmt::format("'{}': unknown unit '{}' (expected {})", s, unit, accepted(d)));
}

} // namespace rubble
