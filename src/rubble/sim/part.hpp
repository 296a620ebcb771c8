#pragma once
/// \file
/// Machine parts: rigid sets of wall triangles that move. A part either follows prescribed
/// motion laws (a rotor, a swinging jaw, a gate) or is a hinged body (a hammer) that swings
/// freely about a pin riding on another part, driven by contact torques, gravity and the
/// carrier's motion. Part 0 is the fixed world (planes, static meshes).
#include <limits>
#include <string>
#include <vector>

#include "rubble/geometry/motion.hpp"

namespace rubble {

/// A rigid body on a frictionless pin. All vectors at the rest pose, in world coordinates.
struct HingeSpec {
  std::uint32_t carrier = 0; ///< part the pin rides on (0: the fixed world); added earlier
  Vec3 pin;                  ///< a point on the pin axis [m]
  Vec3 axis{0, 0, 1};        ///< pin axis (normalised on input)
  double mass = 0;           ///< [kg]
  Vec3 centroid;             ///< centre of mass [m]
  Mat3 inertia;              ///< about the centre of mass, world axes [kg m^2]
  double angle_min = -std::numeric_limits<double>::infinity(); ///< stop, from the rest pose [rad]
  double angle_max = std::numeric_limits<double>::infinity();
  double stop_restitution = 0; ///< angular rate kept (reversed) when a stop is hit
  double damping = 0;          ///< viscous pin friction: torque -damping x (rate relative to the carrier) [N m s]
  double angle0 = 0, rate0 = 0; ///< initial angle [rad] and rate [rad/s] relative to the carrier
};

struct Part {
  std::string name;
  std::vector<MotionLaw> motion; ///< prescribed; empty for the world and for hinged parts
  bool hinged = false;
  HingeSpec hinge;
  double theta = 0, theta_dot = 0, theta_ddot = 0; ///< hinge angle relative to the carrier
  double pin_inertia = 0; ///< hinged: moment of inertia about the pin axis at the last force evaluation
  RigidState pose;     ///< now
  RigidState at_build; ///< at the last wall-list build (the rebuild criterion)
  Vec3 centre;         ///< rest-frame bounding sphere of its triangles (from the wall index)
  double radius = 0;
  bool moving = false; ///< prescribed non-static motion, or hinged

  // measured at the last force evaluation: contact forces of the particles on the part
  Vec3 force;    ///< [N]
  Vec3 torque;   ///< about the world origin [N m]
  double power = 0;      ///< drive power: power the part delivers to particles, -(F.v + tau_d.w) [W]
  double energy = 0;     ///< drive work since t = 0 [J]; a hinged part adds the change of its own
                         ///< mechanical energy, which its pin takes from the carrier
  double mech_energy = 0; ///< hinged: kinetic + potential energy of the body [J]
};

/// What a checkpoint keeps of a part (rubble/io/archive.hpp): the hinge state, the measured
/// values and the pose of the last wall build; the rest comes from the scenario and the laws.
template <class Archive> void serialize(Archive& ar, Part& p) {
  ar(p.theta, p.theta_dot, p.theta_ddot, p.pin_inertia, p.energy, p.mech_energy, p.force, p.torque, p.power);
  for (double& a : p.at_build.rot.a) ar(a);
  ar(p.at_build.d);
}

/// Per triangle, accumulated over the run (when wear is enabled).
struct TriangleWear {
  double normal_energy = 0; ///< sum |F_n . v_n| dt [J] (EDEM "relative wear", normal)
  double shear_energy = 0;  ///< sum |F_t . v_t| dt [J] (tangential)
  double volume = 0;        ///< Archard: sum k |F_n| |v_t| dt [m^3]
};

template <class Archive> void serialize(Archive& ar, TriangleWear& t) { ar(t.normal_energy, t.shear_energy, t.volume); }

} // namespace rubble
