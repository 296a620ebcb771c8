// Machine geometry generators (src/rubble/geometry/generators.hpp) and their parameter table,
// mass properties of closed meshes, OBJ import, STL export, and the scenario's `generator`
// geometry. Every number is compared with a value computed here from geometry, independently
// of the code under test, to a tolerance stated beside it. Unless said otherwise the
// tolerance is round-off: a sum of a few dozen to a few thousand terms each rounded to half
// an ulp (1.1e-16 relative) stays far below 1e-12 relative, while any mistake in a formula
// (a missing face, a wrong winding, a wrong factor) shows up at the percent level.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/geometry/generator_table.hpp"
#include "rubble/geometry/generators.hpp"
#include "rubble/geometry/mass_properties.hpp"
#include "rubble/geometry/obj.hpp"
#include "rubble/geometry/stl.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/study/scenario_run.hpp"

namespace {

using namespace rubble;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kRound = 1e-12; // relative round-off tolerance, see the file comment

/// The test's files go to one folder under the system's temp folder, removed at the end.
fs::path tmp_dir() { return fs::temp_directory_path() / ("rubble_gen_" + std::to_string(::getpid())); }

std::string tmp(const std::string& name) {
  fs::create_directories(tmp_dir());
  return (tmp_dir() / name).string();
}

class RemoveTmp : public ::testing::Environment {
public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(tmp_dir(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveTmp = ::testing::AddGlobalTestEnvironment(new RemoveTmp);

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

double area(const TriangleMesh& m) {
  double a = 0;
  for (const auto& t : m.triangles) a += 0.5 * norm(cross(t[1] - t[0], t[2] - t[0]));
  return a;
}

Vec3 unit_normal(const std::array<Vec3, 3>& t) {
  const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
  const double l = norm(n);
  return {n.x / l, n.y / l, n.z / l}; // divided: a normal along an axis comes out exactly +-1
}

std::vector<Vec3> vertices(const TriangleMesh& m) {
  std::vector<Vec3> out;
  for (const auto& t : m.triangles) out.insert(out.end(), t.begin(), t.end());
  return out;
}

/// Sorted distinct values of one coordinate over all vertices.
std::vector<double> distinct(const TriangleMesh& m, double Vec3::*c) {
  std::set<double> s;
  for (const Vec3& v : vertices(m)) s.insert(v.*c);
  return {s.begin(), s.end()};
}

/// Total length of the edges used by exactly one triangle (exact vertex matching). For a
/// conforming triangulation of a region (no overlaps, gaps or T-junctions) this is the length
/// of the region's boundary; a T-junction would leave inner edges used once and add to it.
double boundary_length(const TriangleMesh& m) {
  using Key = std::tuple<double, double, double>;
  auto key = [](Vec3 v) { return Key{v.x, v.y, v.z}; };
  std::map<std::pair<Key, Key>, int> uses;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) {
      Key a = key(t[e]), b = key(t[(e + 1) % 3]);
      if (b < a) std::swap(a, b);
      ++uses[{a, b}];
    }
  double len = 0;
  for (const auto& [e, n] : uses)
    if (n == 1) {
      const Vec3 a{std::get<0>(e.first), std::get<1>(e.first), std::get<2>(e.first)};
      const Vec3 b{std::get<0>(e.second), std::get<1>(e.second), std::get<2>(e.second)};
      len += norm(b - a);
    }
  return len;
}

TriangleMesh join(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  m.triangles.insert(m.triangles.end(), b.triangles.begin(), b.triangles.end());
  return m;
}

/// The message of the InputError `f` throws, or a note that none was thrown.
template <class F> std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// The parameter named by the ParameterError `f` throws.
template <class F> std::string parameter_of(F f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.parameter();
  }
  return "(no ParameterError)";
}

/// Polygon prism (the cylinder generator's solid): volume and inertia from the fan of n
/// isosceles triangles of legs r and apex angle t = 2 pi / n: area n/2 r^2 sin t, polar
/// moment of each triangle about the apex A/6 (|v1|^2 + |v2|^2 + v1.v2) = A r^2 (2 + cos t)/6.
struct Prism {
  double volume, izz, ixx; // inertia about the centroid, per unit density
};
Prism prism(double r, double len, int n) {
  const double t = 2 * kPi / n, a = 0.5 * n * r * r * std::sin(t), v = a * len;
  const double jz = v * r * r * (2 + std::cos(t)) / 6; // the n-gon's in-plane second moment is isotropic
  return {v, jz, 0.5 * jz + v * len * len / 12};
}

// ---------------------------------------------------------------------------------------------
// closedness

TEST(Generators, ClosedSolidsAreClosedAndOpenOnesAreNot) {
  // the generators reuse each vertex's coordinates bit for bit, so tol = 0 (exact) must hold
  const std::vector<std::pair<std::string, TriangleMesh>> closed = {
      {"box", box({0.3, 0.5, 0.7})},
      {"cylinder", cylinder({0.2, 0.5, 7})},
      {"inward cylinder", cylinder({0.2, 0.5, 12, true, true, true})},
      {"grate", grate({0.02, 0.05, 0.6, 0.035, 5})},
      {"rotor", rotor({0.4, 0.03, 4, 0.15, 0.3, 0.02, 4})},
      {"hammer", hammer(0.3, 0.1, 0.04, 0.03)},
      {"single-sided hammer", single_sided_hammer(0.3, 0.1, 0.04, 0.03, 0.6, 0.09, -1)},
      {"single-sided hammer, +y face", single_sided_hammer(0.3, 0.1, 0.04, 0.03, 0.6, 0.09, 1)},
  };
  for (const auto& [name, m] : closed) {
    EXPECT_TRUE(is_closed(m, 0.0)) << name;
    EXPECT_TRUE(is_closed(m, 1e-9)) << name;
  }
  const std::vector<std::pair<std::string, TriangleMesh>> open = {
      {"box open top", box({0.3, 0.5, 0.7}, {"top"})},
      {"cylinder without a cap", cylinder({0.2, 0.5, 7, true, false})},
      {"plate", plate(1, 1, 3, 2)},
      {"slotted plate", slotted_plate({1, 0.6, 0.1, 0.04, 4, 3})},
      {"pouring stand", pouring_stand({{0.4, 0.3, 0.3}, {0.6, 0.5, 0.25}, 0.5, 0.1, 0.2})},
      {"jaw plate", jaw_plate({0.4, 0.3, 0.2, 0.03, JawSide::Fixed})},
  };
  for (const auto& [name, m] : open) EXPECT_FALSE(is_closed(m, 1e-9)) << name;
  // one triangle turned round: every edge still used twice, but one pair runs the same way
  TriangleMesh b = box({1, 1, 1});
  std::swap(b.triangles[3][1], b.triangles[3][2]);
  EXPECT_FALSE(is_closed(b, 0.0));
  // two boxes sharing an edge: that edge is used four times
  const TriangleMesh two = join(box({1, 1, 1}), place_mesh(box({1, 1, 1}), {1, {}, {1, 1, 0}}));
  EXPECT_FALSE(is_closed(two, 0.0));
  EXPECT_FALSE(is_closed(TriangleMesh{}, 0.0));
}

TEST(Generators, ClosednessToleranceWeldsNearbyVertices) {
  TriangleMesh b = box({1, 1, 1});
  b.triangles[0][0].x += 1e-12; // one corner copy off by 1e-12 m
  EXPECT_FALSE(is_closed(b, 0.0));
  EXPECT_TRUE(is_closed(b, 1e-9));
  EXPECT_FALSE(is_closed(b, 1e-13));
}

// ---------------------------------------------------------------------------------------------
// mass properties

TEST(MassProperties, BoxVolumeCentroidAndInertia) {
  const double a = 0.3, b = 0.5, c = 0.7, rho = 7850, m = rho * a * b * c;
  const MassProperties p = mass_properties(box({a, b, c}), rho);
  EXPECT_LT(rel(p.volume, a * b * c), kRound);
  EXPECT_LT(rel(p.mass, m), kRound);
  EXPECT_LT(norm(p.centroid), kRound * c);
  EXPECT_LT(rel(p.inertia[0], m * (b * b + c * c) / 12), kRound);
  EXPECT_LT(rel(p.inertia[4], m * (a * a + c * c) / 12), kRound);
  EXPECT_LT(rel(p.inertia[8], m * (a * a + b * b) / 12), kRound);
  for (int k : {1, 2, 3, 5, 6, 7}) EXPECT_LT(std::fabs(p.inertia[k]), kRound * p.inertia[8]) << k;

  // far from the origin and turned 90 degrees about z: the centroid moves with it, the
  // inertia about it keeps its values with x and y swapped. Coordinates near 100 m carry
  // 1.4e-14 m of round-off, 5e-14 of the 0.3 m edge: 1e-11 relative holds it.
  const Vec3 far{100, -50, 20};
  const MassProperties q = mass_properties(place_mesh(box({a, b, c}), {1, {0, 0, kPi / 2}, far}), rho);
  EXPECT_LT(norm(q.centroid - far), kRound * norm(far));
  EXPECT_LT(rel(q.volume, a * b * c), 1e-11);
  EXPECT_LT(rel(q.inertia[0], p.inertia[4]), 1e-11);
  EXPECT_LT(rel(q.inertia[4], p.inertia[0]), 1e-11);
  EXPECT_LT(rel(q.inertia[8], p.inertia[8]), 1e-11);
  EXPECT_LT(std::fabs(q.inertia[1]), 1e-11 * q.inertia[8]);
}

TEST(MassProperties, CylinderIsTheExactPolygonPrism) {
  const double r = 0.2, len = 0.5, rho = 2500;
  for (int n : {3, 7, 48, 1000}) {
    const MassProperties p = mass_properties(cylinder({r, len, n}), rho);
    const Prism e = prism(r, len, n);
    EXPECT_LT(rel(p.volume, e.volume), kRound) << n;
    EXPECT_LT(rel(p.inertia[8], rho * e.izz), kRound) << n;
    EXPECT_LT(rel(p.inertia[0], rho * e.ixx), kRound) << n;
    EXPECT_LT(rel(p.inertia[4], rho * e.ixx), kRound) << n;
    EXPECT_LT(norm(p.centroid), kRound * len) << n;
  }
  // and it converges to the circular cylinder as the polygon factor n/(2 pi) sin(2 pi/n):
  // 1 - (2 pi/n)^2/6 to leading order, 6.6e-6 short for n = 1000
  const double v1000 = mass_properties(cylinder({r, len, 1000}), rho).volume;
  const double factor = 1000 / (2 * kPi) * std::sin(2 * kPi / 1000);
  EXPECT_LT(rel(v1000, kPi * r * r * len * factor), kRound);
  EXPECT_NEAR(1 - factor, std::pow(2 * kPi / 1000, 2) / 6, 1e-10);
}

TEST(MassProperties, SingleSidedHammerKeepsItsFractionAndLeansToItsFace) {
  // the paper's redesign: 60 % of the mass; an L-shaped section = neck rectangle + face band
  const double L = 0.28, W = 0.16, T = 0.12, e = 0.05, neck = 0.1, keep = 0.6, rho = 7800;
  const double band = (keep * L - neck) * W / (L - neck); // neck W + (L - neck) band = keep L W
  const double a1 = neck * W, a2 = (L - neck) * band;
  const double cx = (a1 * (neck / 2 - e) + a2 * ((neck + L) / 2 - e)) / (a1 + a2);
  const double cy = (a1 * 0 + a2 * (-W / 2 + band / 2)) / (a1 + a2); // band on the -y face
  for (int face : {-1, 1}) {
    const MassProperties p = mass_properties(single_sided_hammer(L, W, T, e, keep, neck, face), rho);
    EXPECT_LT(rel(p.mass, keep * rho * L * W * T), kRound) << face;
    EXPECT_LT(rel(p.centroid.x, cx), kRound) << face;
    EXPECT_LT(rel(p.centroid.y, face * -cy), kRound) << face; // mirrored for the +y face
    EXPECT_LT(std::fabs(p.centroid.z), kRound * L) << face;
  }
  // a neck too long for the mass: the band would have to be negative
  EXPECT_EQ(parameter_of([] { single_sided_hammer(0.28, 0.16, 0.12, 0.05, 0.3, 0.2, -1); }), "keep");
}

TEST(MassProperties, HammerAboutThePinByTheParallelAxisTheorem) {
  const double L = 0.3, W = 0.1, T = 0.04, e = 0.03, rho = 7850, m = rho * L * W * T;
  const MassProperties p = mass_properties(hammer(L, W, T, e), rho);
  EXPECT_LT(rel(p.mass, m), kRound);
  EXPECT_LT(rel(p.centroid.x, L / 2 - e), kRound);
  EXPECT_LT(std::fabs(p.centroid.y) + std::fabs(p.centroid.z), kRound * L);
  // inertia about the pin (the origin): I_pin = I_c + m (|d|^2 1 - d d^T), d = centroid
  const Vec3 d = p.centroid;
  const double dd[3] = {d.x, d.y, d.z};
  double pin[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pin[3 * i + j] = p.inertia[3 * i + j] + m * ((i == j ? norm2(d) : 0) - dd[i] * dd[j]);
  // directly: integral of x^2 over x in [-e, L - e] is ((L - e)^3 + e^3)/3 per unit area
  const double x2 = rho * W * T * (std::pow(L - e, 3) + std::pow(e, 3)) / 3;
  EXPECT_LT(rel(pin[8], x2 + m * W * W / 12), kRound); // about the pin axis: what the hammer swings with
  EXPECT_LT(rel(pin[4], x2 + m * T * T / 12), kRound);
  EXPECT_LT(rel(pin[0], m * (W * W + T * T) / 12), kRound);
  EXPECT_LT(std::fabs(pin[1]) + std::fabs(pin[2]) + std::fabs(pin[5]), kRound * pin[8]);
}

TEST(MassProperties, Errors) {
  EXPECT_NE(error_of([] { mass_properties(box({1, 1, 1}, {"top"}), 1000); }).find("is not closed"), std::string::npos);
  EXPECT_NE(error_of([] { mass_properties(cylinder({1, 1, 8, true, true, true}), 1000); }).find("wind inward"),
            std::string::npos);
  EXPECT_EQ(error_of([] { mass_properties(box({1, 1, 1}), -1); }), "mass properties: density = -1 kg/m3 must be > 0");
  EXPECT_EQ(error_of([] { mass_properties(TriangleMesh{}, 1); }), "mass properties: the mesh has no triangles");
}

// ---------------------------------------------------------------------------------------------
// the generators' geometry

TEST(Generators, BoxFacesAndOutwardNormals) {
  const TriangleMesh b = box({2, 4, 6}, {"top", "xmin"});
  EXPECT_EQ(b.triangles.size(), 8u); // two triangles for each of the four faces left
  for (const auto& t : b.triangles) {
    const Vec3 c = (1.0 / 3) * (t[0] + t[1] + t[2]), n = unit_normal(t);
    EXPECT_GT(dot(n, c), 0) << "face centre " << c.x << " " << c.y << " " << c.z; // outward: away from the centre
    EXPECT_FALSE(t[0].z == 3 && t[1].z == 3 && t[2].z == 3);                      // top is open
    EXPECT_FALSE(t[0].x == -1 && t[1].x == -1 && t[2].x == -1);                   // xmin is open
  }
  EXPECT_EQ(parameter_of([] { box({1, 1, 1}, {"lid"}); }), "open");
  EXPECT_EQ(parameter_of([] { box({1, 0, 1}); }), "size");
}

TEST(Generators, PlateCellsAndArea) {
  const TriangleMesh p = plate(1.2, 0.8, 30, 20);
  EXPECT_EQ(p.triangles.size(), 2u * 30 * 20);
  EXPECT_LT(rel(area(p), 1.2 * 0.8), kRound);
  EXPECT_LT(rel(boundary_length(p), 2 * (1.2 + 0.8)), kRound); // conforming: only the rim is used once
  for (const auto& t : p.triangles) EXPECT_EQ(unit_normal(t).z, 1.0);
  EXPECT_EQ(distinct(p, &Vec3::x).size(), 31u);
  EXPECT_EQ(parameter_of([] { plate(1, 1, 0, 1); }), "nx");
}

TEST(Generators, GrateGapMeasuredFromTheVertices) {
  const double w = 0.02, h = 0.05, len = 0.6, g = 0.035;
  const TriangleMesh gr = grate({w, h, len, g, 5});
  EXPECT_EQ(gr.triangles.size(), 5u * 12);
  const auto xs = distinct(gr, &Vec3::x); // bar k spans [xs[2k], xs[2k+1]]
  ASSERT_EQ(xs.size(), 10u);
  const double total = 5 * w + 4 * g;
  // each x is -total/2 + k pitch (+ w): a few roundings of numbers <= total
  const double tol = 4 * std::numeric_limits<double>::epsilon() * total;
  EXPECT_NEAR(xs.front(), -total / 2, tol);
  EXPECT_NEAR(xs.back(), total / 2, tol);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(xs[2 * k + 1] - xs[2 * k], w, tol) << "bar " << k;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(xs[2 * k + 2] - xs[2 * k + 1], g, tol) << "gap " << k;
  EXPECT_EQ(distinct(gr, &Vec3::z), (std::vector<double>{-h, 0}));
  EXPECT_EQ(distinct(gr, &Vec3::y), (std::vector<double>{-len / 2, len / 2}));

  // from a width: as many bars as fit; an exact fit keeps its last bar
  EXPECT_EQ(grate({w, h, len, g, 0, 0.5}).triangles.size(), 12u * 9); // (0.5 + g)/(w + g) = 9.73
  EXPECT_EQ(grate({w, h, len, g, 0, total}).triangles.size(), 12u * 5);
  EXPECT_EQ(parameter_of([&] { grate({w, h, len, g, 3, 0.5}); }), "width");   // both
  EXPECT_EQ(parameter_of([&] { grate({w, h, len, g, 0, 0}); }), "count");     // neither
  EXPECT_EQ(parameter_of([&] { grate({w, h, len, 0, 3}); }), "gap");
  EXPECT_EQ(parameter_of([&] { grate({w, h, len, g, 0, 0.01}); }), "width");  // narrower than a bar
}

TEST(Generators, SlottedPlateIsThePlateMinusTheSlots) {
  const double X = 1.0, Y = 0.6, sx = 0.1, sy = 0.04;
  for (const SlottedPlateParams& p : {SlottedPlateParams{X, Y, sx, sy, 4, 3}, SlottedPlateParams{X, Y, sx, sy, 4, 3, 0.2, 0.15},
                                      SlottedPlateParams{X, Y, sx, sy, 1, 1}}) {
    const TriangleMesh m = slotted_plate(p);
    const double nslots = p.slots_x * p.slots_y;
    EXPECT_LT(rel(area(m), X * Y - nslots * sx * sy), kRound);
    // conforming: the edges used once are the rim and the slots' edges, nothing inside
    EXPECT_LT(rel(boundary_length(m), 2 * (X + Y) + nslots * 2 * (sx + sy)), kRound);
    // no triangle over a slot: slot centres at (i - (n-1)/2) pitch
    const double px = p.pitch_x > 0 ? p.pitch_x : X / p.slots_x, py = p.pitch_y > 0 ? p.pitch_y : Y / p.slots_y;
    for (const auto& t : m.triangles) {
      const Vec3 c = (1.0 / 3) * (t[0] + t[1] + t[2]);
      EXPECT_EQ(c.z, 0);
      EXPECT_EQ(unit_normal(t).z, 1.0);
      for (int i = 0; i < p.slots_x; ++i)
        for (int j = 0; j < p.slots_y; ++j) {
          const double cx = (i - 0.5 * (p.slots_x - 1)) * px, cy = (j - 0.5 * (p.slots_y - 1)) * py;
          EXPECT_FALSE(std::fabs(c.x - cx) < sx / 2 && std::fabs(c.y - cy) < sy / 2);
        }
    }
  }
  EXPECT_EQ(parameter_of([] { slotted_plate({1, 0.6, 0.3, 0.04, 4, 3}); }), "pitch_x"); // 0.25 pitch < 0.3 slot
  EXPECT_EQ(parameter_of([] { slotted_plate({1, 0.6, 0.1, 0.04, 4, 3, 0.31}); }), "slot_x"); // 4 slots span 1.03 m
}

TEST(Generators, CylinderFrameCapsAndInward) {
  const TriangleMesh c = cylinder({0.2, 0.5, 10});
  EXPECT_EQ(c.triangles.size(), 40u);
  for (const Vec3& v : vertices(c)) {
    EXPECT_TRUE(v.z == -0.25 || v.z == 0.25);
    const double r = std::hypot(v.x, v.y);
    EXPECT_TRUE(r == 0 || std::fabs(r - 0.2) < kRound * 0.2);
  }
  EXPECT_EQ(c.triangles[0][0], (Vec3{0.2, 0, -0.25})); // first vertex at angle 0 (+x)
  EXPECT_EQ(cylinder({0.2, 0.5, 10, false, false}).triangles.size(), 20u);
  // a drum shell: side normals point at the axis
  for (const auto& t : cylinder({1.0, 2.0, 24, false, false, true}).triangles) {
    const Vec3 m = (1.0 / 3) * (t[0] + t[1] + t[2]);
    EXPECT_LT(dot(unit_normal(t), Vec3{m.x, m.y, 0}), 0);
  }
  EXPECT_EQ(parameter_of([] { cylinder({0.2, 0.5, 2}); }), "segments");
  EXPECT_EQ(error_of([] { cylinder({0.2, 0.5, 2}); }), "cylinder: segments = 2 must be >= 3");
  EXPECT_EQ(error_of([] { cylinder({-0.2, 0.5, 8}); }), "cylinder: radius = -0.2 m must be > 0");
}

TEST(Generators, RotorPinsAtTheirRadiusAndAngles) {
  const RotorParams p{0.4, 0.03, 4, 0.15, 0.3, 0.02, 4, 10 * kPi / 180, 48, 16};
  const auto pins = rotor_pin_positions(p);
  ASSERT_EQ(pins.size(), 3u * 4); // 3 gaps between 4 discs, 4 pins in each
  for (std::size_t k = 0; k < pins.size(); ++k) {
    const Vec3 q = pins[k];
    EXPECT_LT(rel(std::hypot(q.x, q.y), 0.3), kRound) << k;
    const double want = 10 * kPi / 180 + 2 * kPi * static_cast<double>(k % 4) / 4;
    EXPECT_NEAR(std::remainder(std::atan2(q.y, q.x) - want, 2 * kPi), 0, 1e-14) << k; // atan2 to a few ulp
    // halfway between discs i and i + 1, centred at (i - 1.5) 0.15
    const double zi = (static_cast<double>(k / 4) - 1.5) * 0.15;
    EXPECT_NEAR(q.z, zi + 0.075, 1e-15) << k;
  }
  // discs and pins touch without overlapping: the volume is the sum of the parts, and so is
  // the inertia about the axis (pins by the parallel axis theorem, d = pin circle radius)
  const double rho = 7000;
  const MassProperties mp = mass_properties(rotor(p), rho);
  const Prism disc = prism(0.4, 0.03, 48), pin = prism(0.02, 0.15 - 0.03, 16);
  EXPECT_LT(rel(mp.volume, 4 * disc.volume + 12 * pin.volume), kRound);
  EXPECT_LT(rel(mp.inertia[8], rho * (4 * disc.izz + 12 * (pin.izz + pin.volume * 0.09))), kRound);
  EXPECT_LT(norm(mp.centroid), kRound * 0.4);
  // the pins end on the disc faces: the lowest vertex near the first pin's axis (only pin
  // vertices are there; the discs' lie on their rims and axis) is on the first disc's top face
  double zmin_pin = 1;
  for (const Vec3& v : vertices(rotor(p)))
    if (std::hypot(v.x - pins[0].x, v.y - pins[0].y) < 0.021) zmin_pin = std::min(zmin_pin, v.z);
  EXPECT_NEAR(zmin_pin, -1.5 * 0.15 + 0.015, 1e-15);

  RotorParams bad = p;
  bad.pin_circle_radius = 0.39; // + 0.02 pin radius beyond the 0.4 m disc
  EXPECT_EQ(parameter_of([&] { rotor(bad); }), "pin_circle_radius");
  bad = p;
  bad.disc_spacing = 0.03;
  EXPECT_EQ(parameter_of([&] { rotor_pin_positions(bad); }), "disc_spacing");
  bad = p;
  bad.pin_radius = 0.25; // 4 pins of 0.25 m at 0.3 m overlap (need 0.3 sin 45 > r)
  bad.pin_circle_radius = 0.1;
  EXPECT_EQ(parameter_of([&] { rotor(bad); }), "pin_radius");
}

TEST(Generators, HammerFrame) {
  const TriangleMesh h = hammer(0.3, 0.1, 0.04, 0.03);
  EXPECT_EQ(distinct(h, &Vec3::x), (std::vector<double>{-0.03, 0.3 - 0.03}));
  EXPECT_EQ(distinct(h, &Vec3::y), (std::vector<double>{-0.05, 0.05}));
  EXPECT_EQ(distinct(h, &Vec3::z), (std::vector<double>{-0.02, 0.02}));
  EXPECT_EQ(parameter_of([] { hammer(0.3, 0.1, 0.04, 0.3); }), "pin_offset");
  EXPECT_EQ(error_of([] { hammer(0.3, 0.1, 0.04, 0); }),
            "hammer: pin_offset = 0 m must lie in (0, length = 0.3 m): the pin is in the blade");
}

TEST(Generators, JawPlatesOutletGapFromTheVertices) {
  const double H = 0.4, W = 0.3, a = 12 * kPi / 180, g = 0.03;
  for (int teeth : {0, 5}) {
    const double depth = teeth ? 0.01 : 0;
    const TriangleMesh f = jaw_plate({H, W, a, g, JawSide::Fixed, teeth, depth});
    const TriangleMesh m = jaw_plate({H, W, a, g, JawSide::Moving, teeth, depth});
    EXPECT_EQ(f.triangles.size(), teeth ? 2u * 2 * teeth : 2u);
    // the gap at height z between the faces: min x of the moving jaw - max x of the fixed one
    auto gap_at = [&](double z) {
      double fx = -1e9, mx = 1e9;
      for (const Vec3& v : vertices(f))
        if (v.z == z) fx = std::max(fx, v.x);
      for (const Vec3& v : vertices(m))
        if (v.z == z) mx = std::min(mx, v.x);
      return mx - fx;
    };
    EXPECT_NEAR(gap_at(0), g, 1e-17) << teeth;                         // closed-side setting, tip to tip
    EXPECT_LT(rel(gap_at(H), g + 2 * H * std::tan(a)), kRound) << teeth; // the feed opening: nip angle 2a
    EXPECT_EQ(distinct(f, &Vec3::y).front(), -W / 2);
    EXPECT_EQ(distinct(f, &Vec3::y).back(), W / 2);
    // normals into the chamber; a mirror pair
    for (const auto& t : f.triangles) EXPECT_GT(unit_normal(t).x, 0);
    for (const auto& t : m.triangles) EXPECT_LT(unit_normal(t).x, 0);
    // valleys lie tooth_depth behind the face plane, measured along the face's normal
    const Vec3 n{std::cos(a), 0, std::sin(a)}, p0{-g / 2, 0, 0};
    for (const Vec3& v : vertices(f)) {
      const double d = dot(v - p0, n);
      EXPECT_TRUE(std::fabs(d) < 1e-12 * H || std::fabs(d + depth) < 1e-12 * H) << d;
    }
    if (!teeth) {
      EXPECT_LT(rel(area(f), W * H / std::cos(a)), kRound);
    }
  }
  // the pivot: middle of the moving face's top edge
  const JawPlateParams mv{H, W, a, g, JawSide::Moving};
  const Vec3 pv = jaw_pivot(mv);
  EXPECT_LT(rel(pv.x, g / 2 + H * std::tan(a)), kRound);
  EXPECT_EQ(pv.y, 0);
  EXPECT_EQ(pv.z, H);
  EXPECT_EQ(parameter_of([&] { jaw_plate({H, W, 95 * kPi / 180, g, JawSide::Fixed}); }), "angle");
  EXPECT_EQ(parameter_of([&] { jaw_plate({H, W, a, 0, JawSide::Fixed}); }), "gap");
  EXPECT_EQ(parameter_of([&] { jaw_plate({H, W, a, g, JawSide::Fixed, 4, 0}); }), "tooth_depth");
}

TEST(Generators, PouringStandAndGate) {
  const Vec3 up{0.4, 0.3, 0.3}, lo{0.6, 0.5, 0.25};
  const double h = 0.5, ox = 0.1, oy = 0.3, off = 0.05; // the opening spans the floor's whole depth
  const TriangleMesh s = pouring_stand({up, lo, h, ox, oy, off});
  const double lower = lo.x * lo.y + 2 * lo.z * (lo.x + lo.y), upper = up.x * up.y - ox * oy + 2 * up.z * (up.x + up.y);
  EXPECT_LT(rel(area(s), lower + upper), kRound);
  EXPECT_EQ(distinct(s, &Vec3::z), (std::vector<double>{0, lo.z, h, h + up.z}));
  // outward normals: the lower floor faces down, the upper floor too
  TriangleMesh floor;
  for (const auto& t : s.triangles)
    if (t[0].z == h && t[1].z == h && t[2].z == h) {
      floor.triangles.push_back(t);
      EXPECT_EQ(unit_normal(t).z, -1.0);
      const Vec3 c = (1.0 / 3) * (t[0] + t[1] + t[2]);
      EXPECT_FALSE(std::fabs(c.x - off) < ox / 2 && std::fabs(c.y) < oy / 2); // nothing over the opening
    }
  const TriangleMesh gt = gate({ox, oy, h, off});
  EXPECT_EQ(gt.triangles.size(), 2u);
  EXPECT_EQ(distinct(gt, &Vec3::x), (std::vector<double>{off - ox / 2, off + ox / 2}));
  EXPECT_EQ(distinct(gt, &Vec3::y), (std::vector<double>{-oy / 2, oy / 2}));
  EXPECT_EQ(distinct(gt, &Vec3::z), (std::vector<double>{h}));
  for (const auto& t : gt.triangles) EXPECT_EQ(unit_normal(t).z, -1.0);
  // gate and floor together: a whole floor whose only free edges are its rim
  EXPECT_LT(rel(area(join(floor, gt)), up.x * up.y), kRound);
  EXPECT_LT(rel(boundary_length(join(floor, gt)), 2 * (up.x + up.y)), kRound);
  EXPECT_LT(rel(area(gate({ox, oy, h, off, 0.01})), (ox + 0.02) * (oy + 0.02)), kRound);

  EXPECT_EQ(parameter_of([&] { pouring_stand({up, lo, 0.2, ox, oy}); }), "drop_height"); // inside the lower box
  EXPECT_EQ(parameter_of([&] { pouring_stand({up, lo, h, 0.5, oy}); }), "opening_x");
  EXPECT_EQ(parameter_of([&] { pouring_stand({up, lo, h, ox, oy, 0.16}); }), "opening_offset_x");
  EXPECT_EQ(parameter_of([&] { gate({ox, oy, h, off, -0.01}); }), "overlap");
}

// ---------------------------------------------------------------------------------------------
// the parameter table and generate()

TEST(GeneratorTable, GenerateFillsDefaultsAndChecksNamesAndKinds) {
  const TriangleMesh c = generate("cylinder", GeneratorArgs{}.set("radius", 0.1).set("length", 0.2));
  EXPECT_EQ(c.triangles.size(), 4u * 32); // default 32 segments, both caps
  const TriangleMesh j = generate("jaw_plate", GeneratorArgs{}
                                                   .set("height", 0.4)
                                                   .set("width", 0.3)
                                                   .set("angle", 0.2)
                                                   .set("gap", 0.03)
                                                   .set("side", std::string("moving")));
  EXPECT_EQ(j.triangles[0][0].x, 0.015); // the moving jaw's bottom edge at +gap/2
  EXPECT_EQ(error_of([] { generate("cone", {}); }),
            "unknown generator 'cone' (box, plate, cylinder, pouring_stand, gate, grate, slotted_plate, rotor, hammer, "
            "single_sided_hammer, jaw_plate)");
  EXPECT_EQ(error_of([] { generate("hammer", GeneratorArgs{}.set("lenght", 0.3)); }),
            "hammer: unknown parameter 'lenght' (parameters of hammer: length, width, thickness, pin_offset)");
  EXPECT_EQ(error_of([] { generate("hammer", GeneratorArgs{}.set("length", 3LL)); }),
            "hammer: parameter 'length' must be a length");
  EXPECT_EQ(parameter_of([] { generate("hammer", GeneratorArgs{}.set("length", 0.3)); }), "width");
  EXPECT_EQ(error_of([] {
              generate("jaw_plate", GeneratorArgs{}
                                        .set("height", 0.4)
                                        .set("width", 0.3)
                                        .set("angle", 0.2)
                                        .set("gap", 0.03)
                                        .set("side", std::string("left")));
            }),
            "jaw_plate: side = 'left' is not one of: fixed moving");
  // every parameter in the table has a value of its own kind as default, and a doc line
  for (const auto& d : generator_table()) {
    EXPECT_FALSE(d.doc.empty()) << d.name;
    for (const auto& p : d.params) {
      EXPECT_FALSE(p.doc.empty()) << d.name << "." << p.name;
      if (p.default_value) {
        EXPECT_TRUE(holds_kind(p.kind, *p.default_value)) << d.name << "." << p.name;
      }
    }
  }
}

TEST(GeneratorTable, DocsShowTheTable) {
  std::ifstream in(std::string(RUBBLE_SOURCE_DIR) + "/docs/scenario.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str(), begin = "<!-- generators:begin -->\n", end = "<!-- generators:end -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), generators_markdown())
      << "docs/scenario.md is out of date; the block should read:\n" << generators_markdown();
}

// ---------------------------------------------------------------------------------------------
// OBJ import

TEST(Obj, QuadsAndPolygonsAreFanned) {
  const std::string f = tmp("fan.obj");
  std::ofstream(f) << "# a unit square as a quad, a pentagon, a triangle with texture and normal indices\n"
                      "o part\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n"
                      "f 1 2 3 4\ng other\nf 1 2 3 4 5\nf 1/1/1 2/1/1 5/1/1\n";
  const TriangleMesh m = read_obj(f);
  ASSERT_EQ(m.triangles.size(), 2u + 3u + 1u);
  const Vec3 v[5] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}};
  const int want[6][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 1, 4}};
  for (int k = 0; k < 6; ++k)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m.triangles[k][c], v[want[k][c]]) << k << " " << c;
  // placement as for STL: mm -> m, 90 degrees about z, then up 0.5 m; an upper-case extension
  const std::string g = tmp("PLACED.OBJ");
  fs::copy_file(f, g, fs::copy_options::overwrite_existing);
  const TriangleMesh p = read_mesh(g, {1e-3, {0, 0, kPi / 2}, {0, 0, 0.5}});
  EXPECT_NEAR(p.triangles[0][1].x, 0, 1e-18); // was (1, 0, 0)
  EXPECT_NEAR(p.triangles[0][1].y, 1e-3, 1e-18);
  EXPECT_EQ(p.triangles[0][1].z, 0.5);
  // coordinates are read correctly rounded, as strtod reads them
  const std::string r = tmp("round.obj");
  std::ofstream(r) << "v 0.1 0.2 0.3\nv 1.1 0 0\nv 0 1.7 0\nf 1 2 3\n";
  EXPECT_EQ(read_obj(r).triangles[0][0], (Vec3{0.1, 0.2, 0.3}));
}

