// Machine geometry (issue 4): triangle meshes behave as the surfaces they approximate, moving
// parts move their contact points, hinged bodies follow rigid-body dynamics, the drive power
// and work balance the particles' energy, and restarts and thread counts change nothing.
//
//  1. Rebound on a mesh plate (200 triangles) equals the analytic plane's: on a face, an
//     edge, a vertex of 6 triangles, of 8 and of 4, and 1e-10 m off a vertex; a sphere
//     pressed into the plate anywhere near a vertex or an edge feels one contact.
//  2. A sphere launched sliding on a flat mesh of many triangles reaches rolling exactly as on
//     one plane (tangential history handed from triangle to triangle).
//  3. A convex ridge of two faces at 20 degrees: the force is continuous over the edge.
//  4. Moving parts: a rotating mesh disc gives the first tangential spring -(omega x r) dt; a
//     translating plate throws a sphere at (1 + e) u; a machine may start empty.
//  5. Hinged hammers: physical pendulum under gravity; centrifugal pendulum on a rotor; stops;
//     a free hammer hitting spheres conserves energy (its pin does no work).
//  6. Drive power = torque x omega; drive work = energy given to the particles (paddle; rotor
//     with a hammer, the pin's work included). The part columns: torque about the reference
//     point, the axial torque its component along the axis, power = -axial torque x rate.
//  7. Restart with moving and hinged parts, and 1 vs 2 threads: byte-identical.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/core/random.hpp"
#include "rubble/io/binary_io.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/study/machine.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

using Tri = std::array<Vec3, 3>;
using test::rel_err;

constexpr double kE = 1e8, kNu = 0.3, kRho = 2500.0;

/// A flat grid of n x m square cells of edge h in z = z0 from (x0, y0), two triangles per
/// cell. pattern 0: every diagonal from (i, j) to (i+1, j+1), so an interior vertex has 6
/// triangles; pattern 1: the diagonal alternates with the parity of i + j ("union jack"), so
/// interior vertices have 8 (i + j even) or 4 (odd) triangles.
std::vector<Tri> grid(double x0, double y0, double z0, double h, int n, int m, int pattern) {
  std::vector<Tri> t;
  auto p = [&](int i, int j) { return Vec3{x0 + i * h, y0 + j * h, z0}; };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      if (pattern == 0 || (i + j) % 2 == 0) {
        t.push_back({p(i, j), p(i + 1, j), p(i + 1, j + 1)});
        t.push_back({p(i, j), p(i + 1, j + 1), p(i, j + 1)});
      } else {
        t.push_back({p(i, j), p(i + 1, j), p(i, j + 1)});
        t.push_back({p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)});
      }
    }
  return t;
}

