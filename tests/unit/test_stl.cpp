// STL import (ASCII and binary, placement, every error path) and a sphere bouncing on a mesh
// plate as it does on the analytic plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "rubble/core/error.hpp"
#include "rubble/geometry/stl.hpp"
#include "rubble/materials/material.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/sim/wall_contact.hpp"

namespace {

using namespace rubble;
namespace fs = std::filesystem;

std::string tmp(const std::string& name) {
  return (fs::temp_directory_path() / ("rubble_stl_" + std::to_string(::getpid()) + "_" + name)).string();
}

// unit square in z = 0 as two triangles
const char* kAscii = R"(solid square
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 1 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
endsolid square
)";

void write_binary(const std::string& path, const std::vector<std::array<float, 9>>& tris, std::size_t cut = 0) {
  std::string b(80, ' ');
  const auto n = static_cast<std::uint32_t>(tris.size());
  b.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float nrm[3] = {0, 0, 1};
    b.append(reinterpret_cast<const char*>(nrm), 12);
    b.append(reinterpret_cast<const char*>(t.data()), 36);
    b.append(2, '\0');
  }
  b.resize(b.size() - cut);
  std::ofstream(path, std::ios::binary) << b;
}

std::string error_of(const std::string& path, const MeshPlacement& m = {}) {
  try {
    read_stl(path, m);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Stl, AsciiAndBinaryGiveTheSameTriangles) {
  const std::string a = tmp("a.stl"), b = tmp("b.stl");
  std::ofstream(a) << kAscii;
  write_binary(b, {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}});
  const TriangleMesh ma = read_stl(a), mb = read_stl(b);
  ASSERT_EQ(ma.triangles.size(), 2u);
  ASSERT_EQ(mb.triangles.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k)
    for (int v = 0; v < 3; ++v) EXPECT_EQ(ma.triangles[k][v], mb.triangles[k][v]); // small integers: exact in float
  EXPECT_EQ(ma.triangles[0][2], (Vec3{1, 1, 0}));
}

TEST(Stl, PlacementScalesRotatesThenTranslates) {
  const std::string a = tmp("p.stl");
  std::ofstream(a) << kAscii;
  // mm -> m, 90 degrees about z: (1, 0, 0) -> (0, 1, 0), then up by 0.5 m
  const TriangleMesh m = read_stl(a, {1e-3, {0, 0, M_PI / 2}, {0, 0, 0.5}});
  const Vec3 v = m.triangles[0][1]; // was (1, 0, 0)
  EXPECT_NEAR(v.x, 0.0, 1e-18);
  EXPECT_NEAR(v.y, 1e-3, 1e-18);
  EXPECT_EQ(v.z, 0.5);
}

TEST(Stl, ErrorsNameTheFileAndTheTriangle) {
  const std::string e = tmp("empty.stl");
  std::ofstream(e) << "";
  EXPECT_EQ(error_of(e), e + ": empty mesh file");
  const std::string t = tmp("trunc.stl");
  write_binary(t, {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}}, 10);
  EXPECT_NE(error_of(t).find(": neither ASCII STL"), std::string::npos) << error_of(t);
  const std::string d = tmp("degenerate.stl");
  write_binary(d, {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 2, 2, 0}});
  EXPECT_EQ(error_of(d).rfind(d + ": triangle 2 is degenerate (zero area)", 0), 0u) << error_of(d);
  const std::string n = tmp("nan.stl");
  write_binary(n, {{0, 0, 0, NAN, 0, 0, 1, 1, 0}});
  EXPECT_EQ(error_of(n).rfind(n + ": triangle 1 has a non-finite coordinate", 0), 0u) << error_of(n);
  const std::string a = tmp("open.stl");
  std::string txt = kAscii;
  std::ofstream(a) << txt.substr(0, txt.find("endfacet\nendsolid"));
  EXPECT_EQ(error_of(a), a + ": truncated: triangle 2 has no 'endfacet'");
  EXPECT_EQ(error_of(tmp("missing.stl")), tmp("missing.stl") + ": cannot open the mesh file");
  std::ofstream(a) << kAscii;
  EXPECT_EQ(error_of(a, {0.0, {}, {}}), a + ": scale = 0 must be > 0");
}

double rebound_speed(bool mesh, double x0, double y0) {
  MaterialTable t;
  t.add({"rock", 1e8, 0.3, 2500});
  t.set_pair("rock", "rock", {0.5, 0.5, 0.0});
  SimConfig cfg;
  cfg.dt = 2e-6;
  cfg.gravity = {0, 0, 0};
  Simulation s(t, cfg);
  if (mesh) {
    const std::string a = tmp("bounce.stl");
    std::ofstream(a) << kAscii;
    s.add_mesh(read_stl(a, {0.1, {}, {-0.05, -0.05, 0}}).triangles, "rock"); // 0.1 m square around 0
  } else {
    s.add_plane({0, 0, 0}, {0, 0, 1}, "rock");
  }
  ParticleInit p;
  p.radius = 0.005;
  p.position = {x0, y0, 0.0052};
  p.velocity = {0, 0, -1};
  s.add_particle(p, "rock");
  s.setup();
  s.run(3000); // contact lasts ~ 0.1 ms = 50 steps
  return s.particles().v()[0].z;
}

