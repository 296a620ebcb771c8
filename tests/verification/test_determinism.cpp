// Thread-count independence: the same run at 1, 2 and 3 OpenMP threads gives byte-identical
// particle states. The force sum has a fixed order (fixed chunks of chunk_size particles,
// cross-chunk forces summed per particle in slot order), list building is per block with
// sorted output, and every reduction has a fixed order, so nothing may depend on how the
// chunks are spread over threads. Tolerance: none (memcmp of the arrays).
//
// System: 3000 polydisperse spheres (r = 0.6-1.0 mm) falling into a box from a loose lattice
// with random velocities, friction mu_s = 0.5, e = 0.4, rolling friction (cdt_edem, and epsd in a
// second case), chunk_size 256 (12 chunks), a spatial sort at every list build, skin 0.1 mm so
// that the lists are rebuilt often.
//
// The same run with a second material in the table that no body uses (so the table is no
// longer uniform, and the force loop's tiles gather each pair's parameters instead of sharing
// one set) must give the same bytes too: the two tile variants do the same arithmetic.
#include <cstring>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/core/random.hpp"
#include "rubble/sim/simulation.hpp"
#include "test_support.hpp"

namespace rubble {
namespace {

struct State {
  std::vector<ParticleId> id;
  std::vector<Vec3> x, v, w, f, t;
  std::size_t builds = 0, contacts = 0, wall_contacts = 0;
  bool uniform = false; ///< the tiles shared one parameter set
};

State settle(RollingModel rolling, int threads, bool spare_material = false) {
  test::ScopedThreads scoped(threads);
  constexpr double kRmin = 0.6e-3, kRmax = 1.0e-3;
  MaterialTable t = test::one_material("rock", 5e7, 0.3, 2500.0, 0.4, 0.5, 0.1);
  if (spare_material) {
    t.add({"steel", 2e11, 0.29, 7800.0});
    t.set_pair("rock", "steel", {0.5, 0.3, 0.05});
    t.set_pair("steel", "steel", {0.6, 0.2, 0.02});
  }
  SimConfig cfg;
  cfg.dt = 4e-6; // 17 % of the Rayleigh time at 0.6 mm
  cfg.gravity = {0, 0, -9.81};
  cfg.skin = 0.1e-3;
  cfg.rolling = rolling;
  cfg.chunk_size = 256;
  cfg.sort_every = 1;
  Simulation s(t, cfg);
  const int nx = 10, ny = 10, nz = 30; // 3000 spheres
  const double gap = 2.1 * kRmax;
  const double side = nx * gap;
  s.add_box({0, 0, 0}, {side, ny * gap, 1.0}, "rock", {"top"});
  const CounterRng rng(99);
  std::uint64_t k = 0;
  for (int iz = 0; iz < nz; ++iz)
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix, ++k) {
        double u[4];
        rng.uniform4(k, u);
        ParticleInit p;
        p.radius = kRmin + (kRmax - kRmin) * u[0];
        p.position = {(ix + 0.5) * gap, (iy + 0.5) * gap, (iz + 0.5) * gap};
        p.velocity = {0.5 * (u[1] - 0.5), 0.5 * (u[2] - 0.5), -0.5 - 0.5 * u[3]};
        s.add_particle(p, "rock");
      }
  s.setup();
  s.run(6000); // 0.024 s
  State st;
  st.uniform = s.pair_params_uniform();
  const auto& ps = s.particles();
  st.id.assign(ps.id(), ps.id() + ps.size());
  st.x.assign(ps.x(), ps.x() + ps.size());
  st.v.assign(ps.v(), ps.v() + ps.size());
  st.w.assign(ps.w(), ps.w() + ps.size());
  st.f.assign(ps.f(), ps.f() + ps.size());
  st.t.assign(ps.t(), ps.t() + ps.size());
  const auto d = s.diagnostics();
  st.builds = s.neighbors().stats().builds;
  st.contacts = d.contacts;
  st.wall_contacts = d.wall_contacts;
  return st;
}

template <class T> bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

class Determinism : public ::testing::TestWithParam<RollingModel> {};

TEST_P(Determinism, OneTwoAndThreeThreadsGiveIdenticalBytes) {
  const State s1 = settle(GetParam(), 1);
  std::printf("[measured] %zu list builds (each with a spatial sort), %zu contacts, %zu wall contacts at the end\n",
              s1.builds, s1.contacts, s1.wall_contacts);
  // the run is not trivial: many rebuilds/sorts, a dense contact network
  EXPECT_GE(s1.builds, 50u);
  EXPECT_GE(s1.contacts, 2000u);
  EXPECT_GE(s1.wall_contacts, 100u);
  for (int threads : {2, 3}) {
    const State sn = settle(GetParam(), threads);
    EXPECT_TRUE(same_bytes(s1.id, sn.id)) << threads << " threads: particle order differs";
    EXPECT_TRUE(same_bytes(s1.x, sn.x)) << threads << " threads: positions differ";
    EXPECT_TRUE(same_bytes(s1.v, sn.v)) << threads << " threads: velocities differ";
    EXPECT_TRUE(same_bytes(s1.w, sn.w)) << threads << " threads: angular velocities differ";
    EXPECT_TRUE(same_bytes(s1.f, sn.f)) << threads << " threads: forces differ";
    EXPECT_TRUE(same_bytes(s1.t, sn.t)) << threads << " threads: torques differ";
    EXPECT_EQ(s1.builds, sn.builds);
  }
  // the tiles that gather each pair's parameters against those that share one set
  const State sg = settle(GetParam(), 2, true);
  ASSERT_TRUE(s1.uniform);
  ASSERT_FALSE(sg.uniform);
  EXPECT_TRUE(same_bytes(s1.x, sg.x)) << "gathered parameters: positions differ";
  EXPECT_TRUE(same_bytes(s1.v, sg.v)) << "gathered parameters: velocities differ";
  EXPECT_TRUE(same_bytes(s1.w, sg.w)) << "gathered parameters: angular velocities differ";
  EXPECT_TRUE(same_bytes(s1.f, sg.f)) << "gathered parameters: forces differ";
}

INSTANTIATE_TEST_SUITE_P(Settling, Determinism,
                         ::testing::Values(RollingModel::CdtEdem, RollingModel::Epsd),
                         [](const auto& info) {
                           return std::string(info.param == RollingModel::Epsd ? "epsd" : "cdt_edem");
                         });

} // namespace
} // namespace rubble
