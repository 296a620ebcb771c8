// The Hertz-Mindlin contact law on single contacts: normal force and damping values,
// pair symmetry, torque relations and angular momentum balance, the Coulomb limit of the
// tangential spring, and the rolling-resistance models (three constant-torque forms and epsd2). All comparisons are against
// closed forms evaluated here; tolerances are round-off level (1e-12 relative) unless noted.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/contact/contact_geometry.hpp"
#include "rubble/contact/hertz_mindlin.hpp"
#include "rubble/contact/pair_params.hpp"
#include "rubble/contact/sibling.hpp"
#include "rubble/core/random.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

constexpr double kE = 7e10, kNu = 0.25; // both bodies
constexpr double kDt = 1e-7;

double rel_vec(Vec3 a, Vec3 b, double scale) { return norm(a - b) / scale; }

struct Body {
  Vec3 x, v, w;
  double r, m;
};

ContactGeometry pair_geometry(const Body& i, const Body& j) {
  ContactGeometry g;
  EXPECT_TRUE(sphere_sphere_geometry(i.x, j.x, i.v, j.v, i.w, j.w, i.r, j.r, i.m, j.m, g));
  return g;
}

/// Geometry of sphere i against the fixed plane z = 0 (normal +z), as the simulation builds it.
ContactGeometry wall_geometry(const Body& i) {
  ContactGeometry g;
  sphere_wall_geometry({0, 0, -1}, i.x.z, i.v, i.w, i.r, i.m, false, {}, {}, g);
  return g;
}

/// Random touching pair: overlap 0.1-1 % of the smaller radius, random velocities and spins.
std::pair<Body, Body> random_pair(std::uint64_t k) {
  const CounterRng rng(31, k);
  double u[4], a[4], b[4];
  rng.uniform4(0, u);
  rng.uniform4(1, a);
  rng.uniform4(2, b);
  Body i, j;
  i.r = 1e-3 * (1 + 3 * u[0]);
  j.r = 1e-3 * (1 + 3 * u[1]);
  i.m = 2500 * 4.18879 * i.r * i.r * i.r;
  j.m = 2500 * 4.18879 * j.r * j.r * j.r;
  Vec3 dir{a[0] - 0.5, a[1] - 0.5, a[2] - 0.5};
  dir = (1.0 / norm(dir)) * dir;
  const double overlap = std::min(i.r, j.r) * (1e-3 + 9e-3 * u[2]);
  i.x = {0.01 * b[0], 0.02 * b[1], -0.01 * b[2]};
  j.x = i.x + (i.r + j.r - overlap) * dir;
  i.v = {a[3] - 0.5, b[3] - 0.5, u[3] - 0.5};
  j.v = {b[0] - 0.5, a[1] - 0.5, b[2] - 0.5};
  i.w = 100.0 * Vec3{a[2] - 0.5, b[1] - 0.5, a[0] - 0.5};
  j.w = 100.0 * Vec3{u[0] - 0.5, a[3] - 0.5, b[3] - 0.5};
  return {i, j};
}

TEST(ContactLaw, NormalForceIsHertzWithTsujiDamping) {
  const double e = 0.5;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, e, 0.3, 0.0);
  Body i{{0, 0, 0}, {}, {}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  const double delta = 5e-6;
  j.x = {i.r + j.r - delta, 0, 0};
  const double e_star = test::hertz_e_star(kE, kNu, kE, kNu);
  const double r_star = i.r * j.r / (i.r + j.r), m_star = i.m * j.m / (i.m + j.m);
  const double fn_hertz = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(delta, 1.5);
  {
    // static: Fn = 4/3 E* sqrt(R*) delta^{3/2}, repulsive (along -n on i), no tangential part
    Vec3 shear;
    const auto f = hertz_mindlin<RollingModel::None>(p, pair_geometry(i, j), kDt, shear, nullptr);
    EXPECT_LT(test::rel_err(f.normal_force, fn_hertz), 1e-13);
    EXPECT_LT(rel_vec(f.force_i, Vec3{-fn_hertz, 0, 0}, fn_hertz), 1e-13);
    EXPECT_EQ(norm(f.torque_i), 0.0);
  }
  // approaching at vn: Fn = Fn_el + 2 sqrt(5/6) |beta| sqrt(Sn m*) vn, Sn = 2 E* sqrt(R* delta)
  const double beta = std::log(e) / std::sqrt(std::log(e) * std::log(e) + M_PI * M_PI);
  const double sn = 2 * e_star * std::sqrt(r_star * delta);
  for (double vn : {0.3, -0.3, -30.0}) {
    i.v = {vn, 0, 0};
    Vec3 shear;
    const auto f = hertz_mindlin<RollingModel::None>(p, pair_geometry(i, j), kDt, shear, nullptr);
    const double want = fn_hertz - 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(sn * m_star) * vn;
    EXPECT_LT(std::fabs(f.normal_force - want), 1e-13 * std::fabs(want)) << "vn = " << vn;
    EXPECT_LT(rel_vec(f.force_i, Vec3{-want, 0, 0}, std::fabs(want)), 1e-13);
  }
  // documented choice: the normal force is not clipped at zero; a fast separation at small
  // overlap gives an attractive force (this keeps the restitution exactly e)
  i.v = {-30.0, 0, 0};
  Vec3 shear;
  EXPECT_LT(hertz_mindlin<RollingModel::None>(p, pair_geometry(i, j), kDt, shear, nullptr).normal_force, 0.0);
}