TEST(Stl, SphereOnAMeshPlateReboundsAsOnThePlane) {
  // face contact, and on the diagonal shared by the two triangles (x = y), where only one
  // contact must act: the rebound equals the analytic plane's to round-off; 0.5 % is the
  // issue's tolerance. A double contact on the edge would give a stiffer, different rebound.
  // (two coinciding contacts would double both spring and dashpot and over-damp the rebound)
  const double plane = rebound_speed(false, 0.02, -0.01);
  EXPECT_NEAR(plane, 0.5, 0.01); // restitution e = 0.5
  EXPECT_NEAR(rebound_speed(true, 0.02, -0.01) / plane, 1.0, 5e-3); // inside one triangle
  EXPECT_NEAR(rebound_speed(true, 0.01, 0.01) / plane, 1.0, 5e-3);  // on the shared diagonal
}

TEST(Stl, DiagnosticsCountAnEdgeOrVertexContactOnceAsTheForceLoopDoes) {
  // a sphere touching the diagonal shared by the plate's two triangles, or the corner they
  // share, is one contact in the force loop (sim/wall_contact.hpp); diagnostics() counts it
  // the same way, not once per triangle
  auto wall_contacts = [](Vec3 at) {
    MaterialTable t;
    t.add({"rock", 1e8, 0.3, 2500});
    t.set_pair("rock", "rock", {0.5, 0.5, 0.0});
    SimConfig cfg;
    cfg.dt = 2e-6;
    cfg.gravity = {0, 0, 0};
    Simulation s(t, cfg);
    const std::string a = tmp("diag.stl");
    std::ofstream(a) << kAscii;
    s.add_mesh(read_stl(a, {0.1, {}, {-0.05, -0.05, 0}}).triangles, "rock"); // diagonal x = y
    ParticleInit p;
    p.radius = 0.005;
    p.position = at;
    s.add_particle(p, "rock");
    s.setup();
    return s.diagnostics().wall_contacts;
  };
  EXPECT_EQ(wall_contacts({0.02, -0.01, 0.0049}), 1u);    // on one face
  EXPECT_EQ(wall_contacts({0.01, 0.01, 0.0049}), 1u);     // on the shared edge
  EXPECT_EQ(wall_contacts({-0.052, -0.052, 0.003}), 1u);  // at the shared corner (vertex)
  EXPECT_EQ(wall_contacts({0.01, 0.01, 0.0051}), 0u);     // clear of the plate
}

TEST(Stl, MeshOnARotatingPartSetsUpAndTurns) {
  // regression: setup() moved the parts (WallIndex::set_pose) before the wall index existed
  MaterialTable t;
  t.add({"rock", 1e8, 0.3, 2500});
  t.set_pair("rock", "rock", {0.5, 0.5, 0.0});
  SimConfig cfg;
  cfg.dt = 2e-6;
  Simulation s(t, cfg);
  const std::string a = tmp("turn.stl");
  std::ofstream(a) << kAscii;
  MotionLaw spin;
  spin.axis = {0, 0, 1};
  spin.rate = 1.0; // rad/s about z through the origin
  s.add_mesh(read_stl(a, {0.1, {}, {-0.05, -0.05, 0}}).triangles, "rock", s.add_part("plate", {spin}));
  ParticleInit p;
  p.radius = 0.005;
  p.position = {0.01, 0.02, 0.0049}; // resting on the plate
  s.add_particle(p, "rock");
  s.setup();
  s.run(1000);
  const double th = 1000 * 2e-6; // rad
  const Vec3 c = s.walls()[0].b; // rest (0.05, -0.05, 0)
  EXPECT_NEAR(c.x, 0.05 * std::cos(th) + 0.05 * std::sin(th), 1e-12);
  EXPECT_NEAR(c.y, 0.05 * std::sin(th) - 0.05 * std::cos(th), 1e-12);
  EXPECT_TRUE(std::isfinite(s.parts()[1].torque.z));
}