TEST(Obj, ClosedCubeOfQuadsKeepsItsWinding) {
  const std::string f = tmp("cube.obj");
  std::ofstream(f) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const TriangleMesh m = read_obj(f);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_TRUE(is_closed(m, 0));
  EXPECT_LT(rel(mass_properties(m, 1000).volume, 1.0), kRound);
}

TEST(Obj, ErrorsNameTheFileAndTheTriangle) {
  auto write = [](const std::string& name, const std::string& text) {
    const std::string p = tmp(name);
    std::ofstream(p) << text;
    return p;
  };
  const std::string e = write("empty.obj", "");
  EXPECT_EQ(error_of([&] { read_obj(e); }), e + ": empty mesh file");
  EXPECT_EQ(error_of([&] { read_obj(tmp("missing.obj")); }), tmp("missing.obj") + ": cannot open the mesh file");
  const std::string d = write("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n");
  EXPECT_EQ(error_of([&] { read_obj(d); }).rfind(d + ": triangle 2 is degenerate (zero area)", 0), 0u) << error_of([&] { read_obj(d); });
  // a quad whose second fan triangle (1, 3, 4) is collinear: the triangle number counts after the split
  const std::string q2 = write("degquad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 2 2 0\nf 1 2 3 4\n");
  EXPECT_EQ(error_of([&] { read_obj(q2); }).rfind(q2 + ": triangle 2 is degenerate (zero area)", 0), 0u);
  for (const char* bad : {"nan", "inf", "1e999"}) {
    const std::string n = write("nonfinite.obj", fmt::format("v 0 0 0\nv {} 0 0\nv 0 1 0\nf 1 2 3\n", bad));
    EXPECT_EQ(error_of([&] { read_obj(n); }).rfind(n + ": triangle 1 has a non-finite coordinate", 0), 0u)
        << bad << ": " << error_of([&] { read_obj(n); });
  }
  const std::string t = write("text.obj", "v 0 0 0\nv 1 0 0\nv 0 x1 0\nf 1 2 3\n");
  EXPECT_EQ(error_of([&] { read_obj(t); }), t + ":3: vertex 3: 'x1' is not a number");
  const std::string i = write("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  EXPECT_EQ(error_of([&] { read_obj(i); }), i + ": face 2 refers to vertex 9, but the file has 3 vertices");
  const std::string z = write("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  EXPECT_EQ(error_of([&] { read_obj(z); }).rfind(z + ": cannot read the OBJ file: Failed parse `f' line", 0), 0u)
      << error_of([&] { read_obj(z); });
  const std::string n = write("nofaces.obj", "v 0 0 0\nv 1 0 0\n");
  EXPECT_EQ(error_of([&] { read_obj(n); }), n + ": the mesh has no triangles (no faces 'f')");
  EXPECT_EQ(error_of([&] { read_mesh(tmp("part.ply")); }),
            tmp("part.ply") + ": unknown mesh format (the extension must be .stl or .obj)");
}

// ---------------------------------------------------------------------------------------------
// STL export

/// x rounded to float and back. Through a volatile: g++ 12.2 at -O2 drops the conversion of
/// the first two members in `Vec3{static_cast<float>(a), static_cast<float>(b), ...}` (the
/// pair is copied as doubles), which made this test compare the doubles themselves.
double as_float(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

TEST(StlWrite, RoundTripThroughReadStl) {
  const TriangleMesh m = place_mesh(rotor({0.4, 0.03, 3, 0.15, 0.3, 0.02, 3, 0.1, 24, 8}), {1, {0.1, 0.2, 0.3}, {1, 2, 3}});
  const std::string a = tmp("out_ascii.stl"), b = tmp("out_binary.stl");
  write_stl(a, m, false);
  write_stl(b, m, true);
  const TriangleMesh ra = read_stl(a), rb = read_stl(b);
  ASSERT_EQ(ra.triangles.size(), m.triangles.size());
  ASSERT_EQ(rb.triangles.size(), m.triangles.size());
  EXPECT_EQ(fs::file_size(b), 84 + 50 * m.triangles.size());
  for (std::size_t k = 0; k < m.triangles.size(); ++k)
    for (int v = 0; v < 3; ++v) {
      const Vec3 o = m.triangles[k][v];
      EXPECT_EQ(ra.triangles[k][v], o); // ASCII: shortest round-trip text, exact
      const Vec3 f{as_float(o.x), as_float(o.y), as_float(o.z)};
      EXPECT_EQ(rb.triangles[k][v], f); // binary: exactly the float of each coordinate
    }
  EXPECT_FALSE(fs::exists(a + ".part"));
  // written again over the old file: replaced
  write_stl(a, box({1, 1, 1}), false);
  EXPECT_EQ(read_stl(a).triangles.size(), 12u);
  EXPECT_EQ(error_of([] { write_stl(tmp("none.stl"), TriangleMesh{}); }), tmp("none.stl") + ": the mesh has no triangles");
  EXPECT_NE(error_of([] { write_stl("/nonexistent-dir/x.stl", box({1, 1, 1})); }).find("/nonexistent-dir/x.stl"),
            std::string::npos);
  TriangleMesh nan = box({1, 1, 1});
  nan.triangles[4][2].y = NAN;
  EXPECT_EQ(error_of([&] { write_stl(tmp("nan.stl"), nan); }).rfind(tmp("nan.stl") + ": triangle 5 has a non-finite", 0),
            0u);
}

// ---------------------------------------------------------------------------------------------
// scenarios

const char* const kHead = "name: gen\n"
                          "materials: {include: builtin:kghm-copper-ore}\n"
                          "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
                          "time: {step: 1e-5 s, end: 0.01 s}\n"
                          "output: {vtk: false, plots: false}\n"
                          "geometry:\n";
constexpr int kHeadLines = 6;

/// "label:line:col" of the first `marker` in the geometry lines (1-based, after kHead).
std::string where(const std::string& label, const std::string& geo, const std::string& marker) {
  std::istringstream s(geo);
  std::string line;
  for (int n = 1; std::getline(s, line); ++n)
    if (const auto p = line.find(marker); p != std::string::npos)
      return fmt::format("{}:{}:{}", label, kHeadLines + n, p + 1);
  ADD_FAILURE() << marker;
  return "";
}

std::string scenario_error(const std::string& geo) {
  return error_of([&] { (void)load_scenario_text(kHead + geo, "gen.yaml"); });
}

const std::string kGrate = "  - name: screen\n"
                           "    type: generator\n"
                           "    material: cast_steel\n"
                           "    generator: grate\n"
                           "    parameters:\n"
                           "      bar_width: 20 mm\n"
                           "      bar_height: 5 cm\n"
                           "      length: 500 mm\n"
                           "      gap: 35 mm\n"
                           "      count: 5\n"
                           "    rotate: [0, 0, 90 deg]\n"
                           "    translate: [0, 0, 500 mm]\n";

TEST(ScenarioGenerator, ParametersArriveInSi) {
  const Scenario s = load_scenario_text(std::string(kHead) + kGrate +
                                            "  - {name: jaw, type: generator, material: cast_steel, generator: jaw_plate,\n"
                                            "     parameters: {height: 0.4, width: 300 mm, angle: 12 deg, gap: 3 cm, "
                                            "side: moving, teeth: 4, tooth_depth: 8 mm}}\n",
                                        "gen.yaml");
  ASSERT_EQ(s.geometry.size(), 2u);
  const GeometrySpec& g = s.geometry[0];
  EXPECT_EQ(g.type, "generator");
  EXPECT_EQ(g.generator, "grate");
  const auto& v = g.parameters.values;
  EXPECT_EQ(std::get<double>(v.at("bar_width")), 20 * 1e-3);
  EXPECT_EQ(std::get<double>(v.at("bar_height")), 5 * 1e-2);
  EXPECT_EQ(std::get<double>(v.at("length")), 500 * 1e-3);
  EXPECT_EQ(std::get<long long>(v.at("count")), 5);
  EXPECT_EQ(v.count("width"), 0u); // defaults are not stored: generate() fills them in
  EXPECT_EQ(g.translate.z, 500 * 1e-3);
  EXPECT_DOUBLE_EQ(g.rotate.z, 90 * kPi / 180); // deg: to an ulp or two, as the order of the product goes
  const auto& j = s.geometry[1].parameters.values;
  EXPECT_DOUBLE_EQ(std::get<double>(j.at("angle")), 12 * kPi / 180);
  EXPECT_EQ(std::get<std::string>(j.at("side")), "moving");
}

TEST(ScenarioGenerator, ErrorsNameTheLineTheKeyAndTheValue) {
  // an unknown name is reported at its value, on its line
  std::string geo = kGrate;
  geo.replace(geo.find("gap:"), 4, "gapp:");
  EXPECT_EQ(scenario_error(geo), where("gen.yaml", geo, "35 mm") +
                                     ": geometry[0].parameters.gapp: unknown parameter 'gapp' of generator 'grate' "
                                     "(allowed: bar_width, bar_height, length, gap, count, width)");
  geo = kGrate;
  geo.replace(geo.find("35 mm"), 5, "-35 mm");
  EXPECT_EQ(scenario_error(geo),
            where("gen.yaml", geo, "-35 mm") + ": geometry[0].parameters.gap: grate: gap = -0.035 m must be > 0");
  geo = kGrate;
  geo.replace(geo.find("35 mm"), 5, "35 kg");
  EXPECT_EQ(scenario_error(geo), where("gen.yaml", geo, "35 kg") +
                                     ": geometry[0].parameters.gap: expected a length: '35 kg': 'kg' is a unit of "
                                     "mass, expected a unit of length (m, cm, mm, um, µm)");
  geo = kGrate;
  geo.replace(geo.find("count: 5"), 8, "count: 2.5");
  EXPECT_EQ(scenario_error(geo),
            where("gen.yaml", geo, "2.5") + ": geometry[0].parameters.count: expected a whole number, got '2.5'");
  geo = kGrate;
  geo.erase(geo.find("      gap: 35 mm\n"), 17);
  EXPECT_EQ(scenario_error(geo), where("gen.yaml", geo, "bar_width") +
                                     ": geometry[0].parameters: missing required parameter 'gap' of generator 'grate' "
                                     "(length: clear gap between bars)");
  geo = kGrate;
  geo.replace(geo.find("generator: grate"), 16, "generator: sieve");
  EXPECT_EQ(scenario_error(geo), where("gen.yaml", geo, "sieve") +
                                     ": geometry[0].generator: unknown generator 'sieve' (" + generator_names() + ")");
  geo = kGrate;
  geo.replace(geo.find("    rotate"), 4, "    spin: 1\n    ");
  EXPECT_NE(scenario_error(geo).find("unknown key 'spin' (allowed here: name, type, material, generator, parameters, "
                                     "scale, rotate, translate, motion, attach, hinge, copies)"),
            std::string::npos)
      << scenario_error(geo);
  // a mesh file of another format is refused at its key
  const std::string mesh = "  - {name: m, type: mesh, material: cast_steel, file: part.ply}\n";
  EXPECT_EQ(scenario_error(mesh), where("gen.yaml", mesh, "part.ply") +
                                      ": geometry[0].file: mesh file 'part.ply' is neither STL (.stl) nor OBJ (.obj)");
}

TEST(ScenarioGenerator, RunBuildsThePlacedMeshAndObjFiles) {
  const std::string obj = tmp("scen_tri.obj");
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  const std::string text = std::string(kHead) + kGrate +
                           fmt::format("  - {{name: part, type: mesh, material: cast_steel, file: {}, scale: 0.1}}\n", obj);
  const std::string out = tmp("scen_out");
  const Scenario sc = load_scenario_text(text, "gen.yaml");
  ScenarioRun run(sc, RunOptions{out, "", true, 1, nullptr});
  const GeometrySpec& g = sc.geometry[0];
  const TriangleMesh want = place_mesh(generate(g.generator, g.parameters), {g.scale, g.rotate, g.translate});
  ASSERT_EQ(want.triangles.size(), 5u * 12);
  // turned 90 degrees about z and raised 0.5 m: the bars (length 0.5 m along y) now run along
  // x, their tops at z = 0.5 m
  double xmax = 0, zmax = 0;
  for (const Vec3& v : vertices(want)) {
    xmax = std::max(xmax, v.x);
    zmax = std::max(zmax, v.z);
  }
  EXPECT_NEAR(xmax, 0.25, 1e-15);
  EXPECT_EQ(zmax, 0.5);
  // Simulation::walls() has no const overload; read only
  const auto& walls = const_cast<Simulation&>(run.simulation()).walls();
  ASSERT_EQ(walls.size(), want.triangles.size() + 2);
  for (std::size_t k = 0; k < want.triangles.size(); ++k) {
    EXPECT_EQ(walls[k].point, want.triangles[k][0]) << k;
    EXPECT_EQ(walls[k].b, want.triangles[k][1]) << k;
    EXPECT_EQ(walls[k].c, want.triangles[k][2]) << k;
  }
  EXPECT_EQ(walls.back().c, (Vec3{0, 0.1, 0})); // the OBJ quad's second triangle (1, 3, 4), scaled
  std::error_code ec;
  fs::remove_all(out, ec);
}

} // namespace