/// Hertz overlap of a sphere of radius r pressed on a wall of the same material by force f.
double hertz_overlap(double f, double r) {
  const double e_star = 1.0 / (2 * (1 - kNu * kNu) / kE);
  return std::pow(f / (4.0 / 3.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
}

template <class T> bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// ---------------------------------------------------------------------------------------
// 1. Rebound on a mesh plate

struct Rebound {
  double restitution = 0, contact_time = 0;
  std::size_t max_wall_contacts = 0; ///< diagnostics() count during the contact
  double elastic_mid = 0;            ///< diagnostics().elastic at the deepest step
};

/// A sphere (r = 1 cm) hits z = 0 at 1 m/s without gravity, above (x, y). mesh: -1 the plane,
/// else the 2 x 2 m plate of 10 x 10 cells (200 triangles) with that diagonal pattern.
Rebound rebound(int mesh, double x, double y) {
  constexpr double r = 0.01, v0 = 1.0;
  SimConfig cfg;
  cfg.dt = 5e-6; // 1.8 % of the Rayleigh time; the contact lasts ~0.95 ms = 190 steps
  cfg.gravity = {0, 0, 0};
  cfg.skin = 2e-3;
  Simulation s(test::one_material("rock", kE, kNu, kRho, 0.5, 0.3), cfg);
  if (mesh < 0) s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  else s.add_mesh(grid(-1.0, -1.0, 0.0, 0.2, 10, 10, mesh), "rock");
  ParticleInit p;
  p.radius = r;
  p.position = {x, y, r + 1e-4};
  p.velocity = {0, 0, -v0};
  s.add_particle(p, "rock");
  s.setup();
  Rebound out;
  double z_prev = p.position.z, t_in = -1, t_out = -1, z_min = 1;
  for (int k = 0; k < 1000 && t_out < 0; ++k) {
    s.step();
    const double z = s.particles().x()[0].z;
    // the contact starts and ends where the gap z - r crosses zero: linear interpolation
    // between the two steps (error ~ (dt/t_c)^2 of the contact time)
    if (t_in < 0 && z < r) t_in = s.time() - cfg.dt * (z - r) / (z - z_prev);
    if (t_in >= 0 && z >= r) t_out = s.time() - cfg.dt * (z - r) / (z - z_prev);
    const Diagnostics d = s.diagnostics();
    out.max_wall_contacts = std::max(out.max_wall_contacts, d.wall_contacts);
    if (z < z_min) {
      z_min = z;
      out.elastic_mid = d.elastic;
    }
    z_prev = z;
  }
  EXPECT_GT(t_out, 0) << "the sphere did not leave the plate";
  s.run(5); // out of contact: the velocity is the rebound velocity
  out.restitution = s.particles().v()[0].z / v0;
  out.contact_time = t_out - t_in;
  return out;
}

TEST(MachineMesh, ReboundOnMeshPlateEqualsPlaneOnFaceEdgeAndVertex) {
  // Where the mesh counts one contact the rebound is the plane's to round-off (the normal
  // differs from the plane's by ~1e-16); the tolerance is 0.5 %. A feature counted
  // twice (edge: 2 triangles, vertex: 4-8) would double or multiply both spring and dashpot:
  // the contact time would drop by ~2^(-2/5) = 24 % or more, and the restitution would change.
  const Rebound plane = rebound(-1, 0.33, 0.47);
  std::printf("[measured] plane: e = %.6f, t_c = %.6e s\n", plane.restitution, plane.contact_time);
  EXPECT_NEAR(plane.restitution, 0.5, 0.01);
  struct Case {
    const char* name;
    int pattern;
    double x, y;
  };
  // 2 x 2 m plate from (-1, -1), cells of 0.2 m: vertices at -1 + 0.2 i. Positions on
  // vertices are computed with the very expression of the grid, so they are exactly on them.
  const Case cases[] = {
      {"face", 0, 0.33, 0.47},
      {"edge between cells (x = 0.4)", 0, -1.0 + 7 * 0.2, 0.47},
      {"edge on a diagonal", 0, 0.1 + 1e-3, 0.1 + 1e-3},
      {"vertex of 6 triangles", 0, -1.0 + 7 * 0.2, -1.0 + 8 * 0.2},
      {"vertex of 8 triangles", 1, -1.0 + 7 * 0.2, -1.0 + 5 * 0.2},
      {"vertex of 4 triangles", 1, -1.0 + 7 * 0.2, -1.0 + 6 * 0.2},
      // near a vertex (0.1 nm off): one triangle at its face, the others at the vertex or an
      // edge within round-off of that point
      {"1e-10 m from a vertex of 8", 1, -1.0 + 7 * 0.2 + 1e-10, -1.0 + 5 * 0.2 + 0.7e-10},
      {"1e-10 m from a vertex of 6", 0, -1.0 + 7 * 0.2 - 1e-10, -1.0 + 8 * 0.2 + 0.3e-10},
      {"boundary-free face, pattern 1", 1, -0.55, 0.21},
  };
  for (const Case& c : cases) {
    const Rebound m = rebound(c.pattern, c.x, c.y);
    const double de = rel_err(m.restitution, plane.restitution), dt = rel_err(m.contact_time, plane.contact_time);
    const double du = rel_err(m.elastic_mid, plane.elastic_mid);
    std::printf("[measured] %-30s e = %.6f (rel diff %.2e), t_c rel diff %.2e, max wall contacts counted by "
                "diagnostics %zu, elastic energy at the deepest step rel diff %.2e\n",
                c.name, m.restitution, de, dt, m.max_wall_contacts, du);
    EXPECT_LT(de, 5e-3) << c.name;
    EXPECT_LT(dt, 5e-3) << c.name;
    // the diagnostics see the contact as the force loop does: once, with the plane's energy
    EXPECT_EQ(m.max_wall_contacts, 1u) << c.name;
    EXPECT_LT(du, 1e-9) << c.name;
  }
}

TEST(MachineMesh, PressedSphereNearVerticesAndEdgesFeelsOneContact) {
  // A sphere pressed 10 um into the plate, 1e-13 to 1e-7 m (log-uniform, random direction)
  // from a vertex, or from a point of an edge: the force must be the plane's, the Hertz force
  // of one contact, 4/3 E* sqrt(r) delta^{3/2} along +z (a second contact doubles it, a lost
  // one zeroes it). Positions near the feature tolerance of the rule
  // (1e-8 r = 1e-10 m) are where a double contact appeared before kSameContactTol. There the
  // contact kept may be an edge contact whose point lies up to ~1.4e-10 m from the face point,
  // which tilts the normal by up to 1.4e-10 / (r - delta) = 1.4e-8 (measured 1.4e-8): the
  // bound is 1e-7, far below the factor 2 of a double contact.
  constexpr double r = 0.01, delta = 1e-5;
  const double f1 = 4.0 / 3.0 * (1.0 / (2 * (1 - kNu * kNu) / kE)) * std::sqrt(r) * std::pow(delta, 1.5);
  for (int pattern : {0, 1})
    for (int where = 0; where < 3; ++where) { // 0 vertex, 1 cell edge (x = const), 2 diagonal
      int bad = 0, total = 0;
      double worst = 0;
      for (int rep = 0; rep < 20; ++rep) {
        Simulation s(test::one_material("rock", kE, kNu, kRho, 0.5, 0.3), SimConfig{});
        s.add_mesh(grid(-1.0, -1.0, 0.0, 0.2, 10, 10, pattern), "rock");
        const CounterRng rng(100 * rep + 10 * where + pattern);
        for (int k = 0; k < 81; ++k) { // one sphere near each interior vertex (0.2 m apart)
          double u[4];
          rng.uniform4(k, u);
          const double off = std::pow(10.0, -13 + 6 * u[0]), ang = 2 * M_PI * u[1];
          const int i = 1 + k % 9, j = 1 + k / 9;
          Vec3 c{-1.0 + i * 0.2, -1.0 + j * 0.2, r - delta};
          const double along = 0.1 + 0.8 * u[2]; // keeps neighbouring spheres > 2 r apart
          if (where == 1) c.y += 0.2 * along;  // on the edge x = const of the cell above
          if (where == 2) {                    // on the diagonal of that cell
            const bool up = pattern == 0 || (i + j) % 2 == 0; // diagonal (i,j)-(i+1,j+1), else (i+1,j)-(i,j+1)
            c.x += up ? 0.2 * along : 0.2 * (1 - along);
            c.y += 0.2 * along;
          }
          ParticleInit p;
          p.radius = r;
          p.position = {c.x + off * std::cos(ang), c.y + off * std::sin(ang), c.z};
          s.add_particle(p, "rock");
        }
        s.setup();
        const auto& ps = s.particles();
        for (std::size_t q = 0; q < ps.size(); ++q, ++total) {
          const double e = std::fabs(ps.f()[q].z - f1) / f1 + std::hypot(ps.f()[q].x, ps.f()[q].y) / f1;
          worst = std::max(worst, e);
          if (e > 1e-7) ++bad;
        }
      }
      std::printf("[measured] pattern %d, near %-8s: %d of %d positions off the one-contact force, worst rel err %.2e\n",
                  pattern, where == 0 ? "vertex" : where == 1 ? "edge" : "diagonal", bad, total, worst);
      EXPECT_EQ(bad, 0) << "pattern " << pattern << " where " << where;
    }
}

// ---------------------------------------------------------------------------------------
// 2. Sliding to rolling across many triangles

struct Track {
  std::vector<Vec3> x, v, w, f;
};

/// A sphere (r = 1 cm) launched sliding at v0 along (cos a, sin a, 0) with omega = 0 on z = 0,
/// mu = 0.3, under gravity, from the static overlap. mesh: the plane, or a 0.3 x 0.3 m plate
/// of 5 mm cells (7200 triangles) with the given diagonal pattern.
Track slide(int mesh, std::size_t steps, double dt) {
  constexpr double r = 0.01, v0 = 1.0, a = 0.3;
  SimConfig cfg;
  cfg.dt = dt;
  cfg.skin = 1e-3;
  Simulation s(test::one_material("rock", kE, kNu, kRho, 0.5, 0.3), cfg);
  if (mesh < 0) s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  else s.add_mesh(grid(-0.05, -0.05, 0.0, 0.005, 60, 60, mesh), "rock");
  ParticleInit p;
  p.radius = r;
  const double m = test::sphere_mass(kRho, r);
  // start 1.3 mm off a grid line so that the path crosses edges, diagonals and passes vertices
  p.position = {0.0013, 0.0021, r - hertz_overlap(m * 9.81, r)};
  p.velocity = {v0 * std::cos(a), v0 * std::sin(a), 0};
  s.add_particle(p, "rock");
  s.setup();
  Track t;
  for (std::size_t k = 0; k < steps; ++k) {
    s.step();
    const auto& ps = s.particles();
    t.x.push_back(ps.x()[0]);
    t.v.push_back(ps.v()[0]);
    t.w.push_back(ps.w()[0]);
    t.f.push_back(ps.f()[0]);
  }
  return t;
}

TEST(MachineMesh, SlidingToRollingAcrossTrianglesAsOnThePlane) {
  // Theory (rigid contact): kinetic friction mu m g decelerates the centre and spins the
  // sphere up until v = omega a (a = r - delta the contact arm); angular momentum about the
  // contact point is conserved, m v0 a = m v a + I v / a, so v_roll = v0 / (1 + 2/5 (r/a)^2)
  // = 5/7 v0 for a = r, after t = 2 v0 / (7 mu g) = 0.097 s and 8.3 cm. The run lasts 0.15 s,
  // 12 cm, over 5 mm cells at 0.3 rad to the grid: ~24 vertical edges, ~7 horizontal edges,
  // ~30 diagonals, and it passes near vertices.
  //
  // The mesh run must be the plane run: its face contacts have the plane's normal to ~1e-16,
  // and a contact that moves to the next triangle must keep its tangential spring (pass 2 of
  // the wall contacts). Once rolling, the spring holds the static friction; restarting it from
  // zero at each edge would make the tangential force jump by St xi ~ 10 mN and leave the
  // velocity changed at ~1e-5 relative; a doubled contact on an edge would kick the height
  // by ~1e-6 m (1e-4 r). Bounds: final velocity 1e-6 relative, position 1e-9 m, height
  // 1e-9 r, force difference 1e-6 of m g at every step (measured: see [measured]).
  constexpr double r = 0.01, dt = 5e-6;
  constexpr std::size_t steps = 30000;
  const double m = test::sphere_mass(kRho, r), mg = m * 9.81;
  const Track plane = slide(-1, steps, dt);
  for (int pattern : {0, 1}) {
    const Track mesh = slide(pattern, steps, dt);
    double dx = 0, dz = 0, dv = 0, dw = 0, df = 0, jump_p = 0, jump_m = 0;
    for (std::size_t k = 0; k < steps; ++k) {
      dx = std::max(dx, norm(mesh.x[k] - plane.x[k]));
      dz = std::max(dz, std::fabs(mesh.x[k].z - plane.x[k].z));
      dv = std::max(dv, norm(mesh.v[k] - plane.v[k]));
      dw = std::max(dw, norm(mesh.w[k] - plane.w[k]));
      df = std::max(df, norm(mesh.f[k] - plane.f[k]));
      if (k > 0) {
        jump_p = std::max(jump_p, norm(plane.f[k] - plane.f[k - 1]));
        jump_m = std::max(jump_m, norm(mesh.f[k] - mesh.f[k - 1]));
      }
    }
    const Vec3 vp = plane.v.back(), vm = mesh.v.back();
    const double a = plane.x.back().z; // contact arm at the end: the centre height
    const double v_roll = 1.0 / (1.0 + 0.4 * (r / a) * (r / a));
    std::printf("[measured] pattern %d: final |v| mesh %.9f plane %.9f (theory 5/7 with arm: %.9f, rel %.2e); "
                "max |dx| %.2e m, |dz| %.2e r, |dv| %.2e m/s, |dw| %.2e rad/s, |dF| %.2e m g; largest per-step "
                "force change: plane %.2e, mesh %.2e m g\n",
                pattern, norm(vm), norm(vp), v_roll, rel_err(norm(vp), v_roll), dx, dz / r, dv, dw, df / mg,
                jump_p / mg, jump_m / mg);
    EXPECT_LT(norm(vm - vp) / norm(vp), 1e-6);
    EXPECT_LT(dx, 1e-9);
    EXPECT_LT(dz, 1e-9 * r);
    EXPECT_LT(df, 1e-6 * mg);
    EXPECT_LT(jump_m, jump_p + 1e-6 * mg); // no step of the mesh run jumps more than the plane's
    // and the plane run is the theory: rolling at v_roll (measured 4e-13: the contact and spring
    // oscillations have decayed; bound 1e-9)
    EXPECT_LT(rel_err(norm(vp), v_roll), 1e-9);
    EXPECT_LT(norm(mesh.w.back()) * a / norm(vm) - 1, 1e-4); // rolls: omega a = v
  }
}

// ---------------------------------------------------------------------------------------
// 3. A convex ridge

/// Two faces of 0.1 x 0.1 m (two triangles each) meeting at the ridge x = 0, z = 0 (along y),
/// each sloping down by beta from it: a crest with 2 beta between the face normals.
std::vector<Tri> ridge(double beta) {
  const double L = 0.1, W = 0.05, c = L * std::cos(beta), h = -L * std::sin(beta);
  const Vec3 r1{0, -W, 0}, r2{0, W, 0};
  const Vec3 a1{-c, W, h}, a2{-c, -W, h}, b1{c, W, h}, b2{c, -W, h};
  return {{r1, r2, a1}, {r1, a1, a2}, {r2, r1, b2}, {r2, b2, b1}};
}

TEST(MachineMesh, ConvexRidgeForceIsContinuous) {
  constexpr double r = 0.01, beta = 10 * std::numbers::pi / 180; // 20 degrees between the faces
  // (a) Probe: a sphere moved by hand along the offset surface at a = r - delta0 from the
  //     crest (parallel to face A, around the ridge on a circle of radius a, parallel to face
  //     B) keeps the overlap delta0 everywhere, so the force must be the one-contact Hertz
  //     force 4/3 E* sqrt(r) delta0^{3/2} along the offset surface's normal at every point:
  //     n_A = (-sin b, 0, cos b) over face A, (sin phi, 0, cos phi) over the ridge, n_B after.
  //     The sphere is made 1e9 times denser (its motion over one step is ~1e-20 m) and e = 1,
  //     mu = 0 (no damping, no tangential force), so the force is the elastic normal force
  //     alone. Round-off: delta0 = r - |cp - x| loses eps r / delta0 ~ 1e-13 relative; bound
  //     1e-9 of the force. A doubled contact over the ridge doubles it, a dropped one zeroes it.
  {
    constexpr double delta0 = 1e-5, a = r - delta0, y = 0.0037;
    const double f0 = 4.0 / 3.0 * (1.0 / (2 * (1 - kNu * kNu) / kE)) * std::sqrt(r) * std::pow(delta0, 1.5);
    SimConfig cfg;
    cfg.dt = 1e-5;
    cfg.gravity = {0, 0, 0};
    cfg.skin = 2e-3;
    Simulation s(test::one_material("rock", kE, kNu, kRho, 1.0, 0.0), cfg);
    s.add_mesh(ridge(beta), "rock");
    // path: 1 cm along face A, the arc of 2 beta, 1 cm along face B, 601 points
    const double arc = 2 * beta * a, flat = 0.01, total = 2 * flat + arc;
    auto at = [&](double u, Vec3& n) { // arc length u from the start
      if (u < flat) {
        n = {-std::sin(beta), 0, std::cos(beta)};
        const double x = -(flat - u) * std::cos(beta); // foot on face A
        return Vec3{x, y, x * std::tan(beta)} + a * n;
      }
      if (u < flat + arc) {
        const double phi = -beta + (u - flat) / a;
        n = {std::sin(phi), 0, std::cos(phi)};
        return Vec3{0, y, 0} + a * n;
      }
      n = {std::sin(beta), 0, std::cos(beta)};
      const double x = (u - flat - arc) * std::cos(beta);
      return Vec3{x, y, -x * std::tan(beta)} + a * n;
    };
    Vec3 n;
    ParticleInit p;
    p.radius = r;
    p.position = at(0, n);
    p.material = s.materials().id("rock");
    p.density = 1e9 * kRho;
    s.add_particle(p);
    s.setup();
    double worst = 0, worst_jump = 0;
    Vec3 prev{};
    constexpr int kPoints = 600;
    for (int k = 0; k <= kPoints; ++k) {
      const Vec3 c = at(total * k / kPoints, n);
      s.particles().x()[0] = c;
      s.particles().v()[0] = Vec3{};
      s.step();
      const Vec3 f = s.particles().f()[0];
      worst = std::max(worst, norm(f - f0 * n) / f0);
      if (k > 0) worst_jump = std::max(worst_jump, norm(f - prev) / f0);
      prev = f;
    }
    std::printf("[measured] ridge probe: largest |F - F_hertz n| / F_hertz = %.2e over %d points; largest change "
                "between points %.2e F (the normal turns by %.2e rad between points over the ridge)\n",
                worst, kPoints + 1, worst_jump, total / kPoints / a);
    EXPECT_LT(worst, 1e-9);
  }
  // (b) Dynamic: a sphere sliding (mu = 0) up face A at v0 = 0.28 m/s from 2 cm before the
  //     ridge reaches it at v = sqrt(v0^2 - 2 g sin(b) s0) = 0.10 m/s, below sqrt(g a) =
  //     0.31 m/s, so it stays on the crest and turns over it on a circle of radius a about
  //     the ridge. The rigid-body normal force drops there from m g cos b to
  //     m (g cos phi - v^2/a) ~ 0.89 m g; the elastic contact turns that step into an
  //     oscillation of its own period (~4 ms = 800 steps) and amplitude ~0.1 m g: the force
  //     changes per step by ~0.1 m g x 2 pi dt / 4 ms ~ 1e-3 m g. A doubled contact (or a lost
  //     one) on the ridge changes it by ~m g in one step. Bounds: 1e-2 m g per step, and the
  //     force stays above 0.5 m g. e = 1: no damping, so the sphere back at its starting
  //     height on face B has its starting speed (to the contact's oscillation energy; bound
  //     1e-3).
  {
    const double g = 9.81, v0 = 0.28, s0 = 0.02;
    SimConfig cfg;
    cfg.dt = 5e-6;
    cfg.skin = 1e-3;
    Simulation s(test::one_material("rock", kE, kNu, kRho, 1.0, 0.0), cfg);
    s.add_mesh(ridge(beta), "rock");
    const double m = test::sphere_mass(kRho, r), mg = m * g;
    const Vec3 na{-std::sin(beta), 0, std::cos(beta)};
    const double a = r - hertz_overlap(mg * std::cos(beta), r);
    const double x0 = -s0 * std::cos(beta);
    ParticleInit p;
    p.radius = r;
    p.position = Vec3{x0, 0.0037, x0 * std::tan(beta)} + a * na;
    p.velocity = v0 * Vec3{std::cos(beta), 0, std::sin(beta)};
    s.add_particle(p, "rock");
    s.setup();
    const double z0 = p.position.z;
    double max_jump = 0, min_f = 1e9, v_back = -1;
    Vec3 prev = s.particles().f()[0];
    bool over = false;
    for (int k = 0; k < 60000 && v_back < 0; ++k) {
      s.step();
      const auto& ps = s.particles();
      const Vec3 f = ps.f()[0];
      max_jump = std::max(max_jump, norm(f - prev) / mg);
      min_f = std::min(min_f, norm(f) / mg);
      prev = f;
      if (ps.x()[0].x > 0.0) over = true;
      if (over && ps.x()[0].x > 0.005 && ps.x()[0].z <= z0) v_back = norm(ps.v()[0]);
    }
    std::printf("[measured] ridge slide: largest per-step force change %.2e m g, smallest force %.3f m g, speed "
                "back at the start height %.6f m/s (v0 %.2f, rel %.2e)\n",
                max_jump, min_f, v_back, v0, rel_err(v_back, v0));
    ASSERT_TRUE(over) << "did not cross the ridge";
    EXPECT_LT(max_jump, 1e-2);
    EXPECT_GT(min_f, 0.5);
    EXPECT_LT(rel_err(v_back, v0), 1e-3);
  }
}

// ---------------------------------------------------------------------------------------
// 4. A rotating disc: the wall's velocity at the contact point

MotionLaw spin(Vec3 point, Vec3 axis, double rate, double ramp = 0) {
  MotionLaw m;
  m.kind = MotionKind::Rotation;
  m.point = point;
  m.axis = axis;
  m.rate = rate;
  m.ramp = ramp;
  return m;
}

/// Non-zero tangential springs of particle-wall contacts after the last force evaluation.
std::vector<WallHistory> wall_springs(const Simulation& s) {
  std::vector<PairHistory> ph;
  std::vector<WallHistory> wh;
  s.neighbors().export_history(s.particles(), ph, wh);
  return wh;
}

TEST(MachinePart, RotatingDiscMovesTheContactPoint) {
  // A 0.4 x 0.4 m plate (4 x 4 cells, 32 triangles) in z = 0 turning about the vertical axis
  // through C = (0.3, -0.2, 0) at omega = 5 rad/s; a sphere at rest on it at rho = (0.12, 0.05)
  // from C, pressed 10 um in. The plate moves under the contact point cp (the foot of the
  // centre) at u = omega x (cp - C), so the relative tangential velocity is -u and the spring
  // after one step is xi = -(omega x (cp - C)) dt: the first evaluation of a contact starts
  // the spring. The sphere is 1e9 times denser (it moves ~1e-20 m in the step, so its own
  // velocity adds nothing), e = 1 (no damping: F_t = -St xi exactly), mu = 1 (the spring,
  // St |xi| = 0.09 N, stays below mu Fn = 0.23 N). Round-off ~1e-15; bound 1e-9 relative.
  // The part's force and torque are the reaction: F_part = -F, tau_part = cp x F_part.
  constexpr double r = 0.01, delta0 = 1e-5, omega = 5.0, dt = 5e-6;
  const Vec3 c{0.3, -0.2, 0};
  SimConfig cfg;
  cfg.dt = dt;
  cfg.gravity = {0, 0, 0};
  cfg.skin = 1e-3;
  Simulation s(test::one_material("rock", kE, kNu, kRho, 1.0, 1.0), cfg);
  const std::uint32_t disc = s.add_part("disc", {spin(c, {0, 0, 1}, omega)});
  s.add_mesh(grid(c.x - 0.2, c.y - 0.2, 0.0, 0.1, 4, 4, 0), "rock", disc);
  ParticleInit p;
  p.radius = r;
  p.position = c + Vec3{0.12, 0.05, r - delta0};
  p.material = s.materials().id("rock");
  p.density = 1e9 * kRho;
  s.add_particle(p);
  s.setup();
  s.step();
  const auto wh = wall_springs(s);
  ASSERT_EQ(wh.size(), 1u);
  const Vec3 x = s.particles().x()[0];
  const Vec3 cp{x.x, x.y, 0};
  const Vec3 xi_expect = -dt * cross(Vec3{0, 0, omega}, cp - c);
  const double err = norm(wh[0].shear - xi_expect) / norm(xi_expect);
  // the tangential force: -St xi with St = 8 G* sqrt(r delta)
  const double g_star = 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE);
  const double st = 8 * g_star * std::sqrt(r * (r - x.z));
  const Vec3 f = s.particles().f()[0];
  const Vec3 ft{f.x, f.y, 0};
  const double err_f = norm(ft - (-st) * xi_expect) / (st * norm(xi_expect));
  const Part& part = s.parts()[disc];
  const double err_pf = norm(part.force + f) / norm(f);
  const double err_pt = norm(part.torque - cross(cp, part.force)) / norm(cross(cp, part.force));
  std::printf("[measured] rotating disc: spring after one step %.6e m (expected %.6e), rel err %.2e; tangential "
              "force rel err %.2e; part force %.2e, part torque %.2e\n",
              norm(wh[0].shear), norm(xi_expect), err, err_f, err_pf, err_pt);
  EXPECT_LT(err, 1e-9);
  EXPECT_LT(err_f, 1e-9);
  EXPECT_LT(err_pf, 1e-12);
  EXPECT_LT(err_pt, 1e-9);
  // the pose after n steps is the law at n dt, whatever was done on the way (nothing accumulates)
  s.run(99);
  const RigidState law = evaluate(std::vector<MotionLaw>{spin(c, {0, 0, 1}, omega)}, 100 * dt);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(part.pose.rot.a[k], law.rot.a[k]);
  EXPECT_EQ(part.pose.d, law.d);
}

// ---------------------------------------------------------------------------------------
// 5. Hinged hammers

/// A small closed box mesh (12 triangles) centred at c with half sizes h: the hammer's head.
std::vector<Tri> box_mesh(Vec3 c, Vec3 h) {
  std::vector<Tri> t;
  auto v = [&](int i, int j, int k) { return c + Vec3{(2 * i - 1) * h.x, (2 * j - 1) * h.y, (2 * k - 1) * h.z}; };
  auto quad = [&](Vec3 a, Vec3 b, Vec3 cc, Vec3 d) {
    t.push_back({a, b, cc});
    t.push_back({a, cc, d});
  };
  quad(v(0, 0, 0), v(1, 0, 0), v(1, 1, 0), v(0, 1, 0));
  quad(v(0, 0, 1), v(0, 1, 1), v(1, 1, 1), v(1, 0, 1));
  quad(v(0, 0, 0), v(0, 0, 1), v(1, 0, 1), v(1, 0, 0));
  quad(v(0, 1, 0), v(1, 1, 0), v(1, 1, 1), v(0, 1, 1));
  quad(v(0, 0, 0), v(0, 1, 0), v(0, 1, 1), v(0, 0, 1));
  quad(v(1, 0, 0), v(1, 0, 1), v(1, 1, 1), v(1, 1, 0));
  return t;
}

/// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double ellip_k(double k) {
  double a = 1, b = std::sqrt(1 - k * k);
  for (int i = 0; i < 40; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return std::numbers::pi / (2 * a);
}

/// Period of theta'' = -w0^2 sin(theta) at amplitude th0: (4 / w0) K(sin(th0 / 2)).
double pendulum_period(double w0, double th0) { return 4.0 / w0 * ellip_k(std::sin(0.5 * th0)); }

/// Mean period from the downward zero crossings of theta (linear interpolation between steps).
struct Swing {
  double period = 0, max_abs = 0, min_angle = 1e9, max_angle = -1e9;
  int crossings = 0;
};

/// A simulation with whatever parts `build` adds and, if asked, one particle far away in free
/// fall (without it the machine runs empty). Returns the hinge's swing.
template <class Build> Swing swing_of(SimConfig cfg, double t_end, bool particle, Build build) {
  cfg.force_dt = true; // the particle never touches anything: its Rayleigh time is irrelevant
  Simulation s(test::one_material("steel", 2e11, 0.3, 7800.0, 0.5, 0.3), cfg);
  const std::uint32_t hammer = build(s);
  if (particle) {
    ParticleInit p;
    p.radius = 0.01;
    p.position = {50, 50, 50};
    s.add_particle(p, "steel");
  }
  s.setup();
  Swing w;
  double prev = s.parts()[hammer].theta, t_first = -1, t_last = -1;
  const auto n = static_cast<std::size_t>(std::lround(t_end / cfg.dt));
  for (std::size_t k = 0; k < n; ++k) {
    s.step();
    const double th = s.parts()[hammer].theta;
    w.max_abs = std::max(w.max_abs, std::fabs(th));
    w.min_angle = std::min(w.min_angle, th);
    w.max_angle = std::max(w.max_angle, th);
    if (prev > 0 && th <= 0) {
      const double tc = s.time() - cfg.dt * th / (th - prev);
      if (t_first < 0) t_first = tc;
      else ++w.crossings;
      t_last = tc;
    }
    prev = th;
  }
  if (w.crossings > 0) w.period = (t_last - t_first) / w.crossings;
  return w;
}

TEST(MachineHinge, FreeHammerSwingsAsPhysicalPendulum) {
  // Pin along y through (0, 0, 0.5); m = 2 kg, centroid l = 0.3 m below the pin; inertia about
  // the centroid with I_yy = 0.02 kg m^2 and products that do not involve the axis. About the
  // pin I_P = I_yy + m l^2 = 0.2 kg m^2, so theta'' = -(m g l / I_P) sin(theta): w0 =
  // sqrt(m g l / I_P) = 5.42 rad/s and, at amplitude theta0, T = (4 / w0) K(sin(theta0 / 2))
  // (exact; at 10 degrees 0.19 % above 2 pi / w0, more than the tolerance). The hinge is
  // integrated by velocity Verlet: phase error ~ (w0 dt)^2 / 24 ~ 1e-8 at dt = 2e-4 s, and
  // the crossings are interpolated linearly (~1e-7 of T). Tolerance 0.1 % (as asked).
  const double m = 2.0, l = 0.3, g = 9.81, iyy = 0.02;
  const double ip = iyy + m * l * l, w0 = std::sqrt(m * g * l / ip);
  for (double deg : {2.0, 10.0}) {
    const double th0 = deg * std::numbers::pi / 180;
    SimConfig cfg;
    cfg.dt = 2e-4;
    cfg.skin = 2e-3;
    const Swing w = swing_of(cfg, 3.0, deg > 5, [&](Simulation& s) { // 2 degrees: an empty machine
      HingeSpec h;
      h.pin = {0, 0, 0.5};
      h.axis = {0, 1, 0};
      h.mass = m;
      h.centroid = {0, 0, 0.5 - l};
      h.inertia.a = {0.015, 0.0, 0.003, 0.0, iyy, 0.0, 0.003, 0.0, 0.008};
      h.angle0 = th0;
      const std::uint32_t k = s.add_hinged_part("hammer", h);
      s.add_mesh(box_mesh({0, 0, 0.5 - l}, {0.03, 0.05, 0.04}), "steel", k);
      return k;
    });
    const double t_theory = pendulum_period(w0, th0), t_small = 2 * std::numbers::pi / w0;
    std::printf("[measured] pendulum at %.0f deg: period %.6f s over %d periods, theory %.6f s (small-angle %.6f), "
                "rel err %.2e; amplitude %.6f rad (start %.6f)\n",
                deg, w.period, w.crossings, t_theory, t_small, rel_err(w.period, t_theory), w.max_abs, th0);
    ASSERT_GE(w.crossings, 2);
    EXPECT_LT(rel_err(w.period, t_theory), 1e-3);
    EXPECT_LT(rel_err(w.max_abs, th0), 1e-3); // no gain or loss of energy
  }
}

TEST(MachineHinge, HammerOnRotorOscillatesAboutTheRadialDirection) {
  // Carrier turning at Omega about z through the origin, no gravity; pin parallel to z at R
  // from the axis; centroid l further out (radial at rest). In the carrier's frame the hammer
  // (angle phi from the radial direction) feels the centrifugal field Omega^2 rho, whose
  // torque about the pin is sum (x - P) x Omega^2 m_i x_i = Omega^2 m (c - P) x P (the
  // (x - P) x (x - P) part vanishes): -m Omega^2 l R sin(phi) about z. The Coriolis force on
  // a point of the hammer, -2 m_i Omega z x (phi' z x (x - P)) = 2 m_i Omega phi' (x - P),
  // points through the pin: no torque. Omega is constant: no Euler force. So
  // I_P phi'' = -m Omega^2 l R sin(phi): w_osc = Omega sqrt(m l R / I_P), and the finite
  // amplitude period is the pendulum's, (4 / w_osc) K(sin(phi0 / 2)). Tolerance 0.5 % (as
  // asked; Verlet and the crossing interpolation contribute ~1e-6).
  const double omega = 10.0, R = 0.3, l = 0.1, m = 1.0, izz = 0.004;
  const double ip = izz + m * l * l, w_osc = omega * std::sqrt(m * l * R / ip);
  const double phi0 = 2.0 * std::numbers::pi / 180;
  SimConfig cfg;
  cfg.dt = 1e-4;
  cfg.gravity = {0, 0, 0};
  cfg.skin = 2e-3;
  const Swing w = swing_of(cfg, 2.0, true, [&](Simulation& s) {
    const std::uint32_t rotor = s.add_part("rotor", {spin({0, 0, 0}, {0, 0, 1}, omega)});
    s.add_mesh(box_mesh({0, 0, 0}, {0.05, 0.05, 0.05}), "steel", rotor);
    HingeSpec h;
    h.carrier = rotor;
    h.pin = {R, 0, 0};
    h.axis = {0, 0, 1};
    h.mass = m;
    h.centroid = {R + l, 0, 0};
    h.inertia.a = {0.002, 0.0005, 0.0, 0.0005, 0.003, 0.0, 0.0, 0.0, izz};
    h.angle0 = phi0;
    const std::uint32_t k = s.add_hinged_part("hammer", h);
    s.add_mesh(box_mesh({R + l, 0, 0}, {0.03, 0.02, 0.02}), "steel", k);
    return k;
  });
  const double t_theory = pendulum_period(w_osc, phi0);
  std::printf("[measured] hammer on rotor: period %.6f s over %d periods, theory %.6f s (w_osc %.4f rad/s), rel err "
              "%.2e; amplitude %.6f rad (start %.6f)\n",
              w.period, w.crossings, t_theory, w_osc, rel_err(w.period, t_theory), w.max_abs, phi0);
  ASSERT_GE(w.crossings, 2);
  EXPECT_LT(rel_err(w.period, t_theory), 5e-3);
  EXPECT_LT(rel_err(w.max_abs, phi0), 1e-3);
}

TEST(MachineHinge, AngleStopsHold) {
  // The pendulum above started at the bottom with 2 rad/s would swing to 0.37 rad; stops at
  // +-0.1 rad with restitution 0.5 turn it back. The angle never leaves [-0.1, 0.1]; at the
  // first stop the rate reverses to -0.5 x the arrival rate, sqrt(2^2 - 2 w0^2 (1 - cos 0.1))
  // = 1.925 rad/s (energy), within the half kick of that step (dt theta'' ~ 1e-4 rad/s; bound
  // 1e-2 relative).
  const double m = 2.0, l = 0.3, g = 9.81, iyy = 0.02, ip = iyy + m * l * l, w0sq = m * g * l / ip;
  SimConfig cfg;
  cfg.dt = 2e-4;
  cfg.skin = 2e-3;
  cfg.force_dt = true; // the one particle never touches anything
  Simulation s(test::one_material("steel", 2e11, 0.3, 7800.0, 0.5, 0.3), cfg);
  HingeSpec h;
  h.pin = {0, 0, 0.5};
  h.axis = {0, 1, 0};
  h.mass = m;
  h.centroid = {0, 0, 0.5 - l};
  h.inertia.a = {0.015, 0, 0, 0, iyy, 0, 0, 0, 0.008};
  h.angle_min = -0.1;
  h.angle_max = 0.1;
  h.stop_restitution = 0.5;
  h.rate0 = 2.0;
  const std::uint32_t k = s.add_hinged_part("hammer", h);
  s.add_mesh(box_mesh({0, 0, 0.5 - l}, {0.03, 0.05, 0.04}), "steel", k);
  ParticleInit p;
  p.radius = 0.01;
  p.position = {50, 50, 50};
  s.add_particle(p, "steel");
  s.setup();
  double lo = 0, hi = 0, rate_after_first = 0;
  int hits = 0;
  for (int n = 0; n < 10000; ++n) {
    s.step();
    const Part& pt = s.parts()[k];
    lo = std::min(lo, pt.theta);
    hi = std::max(hi, pt.theta);
    if (pt.theta == h.angle_max || pt.theta == h.angle_min) {
      if (hits == 0) rate_after_first = pt.theta_dot;
      ++hits;
    }
  }
  const double arrival = std::sqrt(4.0 - 2 * w0sq * (1 - std::cos(0.1)));
  std::printf("[measured] stops: angle range [%.6f, %.6f], %d steps at a stop, rate after the first hit %.5f "
              "(theory %.5f, rel %.2e)\n",
              lo, hi, hits, rate_after_first, -0.5 * arrival, rel_err(rate_after_first, -0.5 * arrival));
  EXPECT_GE(lo, h.angle_min);
  EXPECT_LE(hi, h.angle_max);
  EXPECT_GE(hits, 3);
  EXPECT_LT(rel_err(rate_after_first, -0.5 * arrival), 1e-2);
  // The pin is fixed in the world, so no drive does work: what the stops absorb is dissipated,
  // not handed back. The part's work (its energy change plus what the stops absorbed) stays
  // near 0 while the swing loses most of its kinetic energy ip w0^2 / 2 = 0.38 J; the bound
  // allows the half-step rate used for the absorbed energy (2 % of it).
  const double e0 = 0.5 * ip * 4.0;
  const Part& pt = s.parts()[k];
  const double e_now = pt.mech_energy - m * g * (0.5 - l); // above its initial potential energy
  std::printf("[measured] stops: swing energy %.4f J of %.4f J left, part work %.2e J\n", e_now, e0, pt.energy);
  EXPECT_LT(e_now, 0.5 * e0);
  EXPECT_LT(std::fabs(pt.energy), 0.02 * e0);
}

TEST(MachinePart, MovingPlateHitsSphereAsAMovingWall) {
  // A mesh plate (a part translating at u = 0.5 m/s along +z) hits a free sphere at rest, no
  // gravity: a wall of infinite mass gives it (1 + e) u, 1.0 m/s at e = 1 and 0.75 m/s at
  // e = 0.5 (the restitution law in the wall's frame). Errors: velocity Verlet without damping
  // ~(dt/t_c)^2 ~ 1e-5 at 190 steps per contact; with damping first order, ~1e-4 (see
  // test_chung_ooi.cpp). Bound 1e-3. The plate moves 3 cm, far more than the skin: while it
  // approaches, the wall lists are rebuilt alone (wall-only builds).
  for (double e : {1.0, 0.5}) {
    SimConfig cfg;
    cfg.dt = 5e-6;
    cfg.gravity = {0, 0, 0};
    cfg.skin = 1e-3;
    Simulation s(test::one_material("rock", kE, kNu, kRho, e, 0.3), cfg);
    MotionLaw up;
    up.kind = MotionKind::Translation;
    up.velocity = {0, 0, 0.5};
    const std::uint32_t piston = s.add_part("piston", {up});
    s.add_mesh(grid(-0.1, -0.1, 0.0, 0.2, 1, 1, 0), "rock", piston);
    ParticleInit p;
    p.radius = 0.01;
    p.position = {0.013, -0.021, 0.01 + 0.01};
    s.add_particle(p, "rock");
    s.setup();
    s.run(12000); // 0.06 s: the plate arrives at 0.02 s, the contact lasts ~1 ms
    const double v = s.particles().v()[0].z;
    std::printf("[measured] piston at e = %.1f: sphere leaves at %.6f m/s (theory %.6f, rel err %.2e), %zu wall-only "
                "list builds, %zu full builds\n",
                e, v, (1 + e) * 0.5, rel_err(v, (1 + e) * 0.5), s.neighbors().stats().wall_builds,
                s.neighbors().stats().builds);
    EXPECT_LT(rel_err(v, (1 + e) * 0.5), 1e-3);
    EXPECT_GT(s.neighbors().stats().wall_builds, 10u);
  }
}

TEST(MachinePart, EmptyMachineIsFedLater) {
  // A machine that starts empty (a feeder fills it later): setup and steps without particles
  // (the wall grid has no radius to size its cells and waits), then a sphere arrives above a
  // static mesh plate and a moving part, and bounces on the plate as on a plane.
  SimConfig cfg;
  cfg.dt = 5e-6;
  cfg.gravity = {0, 0, 0};
  cfg.skin = 2e-3;
  Simulation s(test::one_material("rock", kE, kNu, kRho, 0.5, 0.3), cfg);
  s.add_mesh(grid(-1.0, -1.0, 0.0, 0.2, 10, 10, 0), "rock");
  const std::uint32_t rotor = s.add_part("rotor", {spin({0.5, 0.5, 0.3}, {1, 0, 0}, 3.0)});
  s.add_mesh(box_mesh({0.5, 0.5, 0.3}, {0.05, 0.2, 0.02}), "rock", rotor);
  s.setup();
  s.run(10);
  ParticleInit p;
  p.radius = 0.01;
  p.position = {0.33, 0.47, 0.0101};
  p.velocity = {0, 0, -1};
  s.add_particle(p, "rock");
  s.run(1000);
  const double e = s.particles().v()[0].z;
  std::printf("[measured] empty machine fed later: rebound %.6f m/s (plane: 0.499968)\n", e);
  EXPECT_NEAR(e, 0.499968, 1e-5);
}

TEST(MachineHinge, FreeHammerHittingSpheresConservesEnergy) {
  // A 1 kg hammer on a fixed frictionless pin (along y at z = 0.3 m; head 4 x 6 x 4 cm, its
  // mesh a box), released at 30 degrees, swings through three spheres lying on the floor
  // and throws them. e = 1, mu = 0: nothing dissipates. The pin is fixed, so it does no work:
  // the work the hammer does on the spheres, sum of its power dt, is exactly what it loses in
  // mechanical energy, and part.energy (power dt plus the change of its own mechanical
  // energy, the work taken through the pin) stays zero; the spheres gain that work as
  // kinetic + gravitational + elastic energy. The contact torque enters the hinge equation:
  // a wrong arm or sign breaks both balances at the order of the work itself. Errors:
  // velocity Verlet over a few contacts, ~1e-4 of the work; bound 1 % of the work.
  const double m = 1.0, l = 0.275;
  SimConfig cfg;
  cfg.dt = 5e-6;
  cfg.skin = 1e-3;
  Simulation s(test::one_material("rock", kE, kNu, kRho, 1.0, 0.0), cfg);
  s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  HingeSpec h;
  h.pin = {0, 0, 0.3};
  h.axis = {0, 1, 0};
  h.mass = m;
  h.centroid = {0, 0, 0.3 - l};
  h.inertia.a = {2.5e-4, 0, 0, 0, 2.7e-4, 0, 0, 0, 4.3e-4}; // the head as a solid box
  h.angle0 = 30 * std::numbers::pi / 180;                     // head at x < 0: swings to +x
  const std::uint32_t k = s.add_hinged_part("hammer", h);
  s.add_mesh(box_mesh({0, 0, 0.3 - l}, {0.02, 0.03, 0.02}), "rock", k);
  const double r = 0.01;
  const double m_s = test::sphere_mass(kRho, r);
  for (double x : {0.035, 0.06, 0.085}) {
    ParticleInit p;
    p.radius = r;
    p.position = {x, 0.004 * x, r - hertz_overlap(m_s * 9.81, r)};
    s.add_particle(p, "rock");
  }
  s.setup();
  const Diagnostics d0 = s.diagnostics();
  const double e0 = d0.kinetic + d0.gravitational + d0.elastic, mech0 = s.parts()[k].mech_energy;
  double hit = 0;
  for (int n = 0; n < 80000; ++n) { // 0.4 s: the head reaches the bottom after ~T/4 = 0.27 s
    s.step();
    hit = std::max(hit, norm(s.parts()[k].force));
  }
  const Diagnostics d1 = s.diagnostics();
  const Part& pt = s.parts()[k];
  const double gain = d1.kinetic + d1.gravitational + d1.elastic - e0;
  const double lost = mech0 - pt.mech_energy;
  std::printf("[measured] hammer hitting spheres: largest contact force %.3e N; spheres gained %.6e J, hammer lost "
              "%.6e J (rel diff %.2e), pin work (part.energy) %.3e J = %.2e of the gain\n",
              hit, gain, lost, rel_err(gain, lost), pt.energy, pt.energy / gain);
  ASSERT_GT(hit, 1.0);
  // the spheres were thrown: they took more than 5 % of the swing's energy m g l (1 - cos 30)
  EXPECT_GT(gain, 0.05 * m * 9.81 * l * (1 - std::cos(h.angle0)));
  EXPECT_LT(rel_err(gain, lost), 1e-2);
  EXPECT_LT(std::fabs(pt.energy), 1e-2 * gain);
}

// ---------------------------------------------------------------------------------------
// 6. Drive power and work

struct PaddleRun {
  double work = 0;          ///< part.energy at the end
  double de_mech = 0;       ///< change of kinetic + gravitational + elastic energy
  double kinetic_start = 0, kinetic_end = 0;
  double power_err = 0;     ///< largest |power - (-(tau_P . axis) omega)| / scale
  double power_max = 0;
  std::size_t contact_steps = 0;
  double de_kp = 0;         ///< change of kinetic + gravitational energy
  double absorbed = 0;      ///< energy the contacts dissipated (Simulation::dissipated)
  double de_elastic = 0;    ///< change of the elastic energy
};

/// A paddle (a two-sided plate 0.12 x 0.046 m through its axis, two triangles) turning at
/// omega = 8 rad/s about the horizontal axis y through P = (0, 0, 0.072) from t_start in a box
/// of 0.2 x 0.05 m (open top) with 200 spheres of r = 5 mm dropped from a loose lattice at 0.
/// Work and energies are counted from t_start.
PaddleRun paddle(double e, double mu, double t_start, double t_end) {
  constexpr double r = 0.005, omega = 8.0;
  const Vec3 axis{0, 1, 0}, pivot{0, 0, 0.072};
  SimConfig cfg;
  cfg.dt = 2e-5; // 4.6 % of the Rayleigh time; collisions at 0.5 m/s last ~60 steps
  cfg.skin = 1e-3;
  Simulation s(test::one_material("rock", 1e7, kNu, kRho, e, mu), cfg);
  s.add_box({-0.1, 0, 0}, {0.1, 0.05, 1.0}, "rock", {"top"});
  MotionLaw law = spin(pivot, axis, omega);
  law.start = t_start; // the bed falls and settles first
  const std::uint32_t k = s.add_part("paddle", {law});
  const double half = 0.06, y0 = 0.002, y1 = 0.048;
  s.add_mesh({{Vec3{-half, y0, pivot.z}, Vec3{half, y0, pivot.z}, Vec3{half, y1, pivot.z}},
              {Vec3{-half, y0, pivot.z}, Vec3{half, y1, pivot.z}, Vec3{-half, y1, pivot.z}}},
             "rock", k);
  const CounterRng rng(5);
  std::uint64_t q = 0;
  for (int iz = 0; iz < 5; ++iz)
    for (int iy = 0; iy < 4; ++iy)
      for (int ix = 0; ix < 10; ++ix, ++q) {
        double u[4];
        rng.uniform4(q, u);
        ParticleInit p;
        p.radius = r;
        p.position = {-0.09 + 0.02 * ix + 0.002 * (u[0] - 0.5), 0.007 + 0.012 * iy, 0.006 + 0.012 * iz};
        p.velocity = {0.1 * (u[1] - 0.5), 0.1 * (u[2] - 0.5), 0};
        s.add_particle(p, "rock");
      }
  s.enable_energy_audit();
  s.setup();
  s.run(static_cast<std::size_t>(std::lround(t_start / cfg.dt)));
  const Diagnostics d0 = s.diagnostics();
  const double e0 = d0.kinetic + d0.gravitational + d0.elastic, w0 = s.parts()[k].energy;
  const double cw0 = s.dissipated();
  PaddleRun out;
  out.kinetic_start = d0.kinetic;
  const auto n = static_cast<std::size_t>(std::lround((t_end - t_start) / cfg.dt));
  for (std::size_t step = 0; step < n; ++step) {
    s.step();
    const Part& pt = s.parts()[k];
    const double tau_axis = dot(pt.torque - cross(pivot, pt.force), axis);
    const double p_theory = -tau_axis * omega;
    if (pt.power != 0 || p_theory != 0) {
      ++out.contact_steps;
      out.power_err = std::max(out.power_err, std::fabs(pt.power - p_theory) / std::fabs(p_theory));
      out.power_max = std::max(out.power_max, std::fabs(pt.power));
    }
  }
  const Diagnostics d1 = s.diagnostics();
  out.work = s.parts()[k].energy - w0;
  out.de_mech = d1.kinetic + d1.gravitational + d1.elastic - e0;
  out.kinetic_end = d1.kinetic;
  out.de_kp = d1.kinetic + d1.gravitational - (d0.kinetic + d0.gravitational);
  out.de_elastic = d1.elastic - d0.elastic;
  out.absorbed = s.dissipated() - cw0;
  return out;
}

TEST(MachinePart, DrivePowerIsTorqueTimesOmegaAndWorkBalancesEnergy) {
  // (a) power = -(tau_P . axis) omega at every step, with tau_P = torque - P x force the
  //     torque about a point of the axis: the engine computes -(F . v_d + tau_d . w) about the
  //     part's reference point d; the two are equal identically (v_d = w x (d - P)), so only
  //     round-off separates them: the terms are ~|tau| omega with ~1e-16 errors, and the
  //     difference of torques about d and P cancels ~|d - P| |F| ~ tau: bound 1e-10 relative.
  // (b) e = 1, mu = 0, no rolling friction: nothing dissipates, so the drive work (sum of
  //     power dt) equals the change of kinetic + gravitational + elastic energy (Hertz
  //     springs of every contact, diagnostics().elastic). Velocity Verlet conserves energy to
  //     O((dt/t_c)^2) per collision; the drive work is a right-point sum of the power
  //     (error ~dt/2 of the last power). Bound 2 % of the work, as asked.
  //     The paddle starts at 0.1 s, when the bed has fallen, and turns 3.2 rad by 0.5 s; the
  //     work it does exceeds the kinetic energy of the (ever bouncing) bed when it started.
  const PaddleRun el = paddle(1.0, 0.0, 0.1, 0.5);
  std::printf("[measured] elastic paddle: drive work %.6e J, change of mechanical energy %.6e J, rel diff %.2e; "
              "kinetic energy %.3e J at the start, %.3e J at the end; power check over %zu steps: largest rel err "
              "%.2e (max power %.3e W)\n",
              el.work, el.de_mech, rel_err(el.de_mech, el.work), el.kinetic_start, el.kinetic_end, el.contact_steps,
              el.power_err, el.power_max);
  EXPECT_GT(el.contact_steps, 1000u);
  EXPECT_LT(el.power_err, 1e-10);
  EXPECT_GT(el.work, el.kinetic_start); // a substantial input
  EXPECT_LT(rel_err(el.de_mech, el.work), 0.02);
  // the energy audit: nothing is dissipated (no dashpot at e = 1, no sliding at mu = 0)
  EXPECT_LT(std::fabs(el.absorbed), 1e-12 * el.work);
  // (c) e = 0.5, mu = 0: the normal dashpots dissipate, summed by the energy audit
  //     (Simulation::dissipated). The drive work equals the change of kinetic + gravitational
  //     + elastic energy plus the dissipated energy, within 2 % (the time-discretisation
  //     bound of (b)). The paddle starts at 0.3 s, when the bed has settled.
  const PaddleRun damp = paddle(0.5, 0.0, 0.3, 0.7);
  std::printf("[measured] damped paddle: drive work %.6e J = change of kinetic + potential + elastic %.6e J + "
              "dissipated %.6e J: rel diff %.2e\n",
              damp.work, damp.de_mech, damp.absorbed, rel_err(damp.de_mech + damp.absorbed, damp.work));
  EXPECT_GT(damp.absorbed, 0.5 * damp.work); // most of the work is dissipated
  EXPECT_LT(rel_err(damp.de_mech + damp.absorbed, damp.work), 0.02);
  // (d) e = 0.5, mu = 0.5: with Coulomb sliding the audit counts the slip power -F_t . v_t,
  //     which overstates the loss of the incremental spring model (its spring is reset to the
  //     Coulomb limit every sliding step, changing the stored energy; measured ~9 % over with
  //     friction alone). Checked one-sided: the drive work exceeds the change of mechanical
  //     energy, and the audit's dissipation is within 25 % of the difference.
  const PaddleRun dis = paddle(0.5, 0.5, 0.3, 0.7);
  std::printf("[measured] dissipative paddle: drive work %.6e J, change of mechanical energy %.6e J, audited "
              "dissipation %.6e J (work - change %.6e J); power check: largest rel err %.2e\n",
              dis.work, dis.de_mech, dis.absorbed, dis.work - dis.de_mech, dis.power_err);
  EXPECT_LT(dis.power_err, 1e-10);
  EXPECT_GT(dis.de_mech, 0);
  EXPECT_GT(dis.work, dis.de_mech);
  EXPECT_LT(rel_err(dis.absorbed, dis.work - dis.de_mech), 0.25);
}

// ---------------------------------------------------------------------------------------
// 7. Restart and thread count

/// A small impactor: a square disc (0.12 m, 8 triangles) spinning at 20 rad/s about the
/// vertical axis through (0.1, 0.1) at z = 0.05, a hammer (box mesh) hinged on it about a
/// vertical pin 4 cm off the axis, in a box of 0.2 x 0.2 m, and 150 spheres (r = 4 mm) thrown
/// down onto them. Friction, damping and a small force chunk (several chunks and cross slots).
/// Returns the hammer's part index; setup() is left to the caller.
std::uint32_t build_impactor(Simulation& s, bool stops = true) {
  s.add_box({0, 0, 0}, {0.2, 0.2, 1.0}, "rock", {"top"});
  const Vec3 c{0.1, 0.1, 0.05};
  const std::uint32_t rotor = s.add_part("rotor", {spin(c, {0, 0, 1}, 20.0, 0.02)});
  s.add_mesh(grid(c.x - 0.06, c.y - 0.06, c.z, 0.06, 2, 2, 0), "rock", rotor);
  HingeSpec h;
  h.carrier = rotor;
  h.pin = c + Vec3{0.04, 0, 0.015};
  h.axis = {0, 0, 1};
  h.mass = 0.05;
  h.centroid = c + Vec3{0.055, 0, 0.015};
  h.inertia.a = {2e-6, 0, 0, 0, 8e-6, 0, 0, 0, 8e-6};
  if (stops) {
    h.angle_min = -1.0;
    h.angle_max = 1.0;
    h.stop_restitution = 0.3;
  }
  const std::uint32_t hammer = s.add_hinged_part("hammer", h);
  s.add_mesh(box_mesh(c + Vec3{0.055, 0, 0.015}, {0.015, 0.005, 0.01}), "rock", hammer);
  const CounterRng rng(11);
  std::uint64_t q = 0;
  for (int iz = 0; iz < 6; ++iz)
    for (int iy = 0; iy < 5; ++iy)
      for (int ix = 0; ix < 5; ++ix, ++q) {
        double u[4];
        rng.uniform4(q, u);
        ParticleInit p;
        p.radius = 0.0035 + 0.001 * u[0];
        p.position = {0.06 + 0.02 * ix, 0.06 + 0.02 * iy, 0.09 + 0.011 * iz};
        p.velocity = {0.2 * (u[1] - 0.5), 0.2 * (u[2] - 0.5), -0.8 - 0.4 * u[3]};
        s.add_particle(p, "rock");
      }
  return hammer;
}

SimConfig impactor_config() {
  SimConfig cfg;
  cfg.dt = 2e-5;
  cfg.skin = 0.5e-3;
  cfg.chunk_size = 32;
  cfg.sort_every = 2;
  return cfg;
}

MaterialTable impactor_materials() { return test::one_material("rock", 1e7, kNu, kRho, 0.4, 0.5); }

TEST(MachinePart, TorqueColumnsAreAboutTheReferencePointAndTheAxialOneDrivesThePower) {
  // The impactor: a rotor about +z through c and a hammer on a pin parallel to z. The part
  // columns (sample_parts, named by part_columns_header) give the particles' torque about the
  // part's reference point (the rotor's axis point, the hammer's pin) and, both having an axis,
  // its axial component. With the axis z, the axial torque is the z component; a drive's power
  // is -axial torque x rate (the particles' torque opposes the drive when it pushes them), to
  // round-off (bound 1e-10 of the largest power, as in the paddle test).
  test::ScopedThreads threads(1);
  Simulation s(impactor_materials(), impactor_config());
  const std::uint32_t hammer = build_impactor(s);
  s.setup();
  std::map<std::string, std::size_t> col;
  {
    const std::string h = part_columns_header(s);
    std::size_t k = 0, at = 0;
    while (at < h.size()) {
      ASSERT_EQ(h[at], ',');
      const std::size_t next = std::min(h.find(',', at + 1), h.size());
      col[h.substr(at + 1, next - at - 1)] = k++;
      at = next;
    }
    EXPECT_EQ(k, 20u); // 10 a part: both have an axis
  }
  for (const char* n : {"rotor", "hammer"})
    for (const char* c : {"fx_N", "tx_Nm", "ty_Nm", "tz_Nm", "axial_torque_Nm", "power_W", "energy_J", "angle_rad"})
      ASSERT_EQ(col.count(std::string(n) + "_" + c), 1u) << n << "_" << c;
  const Vec3 c{0.1, 0.1, 0.05};
  double worst = 0, peak = 0, worst_z = 0, worst_ref = 0, peak_t = 0;
  std::size_t pushing = 0;
  for (std::size_t step = 0; step < 2500; ++step) {
    s.step();
    const std::vector<double> row = sample_parts(s);
    ASSERT_EQ(row.size(), col.size());
    auto at = [&](const std::string& name) { return row[col.at(name)]; };
    const Part& rotor = s.parts()[1];
    const Part& ha = s.parts()[hammer];
    const Vec3 pin = ha.pose.rot * ha.hinge.pin + ha.pose.d;
    const Vec3 t_rotor = rotor.torque - cross(c, rotor.force), t_hammer = ha.torque - cross(pin, ha.force);
    for (const auto& [name, t] : {std::pair{std::string("rotor"), t_rotor}, std::pair{std::string("hammer"), t_hammer}}) {
      peak_t = std::max(peak_t, norm(t));
      worst_ref = std::max(worst_ref, norm(Vec3{at(name + "_tx_Nm"), at(name + "_ty_Nm"), at(name + "_tz_Nm")} - t));
      worst_z = std::max(worst_z, std::fabs(at(name + "_axial_torque_Nm") - at(name + "_tz_Nm")));
    }
    const double p = at("rotor_power_W"), rate = rotor.pose.w.z;
    if (p != 0) ++pushing;
    peak = std::max(peak, std::fabs(p));
    worst = std::max(worst, std::fabs(p + at("rotor_axial_torque_Nm") * rate));
  }
  std::printf("[measured] torque columns over 2500 steps (%zu with rotor power): largest power %.3e W, "
              "|P + axial w| <= %.2e W; |axial - tz| <= %.2e N m, |tau - tau_ref| <= %.2e N m (largest |tau| %.3e N m)\n",
              pushing, peak, worst, worst_z, worst_ref, peak_t);
  EXPECT_GT(pushing, 100u);
  EXPECT_GT(peak, 0);
  EXPECT_LE(worst, 1e-10 * peak);
  EXPECT_GT(peak_t, 0);
  EXPECT_LE(worst_z, 1e-12 * peak_t);
  EXPECT_LE(worst_ref, 1e-12 * peak_t);
}

TEST(MachinePart, RotorAndHammerWorkBalancesEnergy) {
  // The impactor of the restart test (a disc spun up to 20 rad/s in 0.02 s, a hammer on a pin
  // on it) with e = 1, mu = 0 and no stops: nothing dissipates. The rotor's drive work (its
  // contact power) plus the work its pin does on the hammer (the hammer's part.energy: its
  // contact power plus the change of its own mechanical energy) equals the gain of the
  // particles (kinetic + gravitational + elastic) plus the hammer's own gain (it is spun up
  // with the rotor). Velocity Verlet over some hundred collisions: ~1e-4; bound 2 %.
  test::ScopedThreads threads(1);
  Simulation s(test::one_material("rock", 1e7, kNu, kRho, 1.0, 0.0), impactor_config());
  const std::uint32_t hammer = build_impactor(s, false);
  s.setup();
  const Diagnostics d0 = s.diagnostics();
  const double mech0 = s.parts()[hammer].mech_energy;
  double hammer_force = 0;
  for (int k = 0; k < 6000; ++k) { // 0.12 s
    s.step();
    hammer_force = std::max(hammer_force, norm(s.parts()[hammer].force));
  }
  const Diagnostics d1 = s.diagnostics();
  const double gain = d1.kinetic + d1.gravitational + d1.elastic - (d0.kinetic + d0.gravitational + d0.elastic);
  const double gain_hammer = s.parts()[hammer].mech_energy - mech0;
  const double w_rotor = s.parts()[1].energy, w_pin = s.parts()[hammer].energy;
  std::printf("[measured] impactor, e = 1: rotor work %.6e J + pin work %.6e J = %.6e J; particles gained %.6e J + "
              "hammer gained %.6e J = %.6e J (rel diff %.2e); largest hammer contact force %.3e N\n",
              w_rotor, w_pin, w_rotor + w_pin, gain, gain_hammer, gain + gain_hammer,
              rel_err(gain + gain_hammer, w_rotor + w_pin), hammer_force);
  EXPECT_GT(hammer_force, 1.0); // the hammer hits particles
  EXPECT_GT(gain, 0.1 * d0.kinetic);
  EXPECT_LT(rel_err(gain + gain_hammer, w_rotor + w_pin), 0.02);
}

struct MachineState {
  std::vector<ParticleId> id;
  std::vector<Vec3> x, v, w;
  std::vector<double> parts; // theta, theta_dot, force, torque, power, energy of every part
};

MachineState state_of(const Simulation& s) {
  MachineState m;
  const auto& ps = s.particles();
  m.id.assign(ps.id(), ps.id() + ps.size());
  m.x.assign(ps.x(), ps.x() + ps.size());
  m.v.assign(ps.v(), ps.v() + ps.size());
  m.w.assign(ps.w(), ps.w() + ps.size());
  for (const Part& p : s.parts())
    m.parts.insert(m.parts.end(), {p.theta, p.theta_dot, p.force.x, p.force.y, p.force.z, p.torque.x, p.torque.y,
                                   p.torque.z, p.power, p.energy});
  return m;
}

void expect_same(const MachineState& a, const MachineState& b, const char* what) {
  EXPECT_TRUE(same_bytes(a.id, b.id)) << what << ": particle order";
  EXPECT_TRUE(same_bytes(a.x, b.x)) << what << ": positions";
  EXPECT_TRUE(same_bytes(a.v, b.v)) << what << ": velocities";
  EXPECT_TRUE(same_bytes(a.w, b.w)) << what << ": angular velocities";
  EXPECT_TRUE(same_bytes(a.parts, b.parts)) << what << ": hinge angle, part forces, power or work";
}

TEST(MachineRestart, ContinuesByteIdenticalWithMovingAndHingedParts) {
  // Run 1500 steps, write the state, go on 1500 steps; a fresh simulation built the same way
  // reads the state and makes the same 1500 steps. Positions, velocities, the hinge angle and
  // rate, part forces, power and work must be the same bytes (the poses come from the law and
  // the saved hinge state; the lists are rebuilt at the saved reference positions).
  test::ScopedThreads threads(1);
  constexpr std::size_t n1 = 1500, n2 = 1500;
  Simulation a(impactor_materials(), impactor_config());
  const std::uint32_t hammer = build_impactor(a);
  a.setup();
  double hammer_force = 0; // the hammer has been hit before the checkpoint
  for (std::size_t k = 0; k < n1; ++k) {
    a.step();
    hammer_force = std::max(hammer_force, norm(a.parts()[hammer].force));
  }
  // the checkpoint holds live contacts with both parts and a swinging hammer
  const Part& ha = a.parts()[hammer];
  std::printf("[measured] at the checkpoint: %zu wall contacts, rotor |F| %.3e N, largest hammer |F| so far %.3e N, "
              "theta %.4f rad, theta' %.3f rad/s, %zu list builds, %zu wall-only builds\n",
              a.diagnostics().wall_contacts, norm(a.parts()[1].force), hammer_force, ha.theta, ha.theta_dot,
              a.neighbors().stats().builds, a.neighbors().stats().wall_builds);
  EXPECT_GT(norm(a.parts()[1].force), 0);
  EXPECT_GT(hammer_force, 0);
  EXPECT_NE(ha.theta_dot, 0);
  EXPECT_GT(a.neighbors().stats().wall_builds, 0u);
  BinaryWriter w;
  a.save_state(w);
  a.run(n2);
  Simulation b(impactor_materials(), impactor_config());
  build_impactor(b);
  BinaryReader r(w.bytes().data(), w.bytes().size(), "checkpoint");
  b.load_state(r);
  EXPECT_TRUE(r.at_end());
  b.run(n2);
  std::printf("[measured] after the restart: theta %.6f vs %.6f rad, work %.6e vs %.6e J\n", b.parts()[hammer].theta,
              a.parts()[hammer].theta, b.parts()[1].energy, a.parts()[1].energy);
  expect_same(state_of(a), state_of(b), "restart");
}

TEST(MachineRestart, OneAndTwoThreadsGiveIdenticalBytes) {
  // Same machine, 2500 steps at 1 and at 2 OpenMP threads: the part force and torque sums are
  // per chunk in chunk order, like the particle forces, so nothing may depend on the threads.
  auto run = [](int n) {
    test::ScopedThreads threads(n);
    Simulation s(impactor_materials(), impactor_config());
    build_impactor(s);
    s.setup();
    s.run(2500);
    return state_of(s);
  };
  const MachineState one = run(1), two = run(2);
  expect_same(one, two, "1 vs 2 threads");
}

} // namespace
} // namespace rubble