TEST(WallFilter, PlaneShortcutCountsWhatTheClosestPointCounts) {
  // WallContactFilter rejects a triangle whose plane is further than r (1 + 1e-9) from the
  // centre before it looks for the closest point. A lone triangle (no neighbours: every edge
  // and vertex a boundary) counts exactly where the closest point's gap is in (0, r). Points
  // all around a tilted triangle, and points over its face at r (1 -+ 1e-12) and r (1 -+ 2e-9)
  // from its plane, where the shortcut is closest to deciding: the filter must agree at
  // every one of them (the shortcut's margin is 1e-9 r, rounding is ~1e-15 r).
  const Vec3 a{0.01, -0.02, 0.003}, b{0.07, 0.01, -0.004}, c{-0.01, 0.05, 0.02};
  WallElement w;
  w.kind = WallKind::Triangle;
  w.point = a, w.b = b, w.c = c;
  const Vec3 nrm = cross(b - a, c - a);
  w.normal = (1.0 / norm(nrm)) * nrm;
  const double r = 0.006;
  auto reference = [&](Vec3 x) {
    Vec3 cp;
    Feature f;
    const double gap = wall_distance(w, x, cp, f);
    return gap < r && gap > 0;
  };
  auto filter = [&](Vec3 x) {
    WallContactFilter fl(r);
    Vec3 cp;
    double gap;
    return fl.counts(&w, 0, x, cp, gap, nullptr, nullptr);
  };
  std::mt19937_64 gen(20261218);
  std::uniform_real_distribution<double> u(-0.03, 0.09);
  int mismatches = 0, counted = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 x{u(gen), u(gen), 0.2 * u(gen)};
    const bool ref = reference(x);
    counted += ref ? 1 : 0;
    mismatches += ref != filter(x) ? 1 : 0;
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(counted, 1000); // the box holds contacts of every kind, not only misses
  const Vec3 centre = (1.0 / 3.0) * (a + b + c);
  for (const double s : {1 - 2e-9, 1 - 1e-12, 1 + 1e-12, 1 + 2e-9})
    for (const double side : {1.0, -1.0}) {
      const Vec3 x = centre + (side * s * r) * w.normal;
      EXPECT_EQ(filter(x), s < 1) << "at " << s << " r on side " << side;
      EXPECT_EQ(filter(x), reference(x));
    }
}

// A step that searches no list places only the listed elements of a moving part; the feature
// rule reads the neighbour across an edge beside them, which may still stand at an older pose.
// A convex ridge of two triangles on a part turned 30 degrees about z and moved: a sphere over
// the ridge touches the shared edge, which counts once, for the triangle of lower index, when
// the rule finds the neighbour closest at the same point. With the neighbour left at its rest
// pose the rule finds no such thing and drops the contact (the case the test must be able to
// see); with WallPoses it places the neighbour itself and decides as with both placed, to the
// bit.
TEST(WallFilter, PlacesTheNeighbourThatALazyStepLeftBehind) {
  auto triangle = [](Vec3 a, Vec3 b, Vec3 c) {
    WallElement w;
    w.kind = WallKind::Triangle;
    w.part = 1;
    w.point = a, w.b = b, w.c = c;
    const Vec3 n = cross(b - a, c - a);
    w.normal = (1.0 / norm(n)) * n;
    return w;
  };
  // the ridge along y at z = 0, sloping down to +x and to -x; edge ab of each is the shared one
  std::vector<WallElement> rest{triangle({0, -1, 0}, {0, 1, 0}, {1, 0, -0.4}),
                                triangle({0, 1, 0}, {0, -1, 0}, {-1, 0, -0.4})};
  rest[0].nbr[0] = 1;
  rest[1].nbr[0] = 0;
  RigidState pose = rotation_about({0, 0, 0}, {0, 0, 1}, M_PI / 6, 0, 0);
  pose.d = {0.2, 0.1, 0.05};
  const std::vector<RigidState> poses{RigidState{rotation_about({0, 0, 0}, {0, 0, 1}, 0, 0, 0)}, pose};
  const std::vector<unsigned char> moving{0, 1};
  std::vector<WallElement> placed = rest, lazy = rest;
  for (WallElement& w : placed) place_element(rest[&w - placed.data()], pose, w);
  place_element(rest[0], pose, lazy[0]); // the listed element placed, its neighbour not
  const double r = 0.1;
  const Vec3 x = pose.rot * Vec3{0, 0.2, 0.09} + pose.d; // 0.09 above the edge: touching it
  auto decide = [&](const std::vector<WallElement>& wall, const WallPoses& wp, Vec3& cp, double& gap) {
    WallContactFilter fl(r);
    return fl.counts(wall.data(), 0, x, cp, gap, nullptr, nullptr, wp);
  };
  Vec3 cp_placed, cp_stale, cp_lazy;
  double gap_placed = 0, gap_stale = 0, gap_lazy = 0;
  EXPECT_TRUE(decide(placed, {}, cp_placed, gap_placed));
  EXPECT_NEAR(gap_placed, 0.09, 1e-12);
  EXPECT_FALSE(decide(lazy, {}, cp_stale, gap_stale)); // the stale neighbour: the contact lost
  EXPECT_TRUE(decide(lazy, {rest.data(), poses.data(), moving.data()}, cp_lazy, gap_lazy));
  EXPECT_EQ(cp_lazy, cp_placed);
  EXPECT_EQ(gap_lazy, gap_placed);
  // and the neighbour itself, placed from its rest pose, is the placed one to the bit
  const WallElement b = WallPoses{rest.data(), poses.data(), moving.data()}.at(lazy.data(), 1);
  EXPECT_EQ(b.point, placed[1].point);
  EXPECT_EQ(b.b, placed[1].b);
  EXPECT_EQ(b.c, placed[1].c);
  EXPECT_EQ(b.normal, placed[1].normal);
}

} // namespace
