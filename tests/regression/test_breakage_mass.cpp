// Mass conservation of the Tavares breakage over more than 10^4 breakage events in one run
// (issue 5: "mass is conserved to 1e-12 relative over a run with at least 10^4 breakage
// events, in fragments plus fines").
//
// The run: 10200 dolomite rocks of 12 mm (a grid 102 x 100 at 25 mm pitch, 0.5 mm above a
// cast-steel plate) are fired at the plate at 40 m/s, without gravity. Each rock takes
// e = v^2/2 = 800 J/kg from its first contact on (steel is ~1500x stiffer, so the rock takes
// almost all of the collision energy). E50 of 12 mm dolomite is 76.19 [1 + (0.025/12)^1.2] =
// 76.25 J/kg (eq 3), and 800 J/kg is ln(800/76.25)/0.3 = 7.8 standard deviations above the
// median of ln E* (sigma = 0.3), so every rock breaks in that first contact: exactly 10200
// events. The progeny (>= 3 mm, min_fragment) are young for Table 6's global damping time of
// 0.5 s and do not break again within the run.
//
// The time step is 2 us, not the 10 us the Rayleigh time would allow: a 3 mm fragment hitting
// steel at ~40 m/s has a Hertz contact of ~40 us, which 10 us steps resolve so badly that the
// kinetic energy of the run grew 4.5x (measured); at 2 us it only falls. This test checks the
// mass; the kinetic energy check below only guards the set-up against such artefacts.
//
// The run is made in-process through ScenarioRun (the same path as `rubble run`), so that the
// final particle store can be read: every particle in the system and every particle removed
// through the domain boundary is summed with compensated (Neumaier) summation, and
//   |(sum of particle masses + removed + fines) - initial| / initial <= 1e-12.
// Measured: 10200 events, 86441 fragments, 2.97 of 19.66 kg in fines, relative error 7e-16
// (the summary's own plain sums: 1.1e-13). Runs in ~2 s on one core (Release).
#include "regression_support.hpp"

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>

#include "rubble/io/scenario.hpp"
#include "rubble/study/scenario_run.hpp"

namespace rubble::regression {
namespace {

/// Neumaier's compensated sum: the rounding error of each addition is carried separately.
struct CompensatedSum {
  double sum = 0, c = 0;
  void add(double x) {
    const double t = sum + x;
    c += std::fabs(sum) >= std::fabs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  [[nodiscard]] double value() const { return sum + c; }
};

TEST(BreakageMass, ConservedOverTenThousandEvents) {
  constexpr int nx = 102, ny = 100;
  constexpr double d = 0.012, pitch = 0.025, v = 40, rho = 2130; // dolomite, Table 4
  constexpr double d_res = 0.003;                                 // min_fragment
  TempDir dir;
  std::string xyz = "# id x y z radius material vx vy vz\n";
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      xyz += fmt::format("{} {} {} {} {} dolomite 0 0 {}\n", i * ny + j + 1, pitch * i, pitch * j, 0.5 * d + 5e-4,
                         0.5 * d, -v);
  dir.write("rocks.xyz", xyz);
  const std::string f = dir.write("mass.yaml", fmt::format(R"(name: breakage-mass
seed: 3
materials: {{include: {}/materials/kghm-copper-ore.yaml}}
contact: {{rolling: off}}
domain: {{min: [-0.1, -0.1, -0.05], max: [2.65, 2.6, 0.3]}}
gravity: [0, 0, 0]
time: {{step: 2e-6 s, end: 0.0002 s}}
geometry:
  - {{name: plate, type: plane, material: cast_steel, point: [0, 0, 0], normal: [0, 0, 1]}}
particles:
  - {{file: rocks.xyz}}
breakage:
  model: tavares
  min_fragment: 3 mm
  materials:
    dolomite: {{preset: dolomite}}
output: {{every: 0.00002 s, vtk: false, plots: false}}
)", kSource));

  RunOptions opt;
  opt.out_dir = dir.file("out");
  opt.quiet = true;
  opt.threads = 1;
  ScenarioRun run(load_scenario(f), opt);
  const RunResult res = run.run();
  ASSERT_TRUE(res.completed);

  const auto summary = read_json(dir.file("out/summary.json"));
  const double events = summary["breakage"]["breakage_events"].get<double>();
  const double fines = summary["mass_balance_kg"]["fines"].get<double>();
  EXPECT_GE(events, 1e4);
  EXPECT_EQ(events, nx * ny) << "every rock breaks once, in its first contact";
  EXPECT_GT(fines, 0.0);

  // initial mass from the rocks' sizes, independent of the run; the run's own value (a plain
  // sum of 10200 equal masses, off by ~1e-13 relative from rounding alone) agrees
  const double m_rock = rho * M_PI / 6 * d * d * d;
  const double initial = nx * ny * m_rock;
  EXPECT_NEAR(summary["mass_balance_kg"]["initial"].get<double>(), initial, 1e-12 * initial);

  CompensatedSum total;
  const ParticleStore& ps = run.simulation().particles();
  std::size_t alive = 0;
  double dmin = 1, dmax = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.removed(static_cast<Index>(i))) continue;
    ++alive;
    total.add(ps.mass()[i]);
    dmin = std::min(dmin, 2 * ps.radius()[i]);
    dmax = std::max(dmax, 2 * ps.radius()[i]);
  }
  for (const ProductRecord& r : run.product()) {
    total.add(r.mass);
    dmin = std::min(dmin, r.diameter);
  }
  const double removed = summary["mass_balance_kg"]["left_domain"].get<double>() +
                         summary["mass_balance_kg"]["through_sinks"].get<double>();
  total.add(fines);
  const double rel = std::fabs(total.value() - initial) / initial;
  std::printf("breakage events %.0f, particles %zu (removed %zu), fines %.6g kg of %.6g kg, relative mass error %.3g "
              "(summary's plain sums: %.3g)\n",
              events, alive, run.product().size(), fines, initial, rel,
              std::fabs(summary["mass_balance_kg"]["error"].get<double>()) / initial);
  EXPECT_LE(rel, 1e-12) << "particles + removed (" << removed << " kg) + fines";
  EXPECT_LE(std::fabs(summary["mass_balance_kg"]["error"].get<double>()), 1e-12 * initial);
  EXPECT_GT(alive, 5u * nx * ny) << "the rocks were replaced by fragments";
  // no fragment below the resolved size (relative 1e-12 for the cube root of the mass
  // budget that sizes the last fragments), none above the mother
  EXPECT_GE(dmin, d_res * (1 - 1e-12));
  EXPECT_LE(dmax, d);

  // the set-up is sane: no kinetic energy is created (see the file comment)
  const Csv ts = read_csv(dir.file("out/timeseries.csv"));
  const double ke0 = 0.5 * initial * v * v;
  ASSERT_GT(ts.rows.size(), 5u);
  for (std::size_t k = 0; k < ts.rows.size(); ++k)
    EXPECT_LE(ts.num(k, "kinetic_J"), ke0 * (1 + 1e-9)) << "t = " << ts.num(k, "time_s");
}

} // namespace
} // namespace rubble::regression
