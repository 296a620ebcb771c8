// End-to-end checks of the Tavares breakage in a run (examples/breakage/single-impact.yaml):
// impact energy at breakage, exact mass balance with fines, thread independence, restart.
#include "regression_support.hpp"

#include <fmt/format.h>

namespace rubble::regression {
namespace {

const std::string kImpact = kSource + "/examples/breakage/single-impact.yaml";

Result impact(const TempDir& dir, const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", kImpact, "--out", dir.file(out), "--quiet", "--threads", "1", "--set",
                                "output.plots=false", "--set", "output.vtk=false"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run(dir, args);
}

TEST(BreakageRun, ImpactEnergyAtBreakageIsHalfTheSquaredSpeed) {
  // the rocks of impact.xyz are fired at v_k = 4 + 3k m/s; the collision energy a first
  // generation rock (id k+1) breaks with is the approach kinetic energy, e = v^2/2 per kg
  // (all of it goes to the rock: steel is 1500x stiffer). Tolerance 0.5 %: the speed has
  // changed by at most one step of contact force before the energy is read.
  TempDir dir;
  const Result r = impact(dir, "out");
  ASSERT_EQ(r.code, 0) << r.output;
  const Csv b = read_csv(dir.file("out/breakage.csv"));
  int first_generation = 0;
  for (std::size_t k = 0; k < b.rows.size(); ++k) {
    const auto id = static_cast<int>(b.num(k, "mother_id"));
    if (id > 16) continue;
    const double v = 4.0 + 3.0 * (id - 1);
    if (v < 22) continue; // slower rocks may break later, after damage, with less energy
    ++first_generation;
    EXPECT_NEAR(b.num(k, "specific_energy_J_per_kg") / (0.5 * v * v), 1.0, 5e-3) << "rock " << id;
  }
  // E50 of 50 mm dolomite is 76.2 J/kg (eq 3): the ten rocks at 22 m/s and more (>= 242 J/kg,
  // 3.2 E50, beyond the 99.99 % point E50 e^{3.7 x 0.3} = 231 J/kg of the distribution) all break
  EXPECT_EQ(first_generation, 10);
}

TEST(BreakageRun, MassIsConservedWithFines) {
  TempDir dir;
  const Result r = impact(dir, "out");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = read_json(dir.file("out/summary.json"));
  const auto& mb = s["mass_balance_kg"];
  const double initial = mb["initial"].get<double>();
  // 16 rocks of 50 mm dolomite (2130 kg/m3)
  EXPECT_NEAR(initial, 16 * 2130.0 * M_PI / 6 * 0.05 * 0.05 * 0.05, 1e-12 * initial);
  EXPECT_GT(mb["fines"].get<double>(), 0.0);
  EXPECT_LE(std::fabs(mb["error"].get<double>()), 1e-12 * initial);
  EXPECT_GT(s["breakage"]["breakage_events"].get<double>(), 5);
  // the cost of breakage (issue 5's benchmark figures): the keys exist and are in range; no
  // timing thresholds
  const auto& b = s["breakage"];
  for (const char* key : {"hook_time_s", "rebuild_after_breakage_s", "share_of_step_time", "steps_with_replacement"})
    ASSERT_TRUE(b.contains(key)) << key;
  EXPECT_GE(b["hook_time_s"].get<double>(), 0.0);
  EXPECT_GE(b["rebuild_after_breakage_s"].get<double>(), 0.0);
  EXPECT_GE(b["share_of_step_time"].get<double>(), 0.0);
  EXPECT_LE(b["share_of_step_time"].get<double>(), 1.0);
  // replacements are batched per step: at least one step replaced, never more steps than events
  EXPECT_GE(b["steps_with_replacement"].get<double>(), 1.0);
  EXPECT_LE(b["steps_with_replacement"].get<double>(), b["breakage_events"].get<double>());
  // each step that replaced particles updated the lists once, without a build (issue 11)
  EXPECT_GE(s["lists"]["updates"].get<double>(), b["steps_with_replacement"].get<double>());
  EXPECT_GE(s["lists"]["builds"].get<double>(), 1.0);
}

TEST(BreakageRun, ThreadCountDoesNotChangeTheResult) {
  TempDir dir;
  ASSERT_EQ(impact(dir, "t1").code, 0);
  const Result r2 = run(dir, {"run", kImpact, "--out", dir.file("t2"), "--quiet", "--threads", "2", "--set",
                              "output.plots=false", "--set", "output.vtk=false"});
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_EQ(read_bytes(dir.file("t1/breakage.csv")), read_bytes(dir.file("t2/breakage.csv")));
  EXPECT_EQ(read_bytes(dir.file("t1/checkpoint.rbk")), read_bytes(dir.file("t2/checkpoint.rbk")));
}

TEST(BreakageRun, BreakageHeavyBenchStartsBreaking) {
  // bench/breakage-heavy.yaml stays runnable: its first 0.02 s (4,444 steps, the first rocks
  // on the hammers) break rocks, replace them in batches and keep the mass balance
  TempDir dir;
  const Result r = run(dir, {"run", kSource + "/bench/breakage-heavy.yaml", "--out", dir.file("out"), "--quiet",
                             "--threads", "1", "--set", "time.end=0.02 s"});
  ASSERT_EQ(r.code, 0) << r.output;
  const auto s = read_json(dir.file("out/summary.json"));
  const auto& b = s["breakage"];
  EXPECT_GT(b["breakage_events"].get<double>(), 0.0);
  EXPECT_GT(s["particles"].get<double>(), 2000.0);
  EXPECT_LE(b["steps_with_replacement"].get<double>(), b["breakage_events"].get<double>());
  EXPECT_LE(std::fabs(s["mass_balance_kg"]["error"].get<double>()), 1e-12 * s["mass_balance_kg"]["initial"].get<double>());
  // replacements and the sink's removals update the lists, one update a replacing step
  // (measured 2026-12-17: 23 updates for 23 replacing steps, beside 62 builds for motion)
  EXPECT_GE(s["lists"]["updates"].get<double>(), b["steps_with_replacement"].get<double>());
}

TEST(BreakageRun, RestartIsExact) {
  TempDir dir;
  ASSERT_EQ(impact(dir, "full").code, 0);
  // stopped on an output time (every 1 ms), so the time series has the same rows
  ASSERT_EQ(impact(dir, "part", {"--set", "time.end=0.003 s"}).code, 0);
  const Result r = impact(dir, "part", {"--restart", dir.file("part/checkpoint.rbk")});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(read_bytes(dir.file("full/checkpoint.rbk")), read_bytes(dir.file("part/checkpoint.rbk")));
  EXPECT_EQ(read_bytes(dir.file("full/breakage.csv")), read_bytes(dir.file("part/breakage.csv")));
}

} // namespace
} // namespace rubble::regression

