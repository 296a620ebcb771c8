// Quantities with units at input (src/rubble/core/units.hpp): every dimension's conversion to
// SI, a bare number taken as SI, and the messages for unknown units, units of another
// dimension and text that is not a number.
//
// Tolerances: a conversion is one multiplication of the parsed number by the unit's factor,
// so the result is within one rounding (0.5 ulp) of the exact product; EXPECT_DOUBLE_EQ
// (4 ulp) therefore cannot hide a wrong factor, which would be off by a ratio of at least 1e-3
// or a whole prefix. Expected values are written from the definition of the unit, not from
// the library's table.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rubble/core/units.hpp"

using rubble::Dimension;
using rubble::parse_quantity;

namespace {

/// The message of the std::invalid_argument thrown by parse_quantity, or "" if none.
std::string message_of(const std::string& text, Dimension d) {
  try {
    (void)parse_quantity(text, d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(Units, LengthConvertsToMetres) {
  EXPECT_DOUBLE_EQ(parse_quantity("300 mm", Dimension::Length), 0.3);
  EXPECT_DOUBLE_EQ(parse_quantity("2.5 cm", Dimension::Length), 0.025);
  EXPECT_DOUBLE_EQ(parse_quantity("1.2 m", Dimension::Length), 1.2);
  EXPECT_DOUBLE_EQ(parse_quantity("150 um", Dimension::Length), 150e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("150 µm", Dimension::Length), 150e-6);
  // no space between number and unit, surrounding blanks, exponent, sign
  EXPECT_DOUBLE_EQ(parse_quantity("300mm", Dimension::Length), 0.3);
  EXPECT_DOUBLE_EQ(parse_quantity("  8 mm\t", Dimension::Length), 0.008);
  EXPECT_DOUBLE_EQ(parse_quantity("1.13e1 mm", Dimension::Length), 0.0113);
  EXPECT_DOUBLE_EQ(parse_quantity("-50 mm", Dimension::Length), -0.05);
}

TEST(Units, MassAndMassRate) {
  EXPECT_DOUBLE_EQ(parse_quantity("2 t", Dimension::Mass), 2000.0);
  EXPECT_DOUBLE_EQ(parse_quantity("350 g", Dimension::Mass), 0.35);
  EXPECT_DOUBLE_EQ(parse_quantity("10 kg", Dimension::Mass), 10.0);
  // 250 t/h = 250 * 1000 kg / 3600 s = 69.444... kg/s
  EXPECT_DOUBLE_EQ(parse_quantity("250 t/h", Dimension::MassRate), 250.0 * 1000.0 / 3600.0);
  EXPECT_NEAR(parse_quantity("250 t/h", Dimension::MassRate), 69.444, 0.0005);
  EXPECT_DOUBLE_EQ(parse_quantity("36 kg/h", Dimension::MassRate), 0.01);
  EXPECT_DOUBLE_EQ(parse_quantity("90 kg/min", Dimension::MassRate), 1.5);
  EXPECT_DOUBLE_EQ(parse_quantity("3 kg/s", Dimension::MassRate), 3.0);
}

TEST(Units, TimeConvertsToSeconds) {
  EXPECT_DOUBLE_EQ(parse_quantity("2e-5 s", Dimension::Time), 2e-5);
  EXPECT_DOUBLE_EQ(parse_quantity("20 us", Dimension::Time), 2e-5);
  EXPECT_DOUBLE_EQ(parse_quantity("250 ms", Dimension::Time), 0.25);
  EXPECT_DOUBLE_EQ(parse_quantity("1.5 min", Dimension::Time), 90.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2 h", Dimension::Time), 7200.0);
}

TEST(Units, PressureAndDensity) {
  EXPECT_DOUBLE_EQ(parse_quantity("1.38e8 Pa", Dimension::Pressure), 1.38e8);
  EXPECT_DOUBLE_EQ(parse_quantity("138 MPa", Dimension::Pressure), 1.38e8);
  EXPECT_DOUBLE_EQ(parse_quantity("210 GPa", Dimension::Pressure), 2.1e11);
  EXPECT_DOUBLE_EQ(parse_quantity("43.5 kPa", Dimension::Pressure), 43500.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2130 kg/m3", Dimension::Density), 2130.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2130 kg/m^3", Dimension::Density), 2130.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2.13 g/cm3", Dimension::Density), 2130.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2.13 g/cm^3", Dimension::Density), 2130.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2.13 t/m3", Dimension::Density), 2130.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2.13 t/m^3", Dimension::Density), 2130.0);
}

TEST(Units, VelocityAccelerationAngularVelocityAngle) {
  EXPECT_DOUBLE_EQ(parse_quantity("-1 m/s", Dimension::Velocity), -1.0);
  EXPECT_DOUBLE_EQ(parse_quantity("250 mm/s", Dimension::Velocity), 0.25);
  EXPECT_DOUBLE_EQ(parse_quantity("9.81 m/s2", Dimension::Acceleration), 9.81);
  EXPECT_DOUBLE_EQ(parse_quantity("9.81 m/s^2", Dimension::Acceleration), 9.81);
  EXPECT_DOUBLE_EQ(parse_quantity("1 g0", Dimension::Acceleration), 9.80665); // standard gravity
  // 1 rpm = 2 pi rad / 60 s; the paper's hammer rotor runs at 740 rpm = 77.49 rad/s
  EXPECT_DOUBLE_EQ(parse_quantity("60 rpm", Dimension::AngularVelocity), 2 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(parse_quantity("740 rpm", Dimension::AngularVelocity), 740 * 2 * std::numbers::pi / 60);
  EXPECT_NEAR(parse_quantity("740 rpm", Dimension::AngularVelocity), 77.4926, 5e-5);
  EXPECT_DOUBLE_EQ(parse_quantity("3 rad/s", Dimension::AngularVelocity), 3.0);
  EXPECT_DOUBLE_EQ(parse_quantity("180 deg", Dimension::Angle), std::numbers::pi);
  EXPECT_DOUBLE_EQ(parse_quantity("0.5 rad", Dimension::Angle), 0.5);
}

TEST(Units, EnergyAndSpecificEnergy) {
  EXPECT_DOUBLE_EQ(parse_quantity("2 kJ", Dimension::Energy), 2000.0);
  EXPECT_DOUBLE_EQ(parse_quantity("5 mJ", Dimension::Energy), 0.005);
  EXPECT_DOUBLE_EQ(parse_quantity("7 J", Dimension::Energy), 7.0);
  EXPECT_DOUBLE_EQ(parse_quantity("1.5 kJ/kg", Dimension::SpecificEnergy), 1500.0);
  // 1 kWh/t = 3.6e6 J / 1000 kg = 3600 J/kg
  EXPECT_DOUBLE_EQ(parse_quantity("0.5 kWh/t", Dimension::SpecificEnergy), 1800.0);
  EXPECT_DOUBLE_EQ(parse_quantity("12 J/kg", Dimension::SpecificEnergy), 12.0);
}

TEST(Units, DimensionlessAndPercent) {
  EXPECT_DOUBLE_EQ(parse_quantity("0.35", Dimension::Dimensionless), 0.35);
  EXPECT_DOUBLE_EQ(parse_quantity("40 %", Dimension::Dimensionless), 0.4);
  EXPECT_DOUBLE_EQ(parse_quantity("40%", Dimension::Dimensionless), 0.4);
  // "%" is only a pure number's unit
  EXPECT_EQ(message_of("40 %", Dimension::Length), "'40 %': unknown unit '%' (expected m, cm, mm, um, µm)");
}

TEST(Units, BareNumberIsSi) {
  EXPECT_EQ(parse_quantity("0.3", Dimension::Length), 0.3);
  EXPECT_EQ(parse_quantity("69.5", Dimension::MassRate), 69.5);
  EXPECT_EQ(parse_quantity("1.38e8", Dimension::Pressure), 1.38e8);
  EXPECT_EQ(parse_quantity("2130", Dimension::Density), 2130.0);
  EXPECT_EQ(parse_quantity("2e-5", Dimension::Time), 2e-5);
  EXPECT_EQ(parse_quantity("77.5", Dimension::AngularVelocity), 77.5);
}

TEST(Units, UnknownUnitListsTheAcceptedOnes) {
  EXPECT_EQ(message_of("3 furlong", Dimension::Length), "'3 furlong': unknown unit 'furlong' (expected m, cm, mm, um, µm)");
  // units are case sensitive: "MM" is not millimetres
  EXPECT_EQ(message_of("300 MM", Dimension::Length), "'300 MM': unknown unit 'MM' (expected m, cm, mm, um, µm)");
  EXPECT_EQ(message_of("250 tph", Dimension::MassRate),
            "'250 tph': unknown unit 'tph' (expected kg/s, kg/h, t/h, kg/min)");
  EXPECT_EQ(message_of("5 bar", Dimension::Pressure), "'5 bar': unknown unit 'bar' (expected Pa, kPa, MPa, GPa)");
  EXPECT_EQ(message_of("100 kHz", Dimension::AngularVelocity),
            "'100 kHz': unknown unit 'kHz' (expected rad/s, rpm, deg/s)");
  EXPECT_EQ(message_of("100 Hz", Dimension::AngularVelocity),
            "'100 Hz': 'Hz' is a unit of frequency, expected a unit of angular velocity (rad/s, rpm, deg/s)");
}

TEST(Units, UnitOfAnotherDimensionIsNamed) {
  EXPECT_EQ(message_of("10 kg", Dimension::Length),
            "'10 kg': 'kg' is a unit of mass, expected a unit of length (m, cm, mm, um, µm)");
  EXPECT_EQ(message_of("250 t", Dimension::MassRate),
            "'250 t': 't' is a unit of mass, expected a unit of mass rate (kg/s, kg/h, t/h, kg/min)");
  EXPECT_EQ(message_of("2e-5 m", Dimension::Time),
            "'2e-5 m': 'm' is a unit of length, expected a unit of time (s, ms, us, min, h)");
  EXPECT_EQ(message_of("2130 kg", Dimension::Density),
            "'2130 kg': 'kg' is a unit of mass, expected a unit of density (kg/m3, kg/m^3, g/cm3, g/cm^3, t/m3, t/m^3)");
  EXPECT_EQ(message_of("740 rad", Dimension::AngularVelocity),
            "'740 rad': 'rad' is a unit of angle, expected a unit of angular velocity (rad/s, rpm, deg/s)");
  EXPECT_EQ(message_of("0.3 mm", Dimension::Dimensionless),
            "'0.3 mm': 'mm' is a unit of length, expected a unit of a pure number (1)");
}

TEST(Units, NotANumber) {
  EXPECT_EQ(message_of("abc", Dimension::Length), "'abc' is not a number with a unit (m, cm, mm, um, µm)");
  EXPECT_EQ(message_of("mm 300", Dimension::Length), "'mm 300' is not a number with a unit (m, cm, mm, um, µm)");
  EXPECT_EQ(message_of("", Dimension::Time), "'' is not a number with a unit (s, ms, us, min, h)");
  EXPECT_EQ(message_of("x", Dimension::Dimensionless), "'x' is not a number");
  EXPECT_EQ(message_of("inf", Dimension::Length), "'inf' is not finite");
  EXPECT_EQ(message_of("nan mm", Dimension::Length), "'nan mm' is not finite");
}

TEST(Units, NamesForMessages) {
  EXPECT_STREQ(rubble::dimension_name(Dimension::MassRate), "mass rate");
  EXPECT_STREQ(rubble::dimension_name(Dimension::Dimensionless), "a pure number");
  EXPECT_STREQ(rubble::si_unit(Dimension::MassRate), "kg/s");
  EXPECT_STREQ(rubble::si_unit(Dimension::Density), "kg/m3");
  EXPECT_STREQ(rubble::si_unit(Dimension::AngularVelocity), "rad/s");
}
