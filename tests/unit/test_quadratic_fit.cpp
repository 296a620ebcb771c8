// The calibration's confidence region from a fitted quadratic (rubble/study/quadratic_fit.hpp),
// against closed forms: for J = J0 + 1/2 d^T H d the region J <= J0 + delta reaches
// +- sqrt(2 delta (H^-1)_pp) along parameter p with the others free, and +- sqrt(2 delta / H_pp)
// with them fixed.
#include <gtest/gtest.h>

#include <cmath>

#include "rubble/study/quadratic_fit.hpp"

using rubble::study::fit_quadratic_profile;

namespace {

struct Cloud {
  std::vector<std::vector<double>> x;
  std::vector<double> f;
};

// J = 1 + 1/2 (d^T H d) + noise, d = u - (0.6, 0.4), H = [[4, 3], [3, 4]], on a 5 x 5 grid of step h
Cloud correlated_valley(double h, double noise) {
  Cloud c;
  int k = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j, ++k) {
      const double d1 = i * h, d2 = j * h;
      c.x.push_back({0.6 + d1, 0.4 + d2});
      // a fixed, sign-alternating perturbation: reproducible "noise" of amplitude `noise`
      const double e = noise * ((k * 7919) % 13 - 6) / 6.0;
      c.f.push_back(1.0 + 0.5 * (4 * d1 * d1 + 6 * d1 * d2 + 4 * d2 * d2) + e);
    }
  return c;
}

} // namespace

TEST(QuadraticFit, ExactQuadraticGivesTheClosedFormRegion) {
  const Cloud c = correlated_valley(0.05, 0.0);
  const double delta = 0.01;
  const auto q = fit_quadratic_profile(c.x, c.f, {0.6, 0.4}, delta, 25);
  ASSERT_TRUE(q.ok) << q.note;
  // H^-1 = [[4, -3], [-3, 4]] / 7
  const double free_hw = std::sqrt(2 * delta * 4.0 / 7.0), fixed_hw = std::sqrt(2 * delta / 4.0);
  for (int p = 0; p < 2; ++p) {
    EXPECT_NEAR(q.half_width[p], free_hw, 1e-9);
    EXPECT_NEAR(q.fixed_half_width[p], fixed_hw, 1e-9);
  }
  EXPECT_NEAR(q.correlation[0][1], -0.75, 1e-9);
  EXPECT_NEAR(q.hessian[0][1], 3.0, 1e-9);
  EXPECT_NEAR(q.minimum[0], 0.6, 1e-9);
  EXPECT_NEAR(q.minimum[1], 0.4, 1e-9);
  EXPECT_LT(q.rms_residual, 1e-12);
  // the valley makes the free extent 1.51x the one a one-at-a-time scan would report
  EXPECT_GT(q.half_width[0] / q.fixed_half_width[0], 1.5);
}

TEST(QuadraticFit, NoiseSmallAgainstTheCurvatureMovesTheRegionLittle) {
  // noise of 1e-4 on objective rises of ~0.005-0.1 over the grid: the Hessian within a few %,
  // so the half-width (its inverse square root) within 5 %
  const Cloud c = correlated_valley(0.05, 1e-4);
  const auto q = fit_quadratic_profile(c.x, c.f, {0.6, 0.4}, 0.01, 25);
  ASSERT_TRUE(q.ok) << q.note;
  const double free_hw = std::sqrt(2 * 0.01 * 4.0 / 7.0);
  for (int p = 0; p < 2; ++p) EXPECT_NEAR(q.half_width[p], free_hw, 0.05 * free_hw);
}

TEST(QuadraticFit, AValleyWithoutMinimumIsReportedAsNotDetermined) {
  // J depends on u1 + u2 only: no minimum along u1 - u2
  std::vector<std::vector<double>> x;
  std::vector<double> f;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j) {
      const double u1 = 0.5 + 0.05 * i, u2 = 0.5 + 0.05 * j;
      x.push_back({u1, u2});
      f.push_back((u1 + u2 - 1.0) * (u1 + u2 - 1.0) - 1e-6 * (u1 - u2) * (u1 - u2));
    }
  const auto q = fit_quadratic_profile(x, f, {0.5, 0.5}, 0.01, 25);
  EXPECT_FALSE(q.ok);
  EXPECT_TRUE(q.no_minimum);
  EXPECT_NE(q.note.find("no minimum"), std::string::npos) << q.note;
}

TEST(QuadraticFit, PointsOnOneLineCannotDetermineTheCrossTerm) {
  std::vector<std::vector<double>> x;
  std::vector<double> f;
  for (int i = -4; i <= 4; ++i) {
    x.push_back({0.5 + 0.05 * i, 0.5});
    f.push_back(0.05 * i * 0.05 * i);
  }
  const auto q = fit_quadratic_profile(x, f, {0.5, 0.5}, 0.01, 25);
  EXPECT_FALSE(q.ok);
  EXPECT_NE(q.note.find("do not determine"), std::string::npos) << q.note;
}
