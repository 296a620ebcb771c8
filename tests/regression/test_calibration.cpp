// The calibration stands (studies/calibration/) against independent numbers, and
// `rubble calibrate` end to end: recovery of a known parameter within its reported
// uncertainty, resume without repeating evaluations, its outputs, and bad files refused.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "regression_support.hpp"
#include "rubble/io/scenario.hpp"

namespace rubble::regression {
namespace {

const std::string kCal = kSource + "/studies/calibration/";

nlohmann::json run_stand(const TempDir& dir, const std::string& stand, const std::string& out,
                         std::vector<std::string> sets) {
  std::vector<std::string> a{"run", kCal + stand, "--out", dir.file(out), "--quiet", "--threads", "1"};
  for (auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  const Result r = run(dir, a);
  EXPECT_EQ(r.code, 0) << describe(a, r);
  return read_json(dir.file(out + "/summary.json"));
}

/// `rubble calibrate` of a shipped calibration file's quick profile into `out`.
std::vector<std::string> quick_calibration(const std::string& file, const std::string& out) {
  return {"calibrate", kCal + file, "--profile", "quick", "--out", out};
}

TEST(Calibration, EllipseReadingIsTheRestitutionOfAFrictionlessNormalDrop) {
  // A sphere dropped without friction or spin onto a plate (from 4 m) rebounds with the
  // contact's restitution; the apex then reads it. Two checks:
  //  * the stand reads what the contact did: the ellipse reading (rebuilt from the apex) equals
  //    the normal speed at lift-off over the normal speed at impact, to 1e-6 (the flight is
  //    ballistic; the residue is the step's position error at the apex);
  //  * that is the input restitution within 1 % for e = 0.5 and 0.9 (measured 0.17 % and
  //    0.01 % low). At Table 3's e = 0.152 the contact itself returns 1.39 % less (measured): the
  //    paper's soft rock (Table 4) is in contact for about 0.8 ms, and gravity's impulse over it
  //    is 0.6 % of the small rebound speed; the rest is the damped Hertz contact at low e under
  //    load. Allowed there: 2 %.
  TempDir dir;
  dir.write("sample.xyz", "1 0 0 4.02 0.02 dolomite\n");
  for (double e : {0.152, 0.5, 0.9}) {
    SCOPED_TRACE(e);
    const auto s = run_stand(dir, "restitution-drop.yaml", fmt::format("e{}", e),
                             {"particles.0.file=" + dir.file("sample.xyz"), "time.end=2.0 s", "time.step=5e-6 s",
                              "domain.max=[0.5, 0.5, 4.5]", fmt::format("interactions.0.restitution={}", e),
                              "interactions.0.sliding_friction=0"});
    const auto& d = s.at("measurements").at("drop");
    ASSERT_EQ(d.at("rebounds").get<int>(), 1);
    const auto& p = d.at("particles").at(0);
    const double reading = d.at("restitution_ellipse").get<double>();
    EXPECT_NEAR(reading, p.at("restitution_at_plate").get<double>(), 1e-6 * e);
    EXPECT_NEAR(d.at("restitution_from_heights").get<double>(), reading, 1e-6 * e);
    EXPECT_NEAR(reading, e, (e < 0.2 ? 0.02 : 0.01) * e);
    EXPECT_NEAR(p.at("fall_m").get<double>(), 4.0, 1e-3);
    std::printf("e = %.3f: ellipse reading %.5f (%.2f %% low)\n", e, reading, 100 * (1 - reading / e));
  }
}

TEST(Calibration, InclinedPlaneReadsRollingOrSlidingFriction) {
  // A sphere on a plate tilting at 2 deg/s: with the elastic-plastic rolling spring it starts
  // to roll at tan(theta) = mu_r when mu_r < mu_s, and to slide at tan(theta) = mu_s otherwise.
  // The reading lags the static angle by the time the sphere needs to move 0.2 mm while the
  // plate goes on tilting: measured +0.34 deg and +0.29 deg; allowed 0 to +0.6 deg.
  TempDir dir;
  const double deg = 180.0 / M_PI;
  {
    const auto s = run_stand(dir, "inclined-plane.yaml", "roll", {"time.end=13 s"});
    const auto& o = s.at("measurements").at("onset");
    ASSERT_TRUE(o.at("moved").get<bool>());
    EXPECT_EQ(o.at("mode"), "rolled");
    const double want = std::atan(0.4) * deg;
    EXPECT_GE(o.at("angle_deg").get<double>(), want);
    EXPECT_LE(o.at("angle_deg").get<double>(), want + 0.6);
  }
  {
    const auto s = run_stand(dir, "inclined-plane.yaml", "slide", {"time.end=17 s", "interactions.0.rolling_friction=0.9"});
    const auto& o = s.at("measurements").at("onset");
    ASSERT_TRUE(o.at("moved").get<bool>());
    EXPECT_EQ(o.at("mode"), "slid");
    const double want = std::atan(0.6) * deg;
    EXPECT_GE(o.at("angle_deg").get<double>(), want);
    EXPECT_LE(o.at("angle_deg").get<double>(), want + 0.6);
    // `end_run`: the run ended at the onset, at the plate's angle then (2 deg/s from 0.2 s)
    EXPECT_EQ(s.at("ended_by"), "measurement");
    EXPECT_NEAR(s.at("time_s").get<double>(), o.at("time_s").get<double>(), 1e-12);
    EXPECT_NEAR(o.at("angle_deg").get<double>(), 2.0 * (o.at("time_s").get<double>() - 0.2), 1e-3);
  }
}

TEST(Calibration, PouredMonodisperseFillHasARandomPackingAwayFromTheWalls) {
  // 12 mm spheres poured into the 150 mm cylinder (D/d = 12.5). Away from the wall, floor and
  // rim (the `interior` region) a poured frictional packing lies between random loose packing
  // at infinite friction, 0.536, and random close packing, 0.634 (Song, Wang & Makse, Nature
  // 453, 629, 2008); the whole cylinder, with its wall layers, is looser than the interior.
  // The interior holds a few hundred spheres, and its reading is chaotic: 12 pours (seeds
  // 1-6, lists updated or rebuilt when particles arrive; 2026-12-17) gave 0.541 on average,
  // sd 0.009, from 0.523 to 0.558. The lower bound allows two sd below RLP.
  TempDir dir;
  const auto s = run_stand(dir, "bulk-density.yaml", "fill",
                           {"feed.0.size_classes=[{range: [11 mm, 13 mm], fraction: 1, size: 12 mm}]"});
  const double rho = 2130;
  const double interior = s.at("measurements").at("interior").at("bulk_density_kg_m3").get<double>() / rho;
  const double whole = s.at("measurements").at("whole").at("bulk_density_kg_m3").get<double>() / rho;
  std::printf("solid fraction: interior %.4f, whole cylinder %.4f\n", interior, whole);
  EXPECT_GE(interior, 0.536 - 2 * 0.009);
  EXPECT_LE(interior, 0.634);
  EXPECT_LT(whole, interior);
  // the fill reached the rim: what stayed in the cylinder is more than half its volume's worth
  EXPECT_GT(whole, 0.45);
}

TEST(Calibration, HeapMeasurementReadsTheAngleOfAConeOfSpheres) {
  // A cone of 30 deg built from 4 mm spheres on a 4 mm lattice (the top three layers under the
  // surface z = H - r tan 30, no gravity, at rest): the heap measurement's surface fit must
  // read 30 deg. The lattice quantises each bin's top to the layer spacing a = 4 mm; over the
  // fit range of 20-120 mm that bounds the slope error by about a / (range / 2) = 0.08 in the
  // worst case, and least squares over 10 bins takes it well below: allowed 2 deg.
  TempDir dir;
  const double a = 0.004, H = 0.1, t = std::tan(30.0 * M_PI / 180.0);
  std::string xyz = "# id x y z radius\n";
  int id = 0;
  for (int i = -40; i <= 40; ++i)
    for (int j = -40; j <= 40; ++j) {
      const double x = i * a, y = j * a, h = H - std::hypot(x, y) * t;
      for (int k = 0; k < 60; ++k) {
        const double z = 0.5 * a + k * a; // centre; its top is z + a / 2
        if (z + 0.5 * a > h || z + 0.5 * a < h - 3 * a) continue;
        xyz += fmt::format("{} {:.6f} {:.6f} {:.6f} {}\n", ++id, x, y, z, 0.5 * a);
      }
    }
  dir.write("cone.xyz", xyz);
  const std::string sc = dir.write("heap.yaml", fmt::format(R"(name: heap
materials: {{include: {}/materials/kghm-copper-ore.yaml}}
domain: {{min: [-0.2, -0.2, -0.01], max: [0.2, 0.2, 0.2]}}
gravity: [0, 0, 0]
time: {{step: 1e-6 s, end: 2e-6 s}}
particles: [{{file: cone.xyz, material: dolomite}}]
measure:
  - {{name: heap, type: heap, region: {{type: box, min: [-0.2, -0.2, 0], max: [0.2, 0.2, 0.2]}}, point: [0, 0, 0],
     range: [20 mm, 120 mm], bin: 10 mm}}
output: {{every: 1e-6 s, vtk: false, plots: false}}
)", kSource));
  const std::vector<std::string> args{"run", sc, "--out", dir.file("out"), "--quiet", "--threads", "1"};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const auto h = read_json(dir.file("out/summary.json")).at("measurements").at("heap");
  std::printf("heap of %d spheres: %.3f deg, height %.4f m\n", id, h.at("angle_deg").get<double>(), h.at("height_m").get<double>());
  EXPECT_NEAR(h.at("angle_deg").get<double>(), 30.0, 2.0);
  EXPECT_NEAR(h.at("height_m").get<double>(), H, a);
  EXPECT_EQ(h.at("profile").size(), 10u);
}

TEST(Calibration, PistonForceBalancesTheCylinderAndStiffensWithTheModulus) {
  // The settled fill of compression-bed.yaml pressed 20 mm at 50 mm/s.
  // 1. At the end of the stroke the piston's force on the fill plus the fill's weight is
  //    carried by the cylinder's floor and wall; the rest is the fill's acceleration, small in
  //    a slow stroke at a step that resolves the loaded contacts (measured 1.5 %; allowed 5 %).
  // 2. The bed's stiffness rises with the rock's modulus: at a fixed packing, between not at
  //    all (contacts that only rearrange) and the Hertz ratio E2/E1 = 2.5/1.38 = 1.81 (contacts
  //    that only deform). Measured 1.62 at 1e-5 s. Allowed 1.2-1.9. (At a step of 2e-5 s the
  //    packing crept numerically and the stiffness fell as the modulus rose, ratio 0.57.)
  TempDir dir;
  double stiffness[2] = {0, 0};
  const char* modulus[2] = {"1.38e8 Pa", "2.5e8 Pa"};
  for (int k = 0; k < 2; ++k) {
    const auto s = run_stand(dir, "compression-bed.yaml", fmt::format("press{}", k),
                             {std::string("materials.0.youngs_modulus=") + modulus[k]});
    const auto& p = s.at("measurements").at("press");
    const double f = p.at("force_N").get<double>(), reaction = p.at("reaction_N").get<double>();
    stiffness[k] = p.at("stiffness_N_per_m").get<double>();
    std::printf("[measured] E = %s: piston %.1f N, reaction %.1f N, stiffness %.4g N/m\n", modulus[k], f, reaction,
                stiffness[k]);
    if (k == 0) {
      const double weight = 9.81 * s.at("mass_balance_kg").at("in_system").get<double>();
      ASSERT_GT(f, 1000.0) << "the piston did not compress the fill";
      EXPECT_NEAR(f + weight, reaction, 0.05 * f);
      const Csv c = read_csv(dir.file("press0/press.csv"));
      ASSERT_GT(c.rows.size(), 30u);
      EXPECT_NEAR(c.num(c.rows.size() - 1, "displacement_m"), 0.02, 1e-9);
    }
  }
  ASSERT_GT(stiffness[0], 0.0);
  EXPECT_GT(stiffness[1] / stiffness[0], 1.2);
  EXPECT_LT(stiffness[1] / stiffness[0], 1.9);
}

TEST(Calibration, CalibrateRecoversTheRollingFrictionOfTheInclinedPlane) {
  // Identifiability: the target is rubble's own reading at mu_r = 0.4 (Table 5, dolomite);
  // started at 0.2, the calibration must give 0.4 back within its reported uncertainty, and
  // that uncertainty must be narrower than +-0.1.
  TempDir dir;
  const std::string out = dir.file("cal");
  const std::vector<std::string> args = quick_calibration("calibration-incline.yaml", out);
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const auto c = read_json(out + "/calibration.json");
  const auto& b = c.at("best").at("mu_r");
  const double v = b.at("value").get<double>(), u = b.at("uncertainty").get<double>();
  std::printf("mu_r = %.4f +- %.4f after %d evaluations\n", v, u, c.at("evaluations").get<int>());
  EXPECT_GT(u, 0.0);
  EXPECT_LT(u, 0.1);
  EXPECT_LE(std::fabs(v - 0.4), u);
}

TEST(Calibration, TwoStandsTogetherRecoverSlidingAndRollingFriction) {
  // Identifiability with two stands in one fit (the reduced form of stage 1): the inclined
  // plane as it is (the sphere rolls at tan = mu_r) and with the pair's rolling friction at 5
  // (the sample cannot roll and slides at tan = mu_s). The targets are rubble's own readings at
  // Table 5's dolomite pair (0.6, 0.4), made here; the plate tilts at 20 deg/s to keep the
  // runs short. Started at (0.3, 0.7), where mu_r > mu_s hides mu_r from both stands (a
  // plateau that held BOBYQA at mu_s 0.47 without the presearch), after a 4 x 4 presearch the
  // fit must give both back within its reported uncertainty, each narrower than +-0.1; the
  // quadratic fit of the objective must find a minimum, and mu_r may not be set in the stand
  // where it is fixed. A third stand, `again` (the slide once more, standing for an expensive
  // stand such as the pour), is left out of the presearch (`presearch_stands`): the 16 grid
  // points run the two others only, in their own folder, and the fit runs all three.
  TempDir dir;
  const std::vector<std::string> common{"time.end=3 s", "geometry.0.motion=[{rotate: {axis: [0, -1, 0], point: [-0.15, 0, 0], speed: 20 deg/s, start: 0.2 s}}]"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.begin(), common.begin(), common.end());
    return more;
  };
  const double roll = run_stand(dir, "inclined-plane.yaml", "t-roll", with({})).at("measurements").at("onset").at("angle_deg").get<double>();
  const double slide = run_stand(dir, "inclined-plane.yaml", "t-slide", with({"interactions.0.rolling_friction=5"}))
                           .at("measurements").at("onset").at("angle_deg").get<double>();
  std::printf("targets at (0.6, 0.4): roll %.4f deg, slide %.4f deg\n", roll, slide);
  auto quoted = [](const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += (o.empty() ? "" : ", ") + std::string("\"") + x + "\"";
    return o;
  };
  const std::string cal = dir.write("joint.yaml", fmt::format(R"(name: joint
stands:
  - {{name: roll, file: {0}inclined-plane.yaml, replicates: 1, set: [{1}]}}
  - {{name: slide, file: {0}inclined-plane.yaml, replicates: 1, set: [{1}, "interactions.0.rolling_friction=5"]}}
  - {{name: again, file: {0}inclined-plane.yaml, replicates: 1, set: [{1}, "interactions.0.rolling_friction=5"]}}
parameters:
  - {{name: mu_s, key: interactions.0.sliding_friction, bounds: [0.1, 0.9], start: 0.3}}
  - {{name: mu_r, key: interactions.0.rolling_friction, bounds: [0.1, 0.9], start: 0.7, stands: [roll]}}
targets:
  - {{stand: roll, name: roll_angle, summary: measurements.onset.angle_deg, value: {2:.6f}, uncertainty: 0.1}}
  - {{stand: slide, name: slide_angle, summary: measurements.onset.angle_deg, value: {3:.6f}, uncertainty: 0.1}}
  - {{stand: again, name: slide_again, summary: measurements.onset.angle_deg, value: {3:.6f}, uncertainty: 0.1}}
method: bobyqa
presearch: 4
presearch_stands: [roll, slide]
budget: 20
cores: 2
)", kCal, quoted(common), roll, slide));
  const std::string out = dir.file("cal");
  const std::vector<std::string> args{"calibrate", cal, "--out", out};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const auto c = read_json(out + "/calibration.json");
  for (const auto& [name, truth] : {std::pair{"mu_s", 0.6}, std::pair{"mu_r", 0.4}}) {
    const auto& b = c.at("best").at(name);
    const double v = b.at("value").get<double>(), u = b.at("uncertainty").get<double>();
    std::printf("%s = %.4f +- %.4f (Table 5: %.1f) after %d evaluations\n", name, v, u, truth, c.at("evaluations").get<int>());
    EXPECT_GT(u, 0.0) << name;
    EXPECT_LT(u, 0.1) << name;
    EXPECT_LE(std::fabs(v - truth), u) << name;
  }
  EXPECT_TRUE(c.at("quadratic").at("ok").get<bool>()) << c.at("quadratic").dump();
  // the presearch: 16 points on roll and slide, in presearch/, none of them a fit evaluation
  const auto& pre = c.at("presearch");
  EXPECT_EQ(pre.at("evaluations").get<int>(), 16);
  EXPECT_EQ(pre.at("stands"), nlohmann::json::array({"roll", "slide"}));
  EXPECT_TRUE(fs::exists(out + "/presearch/evals/e0015-slide-r1/summary.json"));
  EXPECT_FALSE(fs::exists(out + "/presearch/evals/e0000-again-r1"));
  EXPECT_TRUE(fs::exists(out + "/evals/e0000-again-r1/summary.json"));
  // (0.633, 0.367) is the grid point nearest (0.6, 0.4)
  EXPECT_NEAR(pre.at("best").at(0).get<double>(), 0.1 + 0.8 * 2 / 3, 1e-12);
  EXPECT_NEAR(pre.at("best").at(1).get<double>(), 0.1 + 0.8 / 3, 1e-12);
  // every slide run kept the pair's rolling friction at 5: mu_r is not set there
  const std::string log = read_bytes(out + "/evals/e0000-slide-r1/log.txt");
  EXPECT_EQ(log.find("interactions.0.rolling_friction=0.7"), std::string::npos) << log;
  EXPECT_NE(log.find("interactions.0.rolling_friction=5"), std::string::npos) << log;
}

TEST(Calibration, CurveTargetFindsTheModulusThatMadeTheCurve) {
  // A curve target alone (no scalar target): the piston's force-displacement curve of the
  // settled-fill compression stand, made here at E = 1.5e8 Pa over a 10 mm stroke, against a
  // grid of 1.0, 1.5 and 2.0e8 Pa. Every evaluation compresses the same packing and the run is
  // deterministic, so the grid point 1.5e8 reproduces the curve exactly (objective 0) and must
  // be the best; the other two must not fit (objective > 0).
  TempDir dir;
  const std::vector<std::string> common{"time.end=0.25 s", "measure.0.range=[2 mm, 10 mm]"};
  auto sets = common;
  sets.push_back("materials.0.youngs_modulus=1.5e8 Pa");
  (void)run_stand(dir, "compression-bed.yaml", "truth", sets);
  const std::string cal = dir.write("curve.yaml", fmt::format(R"(name: curve
stand: {0}compression-bed.yaml
set: ["{1}", "{2}"]
parameters:
  - {{name: E, key: materials.0.youngs_modulus, bounds: [1e8, 2e8]}}
targets:
  - {{name: force, curve: {{file: {3}, x: displacement_m, y: force_N}}, output: press.csv}}
method: grid
grid: 3
scan: false
cores: 2
)", kCal, common[0], common[1], dir.file("truth/press.csv")));
  const std::string out = dir.file("cal");
  const std::vector<std::string> args{"calibrate", cal, "--out", out};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const auto c = read_json(out + "/calibration.json");
  EXPECT_DOUBLE_EQ(c.at("best").at("E").at("value").get<double>(), 1.5e8);
  EXPECT_EQ(c.at("objective").get<double>(), 0.0);
  const Csv ev = read_csv(out + "/evaluations.csv");
  ASSERT_EQ(ev.rows.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    if (ev.num(k, "E") != 1.5e8) {
      EXPECT_GT(ev.num(k, "objective"), 0.0) << ev.num(k, "E");
    }
}

TEST(Calibration, CalibrateResumesAndWritesItsOutputs) {
  TempDir dir;
  const std::string out = dir.file("cal");
  const std::vector<std::string> args = quick_calibration("calibration-restitution.yaml", out);
  const Result r1 = run(dir, args);
  ASSERT_EQ(r1.code, 0) << describe(args, r1);
  const auto c1 = read_json(out + "/calibration.json");
  const int n = c1.at("evaluations").get<int>();
  // the contact restitution that reads 0.152 lies a little above it (gravity in the contact)
  const double e = c1.at("best").at("e").at("value").get<double>();
  EXPECT_GT(e, 0.152);
  EXPECT_LT(e, 0.152 * 1.03);
  const Csv ev = read_csv(out + "/evaluations.csv");
  EXPECT_EQ(ev.rows.size(), static_cast<std::size_t>(n));
  EXPECT_TRUE(fs::exists(out + "/calibration.png"));
  // calibrated.yaml is a material library with the fitted value in it
  MaterialTable t;
  load_material_library(out + "/calibrated.yaml", t);
  EXPECT_NEAR(t.pair(t.id("cast_steel"), t.id("dolomite")).restitution, e, 1e-12);
  // again: every evaluation is reused, none is run
  std::size_t dirs = 0;
  for (const auto& d : fs::directory_iterator(out + "/evals")) dirs += d.is_directory() ? 1 : 0;
  const Result r2 = run(dir, args);
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_NE(r2.output.find(fmt::format("{} evaluations reused", n)), std::string::npos) << r2.output;
  std::size_t dirs2 = 0;
  for (const auto& d : fs::directory_iterator(out + "/evals")) dirs2 += d.is_directory() ? 1 : 0;
  EXPECT_EQ(dirs2, dirs);
  EXPECT_EQ(read_json(out + "/calibration.json").at("best").at("e").at("value").get<double>(), e);
}

TEST(Calibration, PouringStandStage2SetsEveryTiedKeyToTheSameValue) {
  // The paper's stage 2 on the pouring stand (quick profile: a 0.6 kg sample, one replicate,
  // four evaluations): one rolling friction shared by the three cross pairs. Every run of every
  // evaluation must carry the three keys at one value, and the poured mass must respond to it.
  TempDir dir;
  const std::string out = dir.file("cal");
  const std::vector<std::string> args = quick_calibration("calibration-stage2.yaml", out);
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const Csv ev = read_csv(out + "/evaluations.csv");
  ASSERT_GE(ev.rows.size(), 3u);
  double lo = 1e9, hi = -1e9;
  for (std::size_t k = 0; k < ev.rows.size(); ++k) {
    const std::string v = ev.str(k, "mu_r_cross");
    const std::string log = read_bytes(fmt::format("{}/evals/e{:04d}-r1/log.txt", out, k));
    for (int pair : {3, 4, 5})
      EXPECT_NE(log.find(fmt::format("interactions.{}.rolling_friction={}", pair, v)), std::string::npos)
          << "evaluation " << k << " pair " << pair << " at " << v;
    lo = std::min(lo, ev.num(k, "poured_mass"));
    hi = std::max(hi, ev.num(k, "poured_mass"));
  }
  EXPECT_GT(hi - lo, 0.0) << "the poured mass does not depend on the cross pairs' rolling friction";
}

TEST(Calibration, BadCalibrationFilesExit2NamingFileLineAndKey) {
  TempDir dir;
  const std::string stand = kCal + "restitution-drop.yaml";
  const std::string head = "name: bad\nstand: " + stand + "\n";
  const std::string target = "targets:\n  - {name: r, summary: measurements.drop.restitution_ellipse, value: 0.15}\n";
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> words;
  };
  const std::vector<Case> cases = {
      {"a key path that does not exist",
       head + "parameters:\n  - {name: e, key: interactions.0.restitutio, bounds: [0.1, 0.5]}\n" + target,
       {"bad.yaml:4", "interactions.0.restitutio", "does not exist"}},
      {"bounds reversed", head + "parameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.5, 0.1]}\n" + target,
       {"bad.yaml:4", "bounds", "reversed"}},
      {"a bound outside the valid range",
       head + "parameters:\n  - {name: mu, key: interactions.0.sliding_friction, bounds: [-0.2, 0.5]}\n" + target,
       {"bad.yaml:4", "bound -0.2", "sliding_friction"}},
      {"a target without a value",
       head + "parameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n"
              "targets:\n  - {name: r, summary: measurements.drop.restitution_ellipse}\n",
       {"bad.yaml:6", "target 'r' has no value"}},
      {"a curve file that cannot be read",
       head + "parameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n"
              "targets:\n  - {name: c, curve: {file: nothere.csv, x: a, y: b}, output: press.csv}\n",
       {"bad.yaml:6", "nothere.csv", "cannot read the curve file"}},
      {"an unknown method",
       head + "method: newton\nparameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n" + target,
       {"bad.yaml:3", "unknown method 'newton'"}},
      {"a stand that does not exist", "name: bad\nstand: nothere.yaml\nparameters: []\n" + target,
       {"bad.yaml:2", "does not exist"}},
      {"presearch stands without a presearch",
       head + "presearch_stands: [restitution-drop]\nparameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n" + target,
       {"bad.yaml:3", "presearch_stands needs a presearch"}},
      {"a presearch stand that does not exist",
       head + "presearch: 3\npresearch_stands: [drop]\nparameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n" + target,
       {"bad.yaml:4", "no stand named 'drop'"}},
      {"a tolerance outside (0, 0.5)",
       head + "tolerance: 0.7\nparameters:\n  - {name: e, key: interactions.0.restitution, bounds: [0.1, 0.5]}\n" + target,
       {"bad.yaml:3", "tolerance must be in (0, 0.5)"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string f = dir.write("bad.yaml", c.text);
    const std::string out = dir.file("out");
    const Result r = run(dir, {"calibrate", f, "--out", out});
    EXPECT_EQ(r.code, 2) << r.output;
    for (const auto& w : c.words) EXPECT_NE(r.output.find(w), std::string::npos) << "'" << w << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << "nothing is run or written for a refused file";
  }
}

} // namespace
} // namespace rubble::regression

namespace rubble::regression {
namespace {

// Every shipped calibration file, in every profile it defines: `rubble check` sets up each of
// its stands at the start values, as `rubble calibrate` would, and prints the expected number of
// evaluations (the file, its stands and the bounds all load).
std::vector<std::string> shipped_calibrations() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kCal))
    if (e.path().extension() == ".yaml" && e.path().stem().string().rfind("calibration-", 0) == 0)
      out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

class ShippedCalibration : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedCalibration, ChecksInEveryProfile) {
  TempDir dir;
  const std::string file = kCal + GetParam() + ".yaml";
  std::vector<std::string> profiles{"full"};
  const std::string text = read_bytes(file);
  for (const char* p : {"quick", "identify", "grid"})
    if (text.find(std::string("\n  ") + p + ":") != std::string::npos) profiles.push_back(p);
  for (const auto& p : profiles) {
    SCOPED_TRACE(p);
    const std::vector<std::string> args{"check", file, "--profile", p};
    const Result r = run(dir, args);
    EXPECT_EQ(r.code, 0) << describe(args, r);
    EXPECT_NE(r.output.find("is valid"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("expected cost: about"), std::string::npos) << r.output;
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedCalibration, ::testing::ValuesIn(shipped_calibrations()), string_param_name);

} // namespace
} // namespace rubble::regression
