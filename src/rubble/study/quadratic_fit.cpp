#include "rubble/study/quadratic_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rubble::study {

namespace {

/// Solves A x = b in place by Gaussian elimination with partial pivoting; false when A is
/// singular to working precision (relative to its largest pivot).
bool solve(std::vector<std::vector<double>> A, std::vector<double>& b) {
  const std::size_t n = b.size();
  double scale = 0;
  for (const auto& row : A)
    for (double v : row) scale = std::max(scale, std::fabs(v));
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
    if (!(std::fabs(A[piv][c]) > 1e-12 * scale)) return false;
    std::swap(A[c], A[piv]);
    std::swap(b[c], b[piv]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double m = A[r][c] / A[c][c];
      for (std::size_t k = c; k < n; ++k) A[r][k] -= m * A[c][k];
      b[r] -= m * b[c];
    }
  }
  for (std::size_t c = n; c-- > 0;) {
    double s = b[c];
    for (std::size_t k = c + 1; k < n; ++k) s -= A[c][k] * b[k];
    b[c] = s / A[c][c];
  }
  return true;
}

} // namespace

QuadraticProfile fit_quadratic_profile(const std::vector<std::vector<double>>& points, const std::vector<double>& f,
                                       const std::vector<double>& centre, double delta, std::size_t max_points) {
  QuadraticProfile q;
  const std::size_t n = centre.size();
  const std::size_t ncoef = 1 + n + n * (n + 1) / 2;
  // the nearest points to the centre
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  auto dist2 = [&](std::size_t k) {
    double s = 0;
    for (std::size_t p = 0; p < n; ++p) s += (points[k][p] - centre[p]) * (points[k][p] - centre[p]);
    return s;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return dist2(a) < dist2(b); });
  order.resize(std::min(order.size(), std::max(max_points, ncoef + 1)));
  q.points = order.size();
  if (order.size() < ncoef + 1) {
    q.note = "too few evaluated points for a quadratic";
    return q;
  }
  // basis about the centre: 1, d_p, d_p d_r (p <= r)
  auto basis = [&](const std::vector<double>& x) {
    std::vector<double> phi{1.0};
    for (std::size_t p = 0; p < n; ++p) phi.push_back(x[p] - centre[p]);
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t r = p; r < n; ++r) phi.push_back((x[p] - centre[p]) * (x[r] - centre[r]));
    return phi;
  };
  std::vector<std::vector<double>> A(ncoef, std::vector<double>(ncoef, 0.0));
  std::vector<double> b(ncoef, 0.0);
  for (std::size_t k : order) {
    const auto phi = basis(points[k]);
    for (std::size_t i = 0; i < ncoef; ++i) {
      b[i] += phi[i] * f[k];
      for (std::size_t j = 0; j < ncoef; ++j) A[i][j] += phi[i] * phi[j];
    }
  }
  std::vector<double> coef = b;
  if (!solve(A, coef)) {
    q.note = "the evaluated points do not determine a quadratic (too few directions)";
    return q;
  }
  double ss = 0;
  for (std::size_t k : order) {
    const auto phi = basis(points[k]);
    double v = 0;
    for (std::size_t i = 0; i < ncoef; ++i) v += coef[i] * phi[i];
    ss += (v - f[k]) * (v - f[k]);
  }
  q.rms_residual = std::sqrt(ss / static_cast<double>(order.size()));
  q.noise = std::max(delta, 2 * q.rms_residual);
  // Hessian: d_p^2 carries H_pp / 2, d_p d_r (p < r) carries H_pr
  q.hessian.assign(n, std::vector<double>(n, 0.0));
  std::size_t idx = 1 + n;
  for (std::size_t p = 0; p < n; ++p)
    for (std::size_t r = p; r < n; ++r, ++idx) {
      if (p == r) q.hessian[p][p] = 2 * coef[idx];
      else q.hessian[p][r] = q.hessian[r][p] = coef[idx];
    }
  // positive definite: Cholesky
  std::vector<std::vector<double>> L(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j <= i; ++j) {
      double s = q.hessian[i][j];
      for (std::size_t k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j) {
        if (!(s > 0)) {
          q.no_minimum = true;
          q.note = "the fitted quadratic has no minimum (a flat or curved-down direction: a parameter combination "
                   "the targets do not determine)";
          return q;
        }
        L[i][i] = std::sqrt(s);
      } else {
        L[i][j] = s / L[j][j];
      }
    }
  // H^-1 column by column, and the model's minimum c - H^-1 g
  std::vector<std::vector<double>> Hinv(n, std::vector<double>(n, 0.0));
  for (std::size_t c = 0; c < n; ++c) {
    std::vector<double> e(n, 0.0);
    e[c] = 1.0;
    if (!solve(q.hessian, e)) {
      q.note = "singular Hessian";
      return q;
    }
    for (std::size_t r = 0; r < n; ++r) Hinv[r][c] = e[r];
  }
  q.minimum = centre;
  for (std::size_t p = 0; p < n; ++p)
    for (std::size_t r = 0; r < n; ++r) q.minimum[p] -= Hinv[p][r] * coef[1 + r];
  q.correlation.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t p = 0; p < n; ++p) {
    q.half_width.push_back(std::sqrt(2 * q.noise * Hinv[p][p]));
    q.fixed_half_width.push_back(std::sqrt(2 * q.noise / q.hessian[p][p]));
    for (std::size_t r = 0; r < n; ++r) q.correlation[p][r] = Hinv[p][r] / std::sqrt(Hinv[p][p] * Hinv[r][r]);
  }
  q.ok = true;
  return q;
}

} // namespace rubble::study