TEST(ContactLaw, LimitDampingKeepsTheNormalForceRepulsive) {
  // the geometry of NormalForceIsHertzWithTsujiDamping: at vn = -30 m/s (separating fast at
  // a small overlap) the unclipped force is attractive; with limit_damping it is exactly 0,
  // and so is the Coulomb limit of the tangential force. While approaching, or separating
  // slowly enough that the force stays repulsive, the two agree bit for bit.
  PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.3, 0.0);
  PairParams lim = p;
  lim.limit_damping = true;
  Body i{{0, 0, 0}, {}, {}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  j.x = {i.r + j.r - 5e-6, 0, 0};
  for (double vn : {0.3, -0.3}) {
    i.v = {vn, 0.1, 0};
    Vec3 s1, s2;
    const auto a = hertz_mindlin<RollingModel::None>(p, pair_geometry(i, j), kDt, s1, nullptr);
    const auto b = hertz_mindlin<RollingModel::None>(lim, pair_geometry(i, j), kDt, s2, nullptr);
    ASSERT_GT(a.normal_force, 0.0);
    EXPECT_EQ(a.normal_force, b.normal_force) << vn;
    EXPECT_EQ(norm(a.force_i - b.force_i), 0.0) << vn;
  }
  i.v = {-30.0, 0.1, 0};
  Vec3 s1, s2;
  const auto a = hertz_mindlin<RollingModel::None>(p, pair_geometry(i, j), kDt, s1, nullptr);
  const auto b = hertz_mindlin<RollingModel::None>(lim, pair_geometry(i, j), kDt, s2, nullptr);
  EXPECT_LT(a.normal_force, 0.0);
  EXPECT_EQ(b.normal_force, 0.0);
  EXPECT_EQ(norm(b.force_i), 0.0);
  // the dashpot then dissipates what cancels the spring: -Fn_el v_n (positive: v_n < 0)
  const double fn_el = 4.0 / 3.0 * test::hertz_e_star(kE, kNu, kE, kNu) * std::sqrt(1.2e-3) * std::pow(5e-6, 1.5);
  EXPECT_LT(test::rel_err(b.dissipation, fn_el * 30.0), 1e-12);
}

TEST(ContactLaw, SiblingLawDissipatesItsDashpotLessTheWorkOfTheGrowingSpring) {
  // SiblingLaw: spring scale s, critically damped normal motion eta = min(2 sqrt(Sn m*),
  // m*/(2 dt)), no tangential force. Its dissipated power is eta v_n^2 less s' U_n, U_n the
  // energy of the unscaled spring (8/15 E* sqrt(R*) delta^{5/2}): the rising spring stores
  // energy no body paid for. Round-off tolerance.
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.3, 0.0);
  Body i{{0, 0, 0}, {0.2, 0.3, 0}, {0, 0, 50}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  const double delta = 5e-6, s = 0.25, rate = 2.0;
  j.x = {i.r + j.r - delta, 0, 0};
  const ContactGeometry g = pair_geometry(i, j);
  const double e_star = test::hertz_e_star(kE, kNu, kE, kNu);
  const double sn = 2 * e_star * std::sqrt(g.r_eff * delta);
  const double un = 8.0 / 15.0 * e_star * std::sqrt(g.r_eff) * std::pow(delta, 2.5);
  // the critical value, then the cap m*/(2 dt) (at a step where the spring's own cap,
  // m*/(4 dt^2) on s Sn, does not bind: tested below)
  for (double dt : {1e-9, 0.5 * std::sqrt(g.m_eff / sn)}) {
    const double eta = std::min(2 * std::sqrt(sn * g.m_eff), 0.5 * g.m_eff / dt);
    const auto f = sibling_contact(p, g, s, dt, rate);
    const double vn = 0.2;
    EXPECT_LT(test::rel_err(f.normal_force, s * (2.0 / 3.0) * sn * delta + eta * vn), 1e-12) << dt;
    EXPECT_LT(std::fabs(f.dissipation - (eta * vn * vn - rate * un)), 1e-12 * eta * vn * vn) << dt;
    EXPECT_LT(test::rel_err(f.energy_n, s * un), 1e-12);
    EXPECT_EQ(norm(f.torque_i), 0.0); // no tangential or rolling force
    EXPECT_EQ(f.energy_approach, 0.0);
  }
  // the global damping of young fragments: every force and torque and the dissipation scale by
  // s; the rising factor takes s' (U_n + U_t)
  Vec3 shear{0, 1e-7, 0};
  ContactForces c = hertz_mindlin<RollingModel::None>(p, g, kDt, shear, nullptr);
  const ContactForces full = c;
  scale_contact(c, s, rate);
  EXPECT_LT(rel_vec(c.force_i, s * full.force_i, norm(full.force_i)), 1e-15);
  EXPECT_LT(rel_vec(c.torque_i, s * full.torque_i, norm(full.torque_i)), 1e-15);
  EXPECT_LT(std::fabs(c.dissipation - (s * full.dissipation - rate * (full.energy_n + full.energy_t))),
            1e-12 * std::fabs(full.dissipation));
}

