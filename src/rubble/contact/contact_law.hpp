#pragma once
/// \file
/// A contact law composed at compile time from stateless sub-models in slots, as the LAMMPS
/// GRANULAR package composes its `pair_style granular` (normal, damping, tangential, rolling,
/// twisting). Each slot is a struct with a static `eval`/`apply` over the pair's parameters,
/// the contact geometry and the step; none holds state, so the law runs the same on a CPU
/// thread or a CUDA thread. The slots of rubble's laws:
///   normal     HertzNormal, ScaledHertzNormal                       (contact/normal.hpp)
///   damping    TsujiDamping, CriticalDamping                        (contact/damping.hpp)
///   tangential MindlinTangential, NoTangential                      (contact/tangential.hpp)
///   rolling    Rolling<RollingModel>                                 (contact/rolling.hpp)
///   twisting   NoTwisting                                            (contact/twisting.hpp)
/// The laws a scenario can choose are the rows of contact/law_table.hpp.
#include "rubble/contact/contact_geometry.hpp"
#include "rubble/contact/pair_params.hpp"
#include "rubble/contact/rolling.hpp"

namespace rubble {

/// What a law needs from the step besides the geometry.
struct LawStep {
  double dt = 0;        ///< time step [s]; caps of explicit dashpots use it in both modes
  /// false: evaluate only (the set-up's initial forces). The springs then neither grow by
  /// this step's motion nor are written back: the contact's history is left as it was.
  bool advance = true;
  double spring_scale = 1;      ///< factor on the elastic normal spring (ScaledHertzNormal)
  double spring_scale_rate = 0; ///< its rate d(scale)/dt [1/s]: work the growing spring takes (audit)
};

/// The per-contact history a law may update.
struct LawHistory {
  Vec3* shear = nullptr; ///< tangential spring xi [m]
  Vec3* roll = nullptr;  ///< rolling spring M_r [N m] (models with history; else null)
};

/// Results of the normal slot: the elastic force and what the other slots reuse.
struct NormalPart {
  double sqrt_rd = 0;       ///< sqrt(R* delta) [m]
  double sn = 0;            ///< normal stiffness 2 E* sqrt(R* delta) of the unscaled spring [N/m]
  double fn_el = 0;         ///< elastic normal force, scaled if the slot scales [N]
  double energy_unscaled = 0; ///< dU/d(scale): for a spring s f(delta), the energy of the unscaled spring [J]
  double energy = 0;          ///< elastic energy U of the spring as applied [J]
};

/// Damping coefficients of the normal and tangential dashpots [kg/s].
struct DampingPart {
  double eta_n = 0, eta_t = 0;
};

/// Tangential results: the force on i and the stiffness the rolling slot may need.
struct TangentialPart {
  Vec3 force;
  double st = 0;          ///< tangential stiffness [N/m]
  double energy = 0;      ///< elastic energy of the spring [J]
  double dissipation = 0; ///< power the slot dissipates [W]
};

/// The composition: normal force from the normal and damping slots (clipped at zero when the
/// pair asks for limit_damping), then the tangential slot with the Coulomb limit of that
/// force, then the rolling and twisting slots on top.
template <class Normal, class Damping, class Tangential, class RollingSlot, class Twisting> struct ContactLaw {
  using normal = Normal;
  using damping = Damping;
  using tangential = Tangential;
  using rolling = RollingSlot;
  using twisting = Twisting;

  RUBBLE_HD static ContactForces eval(const PairParams& p, const ContactGeometry& g, const LawStep& step,
                                      LawHistory h) {
    ContactForces out;
    const NormalPart np = Normal::eval(p, g, step);
    const DampingPart dp = Damping::eval(p, g, np, step);
    const double vn = dot(g.v_rel, g.n); // > 0 while approaching
    double fn = np.fn_el + dp.eta_n * vn; // repulsive magnitude, acts along -n on i
    double diss_n = dp.eta_n * vn * vn;
    if (p.limit_damping && fn < 0) { // the dashpot may not pull: the force stops at zero
      fn = 0;
      diss_n = -np.fn_el * vn;
    }
    const Vec3 vt = g.v_rel - vn * g.n;
    const TangentialPart tp = Tangential::eval(p, g, np, dp, fn, vt, step, h.shear);
    out.dissipation = diss_n + tp.dissipation;
    if (step.spring_scale_rate != 0) out.dissipation -= step.spring_scale_rate * np.energy_unscaled;
    out.normal_force = fn;
    out.energy_n = np.energy; // Hertz: 8/15 E* sqrt(R*) delta^{5/2}
    out.energy_t = tp.energy;
    if constexpr (Damping::counts_approach) out.energy_approach = vn > 0 ? 0.5 * g.m_eff * vn * vn : 0.0;
    out.force_i = tp.force - fn * g.n;
    // contact point sits at +arm_i n from i and -arm_j n from j; j feels -ft
    const Vec3 nxft = cross(g.n, tp.force);
    out.torque_i = g.arm_i * nxft;
    out.torque_j = g.arm_j * nxft;
    if constexpr (RollingSlot::has_history) {
      // evaluate-only: the rolling spring is read but not written
      Vec3 kept = h.roll ? *h.roll : Vec3{};
      RollingSlot::apply(RollingInput{p.mu_r, np.fn_el, fn, tp.st, step.advance ? step.dt : 0.0}, g,
                         step.advance ? h.roll : (h.roll ? &kept : nullptr), out);
    } else {
      RollingSlot::apply(RollingInput{p.mu_r, np.fn_el, fn, tp.st, step.dt}, g, nullptr, out);
    }
    Twisting::apply(p, g, step, out);
    return out;
  }
};

/// Scales a contact's forces and torques by s (the global damping of young fragments: the
/// contact transmits s of what the law gives, on both bodies). The dissipated power scales
/// with the forces; a growing s (rate s_rate) also does work on the stored springs, which
/// the energy audit counts: -s_rate (U_n + U_t) with the unscaled energies. The energies the
/// breakage model reads (energy_n, energy_t) are not scaled.
RUBBLE_HD void scale_contact(ContactForces& c, double s, double s_rate) {
  c.force_i = s * c.force_i;
  c.torque_i = s * c.torque_i;
  c.torque_j = s * c.torque_j;
  c.roll_i *= s;
  c.roll_j *= s;
  c.normal_force *= s;
  c.dissipation = s * c.dissipation - s_rate * (c.energy_n + c.energy_t);
}

} // namespace rubble
