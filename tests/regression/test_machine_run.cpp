// Machines end to end through `rubble run`: the shipped machine examples (examples/machines)
// run short, with their part outputs checked against their definitions, and a run with a
// rotating part and a hinged body stopped and continued ends byte-identical.
#include "regression_support.hpp"

#include <cmath>
#include <set>

#include "rubble/geometry/stl.hpp"

using namespace rubble::regression;

namespace {

std::vector<std::string> machine(const std::string& name, const std::string& out, const std::string& end,
                                 std::vector<std::string> more = {}) {
  std::vector<std::string> a{"run", kSource + "/examples/machines/" + name + ".yaml", "--out", out, "--quiet",
                             "--threads", "1", "--set", "output.plots=false", "--set", "time.end=" + end};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

} // namespace

TEST(MachineRun, PaddleMixerRestartIsByteIdenticalAndPowerIsTorqueTimesRate) {
  TempDir dir;
  const std::string full = dir.file("full"), split = dir.file("split");
  const std::vector<std::string> ck{"--set", "output.every=0.01 s", "--set", "output.checkpoint_every=0.1 s"};
  auto a = machine("paddle-mixer", full, "0.2 s", ck);
  a.insert(a.end(), {"--set", "output.stl=true"});
  const Result r1 = run(dir, a);
  ASSERT_EQ(r1.code, 0) << describe(a, r1);
  const auto b = machine("paddle-mixer", split, "0.15 s", ck);
  const Result r2 = run(dir, b);
  ASSERT_EQ(r2.code, 0) << describe(b, r2);
  auto c = machine("paddle-mixer", split, "0.2 s", ck);
  c.insert(c.end(), {"--restart", split + "/checkpoint.rbk"});
  const Result r3 = run(dir, c);
  ASSERT_EQ(r3.code, 0) << describe(c, r3);
  for (const char* f : {"checkpoint.rbk", "timeseries.csv", "walls_000020.vtu", "particles_000020.vtu"})
    EXPECT_TRUE(read_bytes(full + "/" + f) == read_bytes(split + "/" + f)) << f << " differs after the restart";

  const Csv ts = read_csv(full + "/timeseries.csv");
  ASSERT_EQ(ts.rows.size(), 21u);
  // by 0.15 s the ore lies on the paddle and the flap, so the restart crossed contacts
  EXPECT_GE(ts.num(15, "wall_contacts"), 3);
  double worst = 0, peak = 0;
  for (std::size_t k = 0; k < ts.rows.size(); ++k) {
    // the law: 60 rpm reached linearly over 0.1 s
    const double t = ts.num(k, "time_s"), w = 2 * M_PI * std::min(1.0, t / 0.1);
    // the particles' torque on the paddle about its axis +y: the drive's power is -axial x rate
    const double p = ts.num(k, "paddle_power_W"), q = ts.num(k, "paddle_axial_torque_Nm");
    peak = std::max(peak, std::fabs(p));
    worst = std::max(worst, std::fabs(p + q * w));
    // the axis is y: the axial torque is the y component of the torque about the axis point
    EXPECT_EQ(q, ts.num(k, "paddle_ty_Nm")) << "row " << k;
  }
  // same forces, two formulas (F.v + tau_d.w against -tau_axis w): round-off only
  EXPECT_GT(peak, 0.01) << "the paddle never pushed the ore";
  EXPECT_LE(worst, 1e-9 * peak);
  // the flap hangs free: its angle moves, within its stops
  double amin = 1e9, amax = -1e9;
  for (std::size_t k = 0; k < ts.rows.size(); ++k) {
    amin = std::min(amin, ts.num(k, "flap_angle_rad"));
    amax = std::max(amax, ts.num(k, "flap_angle_rad"));
  }
  EXPECT_GT(amax - amin, 0.05);
  EXPECT_GE(amin, -M_PI / 2 - 1e-12);
  EXPECT_LE(amax, M_PI / 2 + 1e-12);
  // drive work grows with the power it integrates: energy(0.2) ~ sum of power dt
  const nlohmann::json s = read_json(full + "/summary.json");
  ASSERT_EQ(s["parts"].size(), 2u);
  EXPECT_EQ(s["parts"][0]["name"], "paddle");
  EXPECT_EQ(s["parts"][1]["kind"], "hinged");
  EXPECT_GT(s["parts"][0]["wear_volume_m3"].get<double>(), 0);
  const Vtu w = read_vtu(full + "/walls_000020.vtu");
  EXPECT_EQ(w.components.count("wear_depth_m"), 1u);
  // the paddle exported at t = 0.2 s where the law puts it: turned about y through
  // (0.15, 0, 0.16) by 2 pi (0.2 - 0.1 / 2) rad; corner (0.05, 0.02, 0.16) of the rest pose.
  // STL stores floats: 1e-6 m.
  const auto mesh = rubble::read_stl(full + "/stl/paddle_000020.stl");
  ASSERT_EQ(mesh.triangles.size(), 2u);
  const double th = 2 * M_PI * 0.15;
  const rubble::Vec3 want{0.15 + std::cos(th) * -0.1, 0.02, 0.16 - std::sin(th) * -0.1};
  double best = 1e9;
  for (const auto& t : mesh.triangles)
    for (const auto& v : t) best = std::min(best, rubble::norm(v - want));
  EXPECT_LT(best, 1e-6);
}

TEST(MachineRun, HammerCrusherAndJawCrusherRunWithBalancedMass) {
  TempDir dir;
  for (const char* name : {"hammer-crusher", "jaw-crusher"}) {
    const std::string out = dir.file(name);
    const bool jaw = std::string(name) == "jaw-crusher";
    // the jaw needs a few strokes (5 Hz) to crush; the hammers are at speed after 0.2 s
    const auto a = machine(name, out, jaw ? "1.0 s" : "0.3 s");
    const Result r = run(dir, a);
    ASSERT_EQ(r.code, 0) << describe(a, r);
    const nlohmann::json s = read_json(out + "/summary.json");
    EXPECT_TRUE(s["completed"].get<bool>());
    // fed = in the machine + through the sinks + out of the domain + fines, to round-off
    const auto& mb = s["mass_balance_kg"];
    EXPECT_GT(mb["fed"].get<double>(), 1.0);
    EXPECT_LE(std::fabs(mb["error"].get<double>()), 1e-12 * mb["fed"].get<double>());
    EXPECT_GT(s["breakage"]["breakage_events"].get<double>(), 0) << name;
    if (!jaw) {
      // rotor, 2 x 4 hinged hammers, grate
      ASSERT_EQ(s["parts"].size(), 10u);
      int hinged = 0;
      for (const auto& p : s["parts"]) hinged += p["kind"] == "hinged";
      EXPECT_EQ(hinged, 8);
      // by 0.3 s the rotor is at speed: the hammers stand out radially (pin friction damped
      // the swing they started with at rest); 0.35 rad allows for blows of the rocks
      for (const auto& p : s["parts"])
        if (p["kind"] == "hinged") {
          EXPECT_LT(std::fabs(p["angle_rad"].get<double>()), 0.35) << p["name"];
        }
    } else {
      // the moving jaw crushes: it does work, and ore leaves through the outlet
      EXPECT_GT(s["parts"][1]["drive_energy_J"].get<double>(), 10) << "the moving jaw did no work";
      EXPECT_GT(mb["through_sinks"].get<double>(), 0.1);
    }
  }
}

// The step must suit the smallest fragment: its Rayleigh time (dolomite, d = 8 mm:
// T_R = pi 4e-3 sqrt(2130 / 5.111e7) / 0.9337 = 8.69e-5 s, 40 % = 3.48e-5 s) and its impact
// at the fastest machine speed (hammer tips + feed + free fall, 25.6 m/s here: a Hertz
// contact of 1.2e-4 s, so 3e-5 s gives 4 steps in it, fewer than the 8 required).
TEST(MachineRun, StepTooLargeForFragmentsIsRefused) {
  TempDir dir;
  const auto a = machine("hammer-crusher", dir.file("a"), "0.001 s", {"--set", "time.step=4e-5 s"});
  const Result r1 = run(dir, a);
  EXPECT_EQ(r1.code, 2) << describe(a, r1);
  EXPECT_NE(r1.output.find("exceeds 40 % of the Rayleigh time 8.688e-05 s of dolomite fragments of d = 0.008 m"),
            std::string::npos)
      << r1.output;
  const auto b = machine("hammer-crusher", dir.file("b"), "0.001 s", {"--set", "time.step=3e-5 s"});
  const Result r2 = run(dir, b);
  EXPECT_EQ(r2.code, 2) << describe(b, r2);
  EXPECT_NE(r2.output.find("a dolomite fragment of d = 0.008 m hitting at 25.6 m/s"), std::string::npos) << r2.output;
  EXPECT_NE(r2.output.find("only 4.0 time steps; at least 8 are needed"), std::string::npos) << r2.output;
}