TEST(ContactLaw, SiblingSpringStiffnessIsCappedForTheStepAndKeepsItsPotential) {
  // Beyond the overlap delta_c where s 2 E* sqrt(R* delta_c) = m*/(4 dt^2) the sibling spring goes
  // on linearly with that slope. Checked by central differences (relative truncation error
  // ~ (h/delta)^2 = 1e-8 away from the kink; tolerance 1e-6): the tangent stiffness is the
  // Hertz one below delta_c and the cap above; the energy is the force's potential, and its
  // derivative in s is the energy_unscaled the audit multiplies by s'.
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.3, 0.0);
  Body i{{0, 0, 0}, {}, {}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  j.x = {i.r + j.r - 1e-5, 0, 0};
  const ContactGeometry g0 = pair_geometry(i, j);
  const double e_star = test::hertz_e_star(kE, kNu, kE, kNu), s = 0.4;
  const double dt = 2e-6;
  const double k_cap = 0.25 * g0.m_eff / (dt * dt);
  const double dc = std::pow(k_cap / (2 * s * e_star), 2) / g0.r_eff;
  ASSERT_GT(dc, 1e-8);
  ASSERT_LT(dc, 1e-4);
  auto at = [&](double delta, double scale) {
    ContactGeometry g = g0;
    g.overlap = delta;
    g.v_rel = {};
    LawStep st{dt};
    st.spring_scale = scale;
    return ScaledHertzNormal::eval(p, g, st);
  };
  for (double delta : {0.3 * dc, 0.9 * dc, 1.5 * dc, 10 * dc, 300 * dc}) {
    const double h = 1e-4 * delta;
    const auto n = at(delta, s), up = at(delta + h, s), dn = at(delta - h, s);
    const double k = (up.fn_el - dn.fn_el) / (2 * h);
    const double k_hertz = s * 2 * e_star * std::sqrt(g0.r_eff * delta);
    EXPECT_LT(test::rel_err(k, delta < dc ? k_hertz : k_cap), 1e-6) << delta / dc;
    EXPECT_LT(test::rel_err((up.energy - dn.energy) / (2 * h), n.fn_el), 1e-6) << delta / dc;
    const double hs = 1e-4 * s;
    EXPECT_LT(test::rel_err((at(delta, s + hs).energy - at(delta, s - hs).energy) / (2 * hs), n.energy_unscaled), 1e-6)
        << delta / dc;
  }
  // continuous at delta_c
  EXPECT_LT(test::rel_err(at(dc * (1 + 1e-12), s).fn_el, at(dc * (1 - 1e-12), s).fn_el), 1e-9);
  // the capped force in closed form; none without a step (the set-up's evaluation)
  EXPECT_LT(test::rel_err(at(300 * dc, s).fn_el,
                          s * 4.0 / 3.0 * e_star * std::sqrt(g0.r_eff) * std::pow(dc, 1.5) + k_cap * 299 * dc), 1e-12);
  LawStep free{0};
  free.spring_scale = s;
  ContactGeometry g = g0;
  g.overlap = 300 * dc;
  EXPECT_LT(test::rel_err(ScaledHertzNormal::eval(p, g, free).fn_el,
                          s * 4.0 / 3.0 * e_star * std::sqrt(g0.r_eff) * std::pow(300 * dc, 1.5)), 1e-12);
}

TEST(ContactLaw, SiblingPairPackedOverlappingRelaxesWithoutGainingEnergyAtACoarseStep) {
  // Two 3 mm fragments of Table 4's dolomite born overlapping by half a radius, full spring
  // (s = 1): the Hertz stiffness there gives omega dt = 3.7 at dt = 5e-5 s, where velocity
  // Verlet with the uncapped spring blows up (measured: the kinetic energy then exceeds the
  // stored energy many times). With the cap the pair separates and its kinetic energy stays
  // below the spring energy it started with (critical damping takes most of it).
  const double E = 1.38e8, nu = 0.25, r = 1.5e-3, rho = 2800, dt = 5e-5;
  const double m = rho * 4.18879 * r * r * r;
  const PairParams p = make_pair_params(E, nu, E, nu, 0.5, 0.0, 0.0);
  double x = 2 * r - 0.5 * r, v = 0; // centre distance and its rate
  auto force = [&](double dist, double rate, double& energy) {
    ContactGeometry g;
    g.overlap = 2 * r - dist;
    g.r_eff = 0.5 * r;
    g.m_eff = 0.5 * m;
    g.n = {1, 0, 0};
    g.v_rel = {-rate, 0, 0}; // approaching when the distance falls
    if (g.overlap <= 0) {
      energy = 0;
      return 0.0;
    }
    const auto c = sibling_contact(p, g, 1.0, dt);
    energy = c.energy_n;
    return c.normal_force; // repulsive: pushes the distance up
  };
  const double e_star = test::hertz_e_star(E, nu, E, nu);
  const double omega_dt = std::sqrt(2 * e_star * std::sqrt(0.5 * r * 0.5 * r) / (0.5 * m)) * dt;
  ASSERT_GT(omega_dt, 3.0);
  double u0 = 0;
  double f = force(x, v, u0);
  const double inv = 2.0 / m; // the distance's reduced inverse mass for two equal bodies
  double ke_max = 0;
  for (int k = 0; k < 2000; ++k) {
    v += 0.5 * dt * inv * f;
    x += dt * v;
    double u = 0;
    f = force(x, v, u);
    v += 0.5 * dt * inv * f;
    ke_max = std::max(ke_max, 0.25 * m * v * v);
  }
  EXPECT_GT(x, 2 * r);            // separated
  EXPECT_LT(ke_max, u0);          // never more kinetic energy than the overlap stored
  EXPECT_GT(ke_max, 1e-6 * u0);   // and it did push them apart
}