namespace rubble::regression {
namespace {

TEST(BreakageRun, NoKineticEnergyIsCreated) {
  // no gravity, a fixed plate, no energy input: the kinetic energy of all rocks and fragments
  // can only fall. Initial: 16 rocks of m = 2130 pi/6 0.05^3 at v_k = 4 + 3k m/s. Every row of
  // the time series (every 1 ms, through the breakage of 13 rocks and the damping time) must
  // stay below it; 1e-9 allows the round-off of summing the energies in another order.
  TempDir dir;
  const Result r = impact(dir, "out");
  ASSERT_EQ(r.code, 0) << r.output;
  const double m = 2130.0 * M_PI / 6 * 0.05 * 0.05 * 0.05;
  double ke0 = 0;
  for (int k = 0; k < 16; ++k) ke0 += 0.5 * m * (4.0 + 3 * k) * (4.0 + 3 * k);
  const Csv ts = read_csv(dir.file("out/timeseries.csv"));
  ASSERT_GT(ts.rows.size(), 5u);
  EXPECT_NEAR(ts.num(0, "kinetic_J"), ke0, 1e-9 * ke0);
  for (std::size_t k = 1; k < ts.rows.size(); ++k)
    EXPECT_LE(ts.num(k, "kinetic_J"), ke0 * (1 + 1e-9)) << "t = " << ts.num(k, "time_s");
  EXPECT_GT(ts.num(ts.rows.size() - 1, "breakage_events"), 5);
}

TEST(BreakageRun, EnergyBalancesThroughBreakageAndItsResidualHalvesWithTheStep) {
  // No gravity, no drive: at every row the initial kinetic energy K0 equals the kinetic energy
  // plus the energy in the contact springs (elastic_J: normal and tangential, young fragments'
  // contacts with their factors) plus what the contacts dissipated (dissipated_J: dashpots,
  // Coulomb slip, the sibling law's dashpot less the work of its rising spring) plus what the
  // replacements took (replaced_J: the mothers' energy, their contacts' springs included,
  // less the fragments' with their overlaps). What is left is the time discretisation of the
  // dashpots' power (evaluated at the half-step velocity: first order in dt), so it must
  // halve with the step: measured 4.2 % at 1e-5 s and 2.1 % at 5e-6 s over the first 2 ms
  // (12 breakages, 773 particles). Bounds: 6 % and 3 %, and a ratio of 1.6-2.5 (first order).
  // Before the audit counted the sibling law (a defect), the residual was 8.7 K0.
  TempDir dir;
  auto residual = [&](const std::string& out, const char* step, double& replaced) {
    const Result r = impact(dir, out, {"--set", "time.end=0.002", "--set", std::string("time.step=") + step});
    EXPECT_EQ(r.code, 0) << r.output;
    const Csv ts = read_csv(dir.file(out + "/timeseries.csv"));
    const double k0 = ts.num(0, "kinetic_J");
    double worst = 0;
    for (std::size_t k = 0; k < ts.rows.size(); ++k) {
      const double sum = ts.num(k, "kinetic_J") + ts.num(k, "elastic_J") + ts.num(k, "dissipated_J") +
                         ts.num(k, "replaced_J");
      worst = std::max(worst, std::fabs(sum - k0) / k0);
    }
    EXPECT_GE(ts.num(ts.rows.size() - 1, "breakage_events"), 10);
    replaced = ts.num(ts.rows.size() - 1, "replaced_J") / k0;
    return worst;
  };
  double rep1 = 0, rep2 = 0;
  const double r1 = residual("dt1", "1e-5 s", rep1), r2 = residual("dt2", "5e-6 s", rep2);
  std::printf("[measured] energy residual %.4f of K0 at 1e-5 s, %.4f at 5e-6 s (ratio %.2f); replacements took %.4f "
              "and %.4f of K0\n", r1, r2, r1 / r2, rep1, rep2);
  EXPECT_LT(r1, 0.06);
  EXPECT_LT(r2, 0.03);
  EXPECT_GT(r1 / r2, 1.6);
  EXPECT_LT(r1 / r2, 2.5);
  // the mothers broke under load: their contact springs' energy leaves with them (> 0)
  EXPECT_GT(rep1, 0.0);
}

TEST(BreakageRun, BreakageProbabilityFollowsTheFractureEnergyDistribution) {
  // 400 sandstone rocks of 40 mm hit a steel plate at speed v: a rock breaks in that first
  // impact when e = v^2/2 reaches its fracture energy, drawn from eqs 1-3, so the broken
  // fraction is P(e) = 1/2 [1 + erf((ln e* - ln E50)/(sqrt 2 sigma))], e* = Emax e/(Emax - e).
  // E50(40 mm) = 23.61 [1 + (0.218/40)^1.2] = 23.6476 J/kg, sigma 0.4, Emax = 100 E50.
  // Tolerance 3.5 binomial standard errors (sqrt(p(1-p)/400) <= 0.025).
  const double e50 = 23.61 * (1 + std::pow(0.218 / 40.0, 1.2));
  for (const double ratio : {0.7, 1.0, 1.6}) {
    TempDir dir;
    const double e = ratio * e50, v = std::sqrt(2 * e);
    std::string xyz = "# id x y z radius material vx vy vz\n";
    for (int k = 0; k < 400; ++k)
      xyz += fmt::format("{} {} {} 0.0205 0.02 sandstone 0 0 {}\n", k + 1, 0.1 * (k % 20), 0.1 * (k / 20), -v);
    dir.write("rocks.xyz", xyz);
    const std::string f = dir.write("p.yaml", fmt::format(R"(name: probability
seed: 5
materials: {{include: {}/materials/kghm-copper-ore.yaml}}
contact: {{rolling: off}}
domain: {{min: [-0.1, -0.1, -0.05], max: [2.1, 2.1, 0.3]}}
gravity: [0, 0, 0]
time: {{step: 1e-5 s, end: 0.0015 s}}
geometry:
  - {{name: plate, type: plane, material: cast_steel, point: [0, 0, 0], normal: [0, 0, 1]}}
particles:
  - {{file: rocks.xyz}}
breakage: {{model: tavares, log: true, materials: {{sandstone: {{preset: sandstone}}}}}}
output: {{every: 0.0005 s, vtk: false, plots: false}}
)", kSource));
    const Result r = run(dir, {"run", f, "--out", dir.file("out"), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.output;
    const Csv b = read_csv(dir.file("out/breakage.csv"));
    int broken = 0;
    for (std::size_t k = 0; k < b.rows.size(); ++k)
      if (b.num(k, "mother_id") <= 400) ++broken;
    const double emax = 100 * e50, es = emax * e / (emax - e);
    const double p = 0.5 * (1 + std::erf(std::log(es / e50) / (std::sqrt(2.0) * 0.4)));
    const double se = std::sqrt(p * (1 - p) / 400);
    EXPECT_NEAR(broken / 400.0, p, 3.5 * se) << "e/E50 = " << ratio << ", expected P = " << p;
    std::printf("e/E50 = %.2f: broken %d of 400, P = %.4f\n", ratio, broken, p);
  }
}

// Partial list builds (issue 11) change which lists hold which apart pairs and when the
// particles are sorted, never which pairs touch. With exact sums a run's bits depend on neither
// (SimConfig::exact_sums), so the shipped hammer crusher, with breakage, feed and sinks, must
// give the same bytes in every time-series column with partial builds on and off, the list
// counts aside: a contact missed for one step, or a spring lost or moved to another pair,
// changes them. 0.5 s: the first lumps reach the rotor at about 0.3 s and break.
TEST(BreakageRun, PartialBuildsGiveTheBitsOfFullBuildsWithExactSums) {
  TempDir dir;
  const std::string crusher = kSource + "/studies/doroszuk-krol-2022/makrum-40-80.yaml";
  auto args = [&](const std::string& out, const char* partial) {
    return std::vector<std::string>{"run", crusher, "--out", dir.file(out), "--quiet", "--threads", "1",
                                    "--set", "output.plots=false", "--set", "output.vtk=false",
                                    "--set", "time.end=0.5 s", "--set", "contact.exact_sums=true",
                                    "--set", std::string("contact.partial_builds=") + partial};
  };
  const Result on = run(dir, args("on", "true")), off = run(dir, args("off", "false"));
  ASSERT_EQ(on.code, 0) << on.output;
  ASSERT_EQ(off.code, 0) << off.output;
  const nlohmann::json s_on = read_json(dir.file("on/summary.json")), s_off = read_json(dir.file("off/summary.json"));
  const auto partial = s_on["lists"]["partial_builds"].get<long>();
  const auto builds_on = s_on["lists"]["builds"].get<long>(), builds_off = s_off["lists"]["builds"].get<long>();
  std::printf("[measured] partial builds on: %ld builds + %ld partial; off: %ld builds; %g breakage events\n", builds_on,
              partial, builds_off, s_on["breakage"]["breakage_events"].get<double>());
  EXPECT_GT(partial, 200);
  EXPECT_LT(2 * builds_on, builds_off);
  EXPECT_GT(s_on["breakage"]["breakage_events"].get<double>(), 0); // the rotor has broken rocks
  const Csv a = read_csv(dir.file("on/timeseries.csv")), b = read_csv(dir.file("off/timeseries.csv"));
  ASSERT_EQ(a.header, b.header);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_GE(a.rows.size(), 6u); // rows at 0, 0.1, ..., 0.5 s
  const std::size_t lists = a.col("list_builds");
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    for (std::size_t c = 0; c < a.header.size(); ++c)
      if (c != lists) {
        ASSERT_EQ(a.rows[k][c], b.rows[k][c]) << a.header[c] << " at row " << k;
      }
  EXPECT_TRUE(read_bytes(dir.file("on/psd.csv")) == read_bytes(dir.file("off/psd.csv")));
}

} // namespace
} // namespace rubble::regression
