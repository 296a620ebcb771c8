#pragma once
/// \file
/// The objective's confidence region from a quadratic fitted to evaluated points
/// (docs/calibration.md, "Uncertainty"). Near its minimum a smooth objective is
/// J(u) = J0 + g.(u - c) + 1/2 (u - c)^T H (u - c). The set {J <= J_min + delta} is then an
/// ellipsoid, and its extent along parameter p, the others free, is +- sqrt(2 delta (H^-1)_pp):
/// the profile half-width, which sees a valley of pairs that fit alike where a scan of one
/// parameter with the others fixed does not (that scan gives sqrt(2 delta / H_pp)).
#include <cstddef>
#include <string>
#include <vector>

namespace rubble::study {

struct QuadraticProfile {
  bool ok = false;                        ///< fitted, and H positive definite
  bool no_minimum = false;                ///< fitted, but H is not positive definite: a direction the data do not determine
  std::string note;                       ///< why not, when !ok
  std::vector<double> minimum;            ///< the model's minimum (may lie outside the points)
  std::vector<double> half_width;         ///< sqrt(2 noise (H^-1)_pp), per parameter
  std::vector<double> fixed_half_width;   ///< sqrt(2 noise / H_pp): the others held fixed
  std::vector<std::vector<double>> hessian, correlation;
  std::size_t points = 0;                 ///< points used
  double rms_residual = 0;                ///< of the fit, in objective units
  double noise = 0;                       ///< the noise the half-widths are for: max(delta, 2 rms_residual)
};

/// Least-squares quadratic through `points` (each of dimension n) with objective values `f`,
/// using the `max_points` points nearest to `centre` (all when fewer; at least the
/// (n+1)(n+2)/2 coefficients plus one are needed). `delta`: the objective's noise level as the
/// targets' uncertainties give it. Points that scatter about the fit by more (a stand with
/// chaotic outcomes) show noise of their own: the region is drawn for max(delta, 2 rms residual).
QuadraticProfile fit_quadratic_profile(const std::vector<std::vector<double>>& points, const std::vector<double>& f,
                                       const std::vector<double>& centre, double delta, std::size_t max_points);

} // namespace rubble::study