TEST(ContactLaw, ElasticEnergyIsThePotentialOfTheHertzForce) {
  // 8/15 E* sqrt(R*) delta^{5/2}; dE/ddelta = Fn checked by a central difference (relative
  // truncation error ~ (h/delta)^2 = 1e-8; tolerance 1e-6)
  const PairParams p = make_pair_params(kE, kNu, 2e11, 0.3, 1.0, 0.0, 0.0);
  ContactGeometry g;
  g.r_eff = 1.5e-3;
  const double e_star = test::hertz_e_star(kE, kNu, 2e11, 0.3);
  for (double delta : {1e-7, 1e-6, 1e-5}) {
    g.overlap = delta;
    EXPECT_LT(test::rel_err(hertz_normal_energy(p, g), 8.0 / 15.0 * e_star * std::sqrt(g.r_eff) * std::pow(delta, 2.5)),
              1e-14);
    const double h = 1e-4 * delta;
    g.overlap = delta + h;
    const double ep = hertz_normal_energy(p, g);
    g.overlap = delta - h;
    const double em = hertz_normal_energy(p, g);
    const double fn = 4.0 / 3.0 * e_star * std::sqrt(g.r_eff) * std::pow(delta, 1.5);
    EXPECT_LT(test::rel_err((ep - em) / (2 * h), fn), 1e-6);
  }
}

template <RollingModel RM> void check_pair_symmetry() {
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.4, 0.5, 0.3);
  for (std::uint64_t k = 0; k < 50; ++k) {
    auto [i, j] = random_pair(k);
    const ContactGeometry gij = pair_geometry(i, j), gji = pair_geometry(j, i);
    // the same contact seen from either side; histories built up over a few steps
    Vec3 s_ij, s_ji, r_ij, r_ji;
    ContactForces fij, fji;
    for (int step = 0; step < 5; ++step) {
      fij = hertz_mindlin<RM>(p, gij, kDt, s_ij, &r_ij);
      fji = hertz_mindlin<RM>(p, gji, kDt, s_ji, &r_ji);
    }
    const double fs = norm(fij.force_i), ts = norm(fij.torque_i) + norm(fij.torque_j) + 1e-30;
    // force on j (= -force_i of the ij evaluation) equals the force on j from j's side
    EXPECT_LT(rel_vec(fji.force_i, -1.0 * fij.force_i, fs), 1e-12) << "pair " << k;
    EXPECT_LT(rel_vec(fji.torque_i, fij.torque_j, ts), 1e-12) << "pair " << k;
    EXPECT_LT(rel_vec(fji.torque_j, fij.torque_i, ts), 1e-12) << "pair " << k;
    EXPECT_LT(std::fabs(fji.normal_force - fij.normal_force), 1e-12 * std::fabs(fij.normal_force));
    // histories are seen from the owner: they flip sign with the side
    EXPECT_LT(rel_vec(s_ji, -1.0 * s_ij, norm(s_ij) + 1e-30), 1e-12);
    if (RM == RollingModel::Epsd) {
      EXPECT_LT(rel_vec(r_ji, -1.0 * r_ij, norm(r_ij) + 1e-30), 1e-12);
    }
  }
}

TEST(ContactLaw, PairSymmetryNoRolling) { check_pair_symmetry<RollingModel::None>(); }
TEST(ContactLaw, PairSymmetryCdtEdem) { check_pair_symmetry<RollingModel::CdtEdem>(); }
TEST(ContactLaw, PairSymmetryCdtLiggghts) { check_pair_symmetry<RollingModel::CdtLiggghts>(); }
TEST(ContactLaw, PairSymmetryCdtRelative) { check_pair_symmetry<RollingModel::CdtRelative>(); }
TEST(ContactLaw, PairSymmetryEpsd) { check_pair_symmetry<RollingModel::Epsd>(); }

