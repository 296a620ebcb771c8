#pragma once
/// \file
/// Twisting slot (contact/contact_law.hpp): the torque about the normal from spin on the spot.
///   NoTwisting  none, as EDEM's Hertz-Mindlin: a body's torsion is resisted only by what the
///               rolling slot keeps of it (cdt_edem and cdt_relative keep the normal part of
///               their torque; cdt_liggghts and epsd2 remove it). A twisting model (LAMMPS
///               `twisting marshall` or `sds`) would be one more struct here with its table row.
#include <string_view>

#include "rubble/contact/contact_law.hpp"

namespace rubble {

struct NoTwisting {
  static constexpr std::string_view name = "none";
  RUBBLE_HD static void apply(const PairParams&, const ContactGeometry&, const LawStep&, ContactForces&) {}
};

} // namespace rubble
