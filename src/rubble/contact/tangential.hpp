#pragma once
/// \file
/// Tangential slot (contact/contact_law.hpp).
///   MindlinTangential  Mindlin's no-slip stiffness St = 8 G* sqrt(R* delta) on an incremental
///                      spring xi += v_t dt, turned into the current tangent plane every step,
///                      with the damping slot's dashpot: Ft = -St xi - eta_t v_t, limited by
///                      Coulomb |Ft| <= mu_s |Fn|. At the limit the spring is reset to the value
///                      that gives exactly the limited force, xi = -(Ft + eta_t v_t)/St, as
///                      LAMMPS `mindlin` does, so it never stores more than friction transmits.
///                      Mindlin & Deresiewicz 1953; EDEM's Hertz-Mindlin (no-slip).
///   NoTangential       no tangential force (young sibling fragments).
#include <cmath>
#include <string_view>

#include "rubble/contact/contact_law.hpp"

namespace rubble {

struct MindlinTangential {
  static constexpr std::string_view name = "mindlin";
  /// S_t = 8 G* sqrt(R* delta) [N/m]
  RUBBLE_HD static double stiffness(const PairParams& p, double sqrt_rd) { return 8.0 * p.g_eff * sqrt_rd; }
  RUBBLE_HD static TangentialPart eval(const PairParams& p, const ContactGeometry& g, const NormalPart& n,
                                       const DampingPart& d, double fn, Vec3 vt, const LawStep& step,
                                       Vec3* shear) {
    TangentialPart out;
    out.st = stiffness(p, n.sqrt_rd);
    Vec3 xi = rotate_into_plane(*shear, g.n);
    if (step.advance) xi += step.dt * vt;
    Vec3 ft = (-out.st) * xi - d.eta_t * vt;
    const double ft_max = p.mu_s * std::fabs(fn);
    const double ft2 = norm2(ft);
    // dissipated power: the dashpot while sticking, the Coulomb force on the slip while
    // sliding (an estimate when sliding: the spring reset to the Coulomb limit changes the
    // stored energy, which this does not follow)
    out.dissipation = d.eta_t * norm2(vt);
    if (ft2 > ft_max * ft_max) {
      ft = (ft_max / std::sqrt(ft2)) * ft;
      xi = (-1.0 / out.st) * (ft + d.eta_t * vt);
      out.dissipation = -dot(ft, vt);
    }
    if (step.advance) *shear = xi;
    out.force = ft;
    out.energy = 0.5 * out.st * norm2(xi);
    return out;
  }
};

struct NoTangential {
  static constexpr std::string_view name = "none";
  RUBBLE_HD static TangentialPart eval(const PairParams&, const ContactGeometry&, const NormalPart&,
                                       const DampingPart&, double, Vec3, const LawStep&, Vec3*) {
    return {};
  }
};

} // namespace rubble