// Torques: tau_i = arm_i n x F_t and tau_j = arm_j n x F_t (the contact point is at
// +arm_i n from i and -arm_j n from j, with arm = R - delta/2), so with the pair forces +F, -F
// the angular momentum about any origin is conserved: x_i x F + x_j x (-F) + tau_i + tau_j = 0.
// EPSD adds +M to i and -M to j and keeps the balance.
template <RollingModel RM> void check_angular_balance() {
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.4, 0.5, 0.3);
  for (std::uint64_t k = 0; k < 50; ++k) {
    auto [i, j] = random_pair(k);
    const ContactGeometry g = pair_geometry(i, j);
    Vec3 s, r;
    ContactForces f;
    for (int step = 0; step < 5; ++step) f = hertz_mindlin<RM>(p, g, kDt, s, &r);
    const Vec3 ft = f.force_i - dot(f.force_i, g.n) * g.n;
    EXPECT_LT(test::rel_err(g.arm_i, i.r - 0.5 * g.overlap), 1e-15);
    EXPECT_LT(test::rel_err(g.arm_j, j.r - 0.5 * g.overlap), 1e-15);
    if (RM == RollingModel::None) {
      EXPECT_LT(rel_vec(f.torque_i, g.arm_i * cross(g.n, ft), norm(f.torque_i) + 1e-30), 1e-12);
      EXPECT_LT(rel_vec(f.torque_j, g.arm_j * cross(g.n, ft), norm(f.torque_j) + 1e-30), 1e-12);
    }
    const Vec3 l = cross(i.x, f.force_i) + cross(j.x, -1.0 * f.force_i) + f.torque_i + f.torque_j;
    const double scale = (norm(i.x) + norm(j.x)) * norm(f.force_i) + norm(f.torque_i) + norm(f.torque_j);
    EXPECT_LT(norm(l) / scale, 1e-12) << "pair " << k;
  }
}

TEST(ContactLaw, AngularMomentumBalanceNoRolling) { check_angular_balance<RollingModel::None>(); }
TEST(ContactLaw, AngularMomentumBalanceEpsd) { check_angular_balance<RollingModel::Epsd>(); }
// LIGGGHTS' cdt puts -T on i and +T on j: balanced as well. (EDEM's form opposes each body's
// own spin and cdt_relative uses unequal levers: neither conserves angular momentum.)
TEST(ContactLaw, AngularMomentumBalanceCdtLiggghts) { check_angular_balance<RollingModel::CdtLiggghts>(); }

TEST(ContactLaw, WallContactTorqueArmIsTheDistanceToThePlane) {
  const PairParams p = make_pair_params(kE, kNu, 2e11, 0.3, 0.5, 0.4, 0.0);
  Body b{{0, 0, 0.999e-3}, {0.2, -0.1, -0.05}, {5, 7, 11}, 1e-3, 1e-5};
  const ContactGeometry g = wall_geometry(b);
  Vec3 s;
  const auto f = hertz_mindlin<RollingModel::None>(p, g, kDt, s, nullptr);
  const Vec3 ft = f.force_i - dot(f.force_i, g.n) * g.n;
  EXPECT_GT(norm(ft), 0.0);
  EXPECT_LT(rel_vec(f.torque_i, b.x.z * cross(g.n, ft), norm(f.torque_i)), 1e-13);
  // Hertz with R* = R and E* of the two materials
  const double fn = 4.0 / 3.0 * test::hertz_e_star(kE, kNu, 2e11, 0.3) * std::sqrt(b.r) * std::pow(1e-6, 1.5);
  EXPECT_GT(f.force_i.z, 0.0); // pushes the sphere away from the plane
  EXPECT_LT(std::fabs(dot(f.force_i, g.n) + f.normal_force), 1e-12 * fn);
}

// Tangential spring with a constant sliding velocity at a static overlap, no damping (e = 1):
// xi grows by v_t dt per step, F_t = -S_t xi, until |F_t| reaches mu_s Fn; from then on the
// force stays at the limit and the spring holds exactly F_t / S_t. Reversing the velocity
// unloads the spring by S_t v_t dt per step.
TEST(ContactLaw, TangentialSpringCoulombLimit) {
  const double mu = 0.3;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 1.0, mu, 0.0);
  Body i{{0, 0, 0}, {0, 0.01, 0}, {}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 2e-3, 1e-4};
  const double delta = 2e-6;
  j.x = {i.r + j.r - delta, 0, 0};
  ContactGeometry g = pair_geometry(i, j);
  const double g_star = 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE);
  const double st = 8 * g_star * std::sqrt(g.r_eff * delta);
  const double fn = 4.0 / 3.0 * test::hertz_e_star(kE, kNu, kE, kNu) * std::sqrt(g.r_eff) * std::pow(delta, 1.5);
  const double vt = 0.01;
  const int n_slip = static_cast<int>(mu * fn / (st * vt * kDt)); // last step below the limit
  ASSERT_GT(n_slip, 20);
  Vec3 shear;
  for (int k = 1; k <= n_slip + 20; ++k) {
    const auto f = hertz_mindlin<RollingModel::None>(p, g, kDt, shear, nullptr);
    const Vec3 ft = f.force_i - dot(f.force_i, g.n) * g.n;
    EXPECT_LT(ft.y, 0.0); // opposes the sliding velocity (+y)
    EXPECT_LT(std::fabs(ft.x) + std::fabs(ft.z), 1e-12 * norm(ft));
    if (k <= n_slip) {
      EXPECT_LT(test::rel_err(norm(ft), st * vt * kDt * k), 1e-10) << "step " << k;
    } else {
      EXPECT_LT(test::rel_err(norm(ft), mu * fn), 1e-12) << "step " << k;
      EXPECT_LT(rel_vec(shear, (-1.0 / st) * ft, norm(shear)), 1e-12); // spring holds the limit
    }
  }
  // reverse: the first step unloads by S_t v_t dt
  i.v = {0, -0.01, 0};
  g = pair_geometry(i, j);
  const auto f = hertz_mindlin<RollingModel::None>(p, g, kDt, shear, nullptr);
  EXPECT_LT(test::rel_err(norm(f.force_i - dot(f.force_i, g.n) * g.n), mu * fn - st * vt * kDt), 1e-10);
}

// With damping the limit is mu_s times the total normal force |Fn_el + Fn_damping|.
TEST(ContactLaw, CoulombLimitUsesTheDampedNormalForce) {
  const double mu = 0.3;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.3, mu, 0.0);
  Body i{{0, 0, 0}, {0.05, 3.0, 0}, {}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 2e-3, 1e-4};
  j.x = {i.r + j.r - 2e-6, 0, 0};
  const ContactGeometry g = pair_geometry(i, j);
  Vec3 shear;
  const auto f = hertz_mindlin<RollingModel::None>(p, g, kDt, shear, nullptr); // slides at once
  const Vec3 ft = f.force_i - dot(f.force_i, g.n) * g.n;
  EXPECT_LT(test::rel_err(norm(ft), mu * std::fabs(f.normal_force)), 1e-12);
  EXPECT_LT(ft.y, 0.0);
}

TEST(ContactLaw, HistoryTurnsWithTheContactPlaneKeepingItsLength) {
  const Vec3 h{0, 3e-6, 4e-6};
  const double a = 0.2;
  const Vec3 n{std::cos(a), std::sin(a), 0};
  const Vec3 q = rotate_into_plane(h, n);
  EXPECT_LT(std::fabs(dot(q, n)), 1e-15 * norm(h));
  EXPECT_LT(test::rel_err(norm(q), norm(h)), 1e-15);
  EXPECT_EQ(rotate_into_plane(Vec3{}, n), Vec3{});
}

// The constant-torque forms, each against its closed form (rolling.hpp; the sources there):
// the torque each adds to the same contact without rolling resistance, on both bodies, for
// random pairs with random spins and for a sphere on a plane. Static normal load (no
// velocities), so Fn = Fn_el. Round-off level: 1e-12 of mu_r Fn_el R.
struct RollingClosedForm {
  Vec3 tau_i, tau_j;
};
RollingClosedForm cdt_closed_form(RollingModel m, double mu_r, double fn, const ContactGeometry& g, bool wall) {
  const auto unit = unit_or_zero;
  switch (m) {
  case RollingModel::CdtEdem: // EDEM: tau_i = -mu_r Fn R_i w_i^, R_i the distance to the contact point
    return {-(mu_r * fn * g.arm_i) * unit(g.w_i), wall ? Vec3{} : -(mu_r * fn * g.arm_j) * unit(g.w_j)};
  case RollingModel::CdtLiggghts: { // LIGGGHTS: mu_r Fn L w_r^ less its normal part; -T on i, +T on j
    const Vec3 wr = wall ? g.w_i : g.w_i - g.w_j;
    const double lever = wall ? g.r_i - 0.5 * g.overlap : g.r_i * g.r_j / (g.r_i + g.r_j);
    Vec3 t = (mu_r * fn * lever) * unit(wr);
    t = t - dot(t, g.n) * g.n;
    return {-1.0 * t, t};
  }
  default: // cdt_relative: -mu_r Fn R_i w_rel^ on i, +mu_r Fn R_j w_rel^ on j
    return {-(mu_r * fn * g.r_i) * unit(g.w_rel), (mu_r * fn * g.r_j) * unit(g.w_rel)};
  }
}

/// The rolling torques a law adds to the same contact without rolling (f0): in its torques,
/// or, for cdt_edem, as magnitudes the integrator applies against each body's own spin.
RollingClosedForm rolling_torques(const ContactForces& f0, const ContactForces& f1, const ContactGeometry& g) {
  const auto unit = unit_or_zero;
  return {f1.torque_i - f0.torque_i - f1.roll_i * unit(g.w_i), f1.torque_j - f0.torque_j - f1.roll_j * unit(g.w_j)};
}

template <RollingModel RM> void check_cdt_closed_form() {
  const double mu_r = 0.2;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.5, mu_r);
  auto compare = [&](const ContactGeometry& g, bool wall, const char* what, std::uint64_t k) {
    Vec3 s0, s1, r;
    const auto f0 = hertz_mindlin<RollingModel::None>(p, g, kDt, s0, nullptr);
    const auto f1 = hertz_mindlin<RM>(p, g, kDt, s1, &r);
    const double fn_el = 4.0 / 3.0 * p.e_eff * std::sqrt(g.r_eff) * std::pow(g.overlap, 1.5);
    const RollingClosedForm want = cdt_closed_form(RM, mu_r, fn_el, g, wall);
    const double scale = mu_r * fn_el * std::max(g.r_i, g.r_j);
    EXPECT_GT(norm(want.tau_i), 1e-3 * scale) << what << k; // the case tests something
    const RollingClosedForm got = rolling_torques(f0, f1, g);
    EXPECT_LT(rel_vec(got.tau_i, want.tau_i, scale), 1e-12) << what << k;
    EXPECT_LT(rel_vec(got.tau_j, want.tau_j, scale), 1e-12) << what << k;
    EXPECT_EQ(f1.force_i, f0.force_i) << what << k; // no effect on forces
  };
  for (std::uint64_t k = 0; k < 20; ++k) {
    auto [i, j] = random_pair(k);
    i.v = j.v = Vec3{};
    compare(pair_geometry(i, j), false, "pair ", k);
    Body b = i;
    b.x = {0, 0, b.r * (1 - 1e-3 * (1 + k))};
    compare(wall_geometry(b), true, "wall ", k);
  }
}

TEST(RollingResistance, CdtEdemIsEdemsStandardRollingFriction) { check_cdt_closed_form<RollingModel::CdtEdem>(); }
TEST(RollingResistance, CdtLiggghtsIsLiggghtsCdt) { check_cdt_closed_form<RollingModel::CdtLiggghts>(); }
TEST(RollingResistance, CdtRelativeIsRubblesFormerCdt) { check_cdt_closed_form<RollingModel::CdtRelative>(); }

// Two spheres that turn together (w_i = w_j, not about n), touching at rest: the relative
// forms see no rolling and give no torque; EDEM's form brakes both spins (by design: it reads
// each body's spin in the world frame), with mu_r Fn_el a on each, against w.
TEST(RollingResistance, CoRotatingSpheresSplitTheForms) {
  const double mu_r = 0.3;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.5, mu_r);
  Body i{{0, 0, 0}, {}, {0, 0, 0}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  j.x = {i.r + j.r - 3e-6, 0, 0}; // n = +x
  i.w = j.w = {0, 30.0, 40.0};    // |w| = 50, perpendicular to n
  const ContactGeometry g = pair_geometry(i, j);
  const double fn_el = 4.0 / 3.0 * p.e_eff * std::sqrt(g.r_eff) * std::pow(g.overlap, 1.5);
  auto rolling_part = [&](auto law) {
    Vec3 s0, s1, r;
    const auto f0 = hertz_mindlin<RollingModel::None>(p, g, kDt, s0, nullptr);
    const auto t = rolling_torques(f0, law(s1, r), g);
    return std::pair{t.tau_i, t.tau_j};
  };
  const auto lig = rolling_part([&](Vec3& s, Vec3& r) { return hertz_mindlin<RollingModel::CdtLiggghts>(p, g, kDt, s, &r); });
  const auto rel = rolling_part([&](Vec3& s, Vec3& r) { return hertz_mindlin<RollingModel::CdtRelative>(p, g, kDt, s, &r); });
  const auto ede = rolling_part([&](Vec3& s, Vec3& r) { return hertz_mindlin<RollingModel::CdtEdem>(p, g, kDt, s, &r); });
  EXPECT_EQ(norm(lig.first) + norm(lig.second), 0.0);
  EXPECT_EQ(norm(rel.first) + norm(rel.second), 0.0);
  const Vec3 what{0, 0.6, 0.8};
  EXPECT_LT(rel_vec(ede.first, -(mu_r * fn_el * g.arm_i) * what, mu_r * fn_el * i.r), 1e-12);
  EXPECT_LT(rel_vec(ede.second, -(mu_r * fn_el * g.arm_j) * what, mu_r * fn_el * j.r), 1e-12);
}

// Spin about the normal (torsion): EDEM's and the relative form resist it at the full torque,
// LIGGGHTS' removes the normal part and gives nothing.
TEST(RollingResistance, TorsionIsKeptByEdemAndRemovedByLiggghts) {
  const double mu_r = 0.3;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.5, mu_r);
  Body b{{0, 0, 0.999e-3}, {}, {0, 0, 25.0}, 1e-3, 1e-5}; // spinning about the plane's normal
  const ContactGeometry g = wall_geometry(b);
  const double fn_el = 4.0 / 3.0 * p.e_eff * std::sqrt(g.r_eff) * std::pow(g.overlap, 1.5);
  Vec3 s, r;
  const auto f_e = hertz_mindlin<RollingModel::CdtEdem>(p, g, kDt, s, &r);
  const Vec3 t_e = f_e.torque_i - f_e.roll_i * Vec3{0, 0, 1}; // against w_i^ = +z
  const Vec3 t_l = hertz_mindlin<RollingModel::CdtLiggghts>(p, g, kDt, s, &r).torque_i;
  const Vec3 t_r = hertz_mindlin<RollingModel::CdtRelative>(p, g, kDt, s, &r).torque_i;
  EXPECT_LT(rel_vec(t_e, Vec3{0, 0, -mu_r * fn_el * g.arm_i}, mu_r * fn_el * b.r), 1e-12);
  EXPECT_LT(rel_vec(t_r, Vec3{0, 0, -mu_r * fn_el * b.r}, mu_r * fn_el * b.r), 1e-12);
  EXPECT_LT(norm(t_l), 1e-15 * mu_r * fn_el * b.r);
}

// The implicit dry-friction spin update of cdt_edem: a spin larger than dt T / I loses exactly
// that much along itself; a smaller one stops (it does not reverse).
TEST(RollingResistance, EdemFrictionStopsTheSpinWithoutReversingIt) {
  const Vec3 w{3.0, -4.0, 0.0}; // |w| = 5
  const Vec3 a = apply_rolling_friction(w, 2.0);
  EXPECT_LT(rel_vec(a, 0.6 * w, 5.0), 1e-15);
  EXPECT_EQ(apply_rolling_friction(w, 5.0), Vec3{});
  EXPECT_EQ(apply_rolling_friction(w, 7.5), Vec3{});
  EXPECT_EQ(apply_rolling_friction(w, 0.0), w);
}

TEST(RollingResistance, NamesParseAndCdtAloneIsRefused) {
  RollingModel m{};
  std::string why;
  for (const auto& c : kRollingChoices) {
    ASSERT_TRUE(parse_rolling_model(c.name, m)) << c.name;
    EXPECT_EQ(m, c.model);
    EXPECT_EQ(rolling_model_name(c.model), c.name);
  }
  EXPECT_FALSE(parse_rolling_model("cdt", m, &why));
  EXPECT_NE(why.find("cdt_edem"), std::string::npos) << why;
  EXPECT_NE(why.find("cdt_liggghts"), std::string::npos) << why;
  // checkpoints written before the split stored `cdt` as 1: it is cdt_relative
  EXPECT_EQ(static_cast<int>(RollingModel::CdtRelative), 1);
  EXPECT_EQ(static_cast<int>(RollingModel::Epsd), 2);
}

// EPSD: an elastic rolling spring M (torque +M on i, -M on j) that grows linearly with the
// rolling part of the relative rotation, opposes it, ignores twisting (rotation about n) and
// saturates at mu_r R* |Fn|.
TEST(RollingResistance, EpsdSpringGrowsOpposesAndSaturates) {
  const double mu_r = 0.05;
  const PairParams p = make_pair_params(kE, kNu, kE, kNu, 0.5, 0.5, mu_r);
  Body i{{0, 0, 0}, {}, {0, 0, 0}, 2e-3, 1e-4}, j{{0, 0, 0}, {}, {}, 3e-3, 2e-4};
  j.x = {i.r + j.r - 3e-6, 0, 0}; // n = +x
  // rolling about z plus twisting about x (n): only the z part counts. Surface velocities are
  // cancelled by giving j the spin that makes v_rel = 0, so the tangential force stays 0.
  i.w = {40.0, 0, 10.0};
  const ContactGeometry g0 = pair_geometry(i, j);
  j.w = {0, 0, -i.w.z * g0.arm_i / g0.arm_j}; // (arm_i w_i + arm_j w_j) x n = 0
  const ContactGeometry g = pair_geometry(i, j);
  ASSERT_LT(norm(g.v_rel), 1e-14);
  Vec3 s0, s1, m;
  const auto f0 = hertz_mindlin<RollingModel::None>(p, g, kDt, s0, nullptr);
  auto f1 = hertz_mindlin<RollingModel::Epsd>(p, g, kDt, s1, &m);
  const Vec3 m1 = m;
  ASSERT_GT(norm(m1), 0.0);
  EXPECT_LT(std::fabs(m1.x) + std::fabs(m1.y), 1e-15 * norm(m1)); // no twisting part
  EXPECT_LT(m1.z, 0.0);                                            // opposes w_rel.z > 0
  EXPECT_LT(rel_vec(f1.torque_i - f0.torque_i, m1, norm(m1)), 1e-12);
  EXPECT_LT(rel_vec(f1.torque_j - f0.torque_j, -1.0 * m1, norm(m1)), 1e-12);
  const double mmax = mu_r * g.r_eff * std::fabs(f1.normal_force);
  int k = 1;
  while (norm(m) < mmax && k < 1000000) {
    ++k;
    f1 = hertz_mindlin<RollingModel::Epsd>(p, g, kDt, s1, &m);
    if (k == 10) {
      EXPECT_LT(rel_vec(m, 10.0 * m1, norm(m)), 1e-12); // linear growth
    }
  }
  ASSERT_GT(k, 10);
  for (int extra = 0; extra < 10; ++extra) f1 = hertz_mindlin<RollingModel::Epsd>(p, g, kDt, s1, &m);
  EXPECT_LT(test::rel_err(norm(m), mmax), 1e-12); // saturated at mu_r R* |Fn|
  EXPECT_LT(m.z, 0.0);
}

} // namespace
} // namespace rubble
