// Every examples/*.yaml runs as shipped (found when the test program starts, so a new
// example is tested without editing this file): exit 0, a complete summary, the mass balance
// from the run's own files, the fed mass against the feed specification, particles inside
// the domain, and checks of what each example is about. `rubble check` validates each one and
// prints the Rayleigh time of every fed material at its smallest size, compared here with the
// value computed from its definition.
//
// Plots cost a matplotlib start-up per run, so they are switched off except for
// settling-box, which checks that psd.png and mass.png are PNG images.
#include "regression_support.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "rubble/io/scenario.hpp"
#include "rubble/io/xyz_reader.hpp"

using namespace rubble::regression;

namespace {

std::vector<std::string> example_files() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kSource + "/examples", ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string example_path(const std::string& name) { return kSource + "/examples/" + name + ".yaml"; }

/// Mass a feed has inserted by the end of a run when the region always had room: insertion
/// events at start, start + insert_every, ... strictly before min(end, stop), each inserting
/// what is due up to its own time + insert_every (capped at stop and at total_mass).
double feed_target(const rubble::FeedSpec& f, double end) {
  const double until = std::min(end, f.stop);
  if (until <= f.start) return 0;
  const double n = std::ceil((until - f.start) / f.insert_every - 1e-6);
  double m = f.rate > 0 ? f.rate * (std::min(f.stop, f.start + n * f.insert_every) - f.start)
                        : std::numeric_limits<double>::infinity();
  if (f.total_mass > 0) m = std::min(m, f.total_mass);
  return m;
}

/// Half a particle per (size class, lithology): how far the feeder may be from its target.
double feed_tolerance(const rubble::FeedSpec& f, const rubble::MaterialTable& mats) {
  double t = 0;
  for (const auto& c : f.size_classes)
    for (const auto& [name, frac] : f.lithology) t += 0.5 * sphere_mass(mats[mats.id(name)].density, c.size);
  return t;
}

bool is_png(const std::string& path) {
  const std::string b = read_bytes(path);
  // signature, then the IHDR chunk with a width and height that are not zero
  if (b.size() < 33 || b.compare(0, 8, "\x89PNG\r\n\x1a\n", 8) != 0 || b.compare(12, 4, "IHDR") != 0) return false;
  auto be32 = [&](std::size_t p) {
    return (std::uint32_t(std::uint8_t(b[p])) << 24) | (std::uint32_t(std::uint8_t(b[p + 1])) << 16) |
           (std::uint32_t(std::uint8_t(b[p + 2])) << 8) | std::uint32_t(std::uint8_t(b[p + 3]));
  };
  return be32(16) > 0 && be32(20) > 0 && b.compare(b.size() - 8, 4, "IEND") == 0;
}

class Example : public ::testing::TestWithParam<std::string> {};

} // namespace

TEST_P(Example, RunsAsShipped) {
  const std::string name = GetParam();
  const std::string file = example_path(name);
  const rubble::Scenario sc = rubble::load_scenario(file);
  const bool plots = name == "settling-box";
  TempDir dir;
  const std::string out = dir.file("out");
  std::vector<std::string> args{"run", file, "--out", out, "--quiet", "--threads", "1"};
  if (!plots) args.insert(args.end(), {"--set", "output.plots=false"});
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);

  const nlohmann::json s = read_json(out + "/summary.json");
  EXPECT_TRUE(s["completed"].get<bool>());
  EXPECT_EQ(s["scenario"].get<std::string>(), sc.name);
  EXPECT_EQ(s["steps"].get<long>(), std::llround(sc.end / sc.dt));
  EXPECT_NEAR(s["time_s"].get<double>(), sc.end, 1e-9 * sc.end);
  expect_mass_balance(out);

  // the feed delivered what was asked, to half a particle per class and lithology
  double want = 0, tol = 0;
  for (const auto& f : sc.feed) {
    want += feed_target(f, sc.end);
    tol += feed_tolerance(f, sc.materials);
  }
  const double fed = s["mass_balance_kg"]["fed"].get<double>();
  if (!sc.feed.empty()) {
    EXPECT_LE(std::fabs(fed - want), tol * (1 + 1e-9)) << "fed " << fed << " kg, asked " << want;
  }

  // the last timeseries row, the summary and the last frame agree on the particle count,
  // and every particle left in the system is inside the domain. Sinks and the domain are
  // applied before each step, so a particle may have crossed during the very last one: it
  // moved at most v dt < 50 m/s x 2e-5 s = 1 mm, the margin allowed.
  const Csv ts = read_csv(out + "/timeseries.csv");
  ASSERT_FALSE(ts.rows.empty());
  const std::size_t last = ts.rows.size() - 1;
  EXPECT_EQ(ts.num(last, "particles"), s["particles"].get<double>());
  Vtu v;
  if (sc.output.vtk) {
    v = read_vtu(last_frame(out));
    EXPECT_EQ(static_cast<double>(v.points), s["particles"].get<double>());
    ASSERT_EQ(v.xyz.size(), 3 * v.points);
    ASSERT_EQ(v.f64["radius"].size(), v.points);
    for (std::size_t i = 0; i < v.points; ++i) {
      const double x = v.xyz[3 * i], y = v.xyz[3 * i + 1], z = v.xyz[3 * i + 2];
      const double e = 1e-3;
      EXPECT_TRUE(x >= sc.domain_min.x - e && x <= sc.domain_max.x + e && y >= sc.domain_min.y - e &&
                  y <= sc.domain_max.y + e && z >= sc.domain_min.z - e && z <= sc.domain_max.z + e)
          << "particle " << i << " at (" << x << ", " << y << ", " << z << ") outside the domain";
    }
  }

  if (name == "settling-box") {
    // settled: the rms speed sqrt(2 KE / M) is below 3 cm/s (while pouring it is ~1.3 m/s and
    // KE ~4.6 J), and every particle is inside the box [0, 0.2] x [0, 0.2] x [0, 0.55], its
    // surface at most 5 % of its radius into a wall (measured: < 1 %; Hertz overlaps under the
    // ~0.13 m pile are well below that), the top of the pile below 0.2 m (5.6 kg of ore at a
    // packing of ~0.6 fills 0.11 m of the 0.04 m^2 box)
    const double ke = ts.num(last, "kinetic_J"), mass = ts.num(last, "mass_system_kg");
    EXPECT_LT(ke, 0.5 * mass * 0.03 * 0.03) << "kinetic energy " << ke << " J of " << mass << " kg";
    double ke_max = 0;
    for (std::size_t k = 0; k < ts.rows.size(); ++k) ke_max = std::max(ke_max, ts.num(k, "kinetic_J"));
    EXPECT_LT(ke, 1e-3 * ke_max);
    ASSERT_GT(v.points, 3000u); // 5.56 kg of 1-3 g particles
    for (std::size_t i = 0; i < v.points; ++i) {
      const double x = v.xyz[3 * i], y = v.xyz[3 * i + 1], z = v.xyz[3 * i + 2], rad = v.f64["radius"][i];
      const double slack = 0.05 * rad;
      EXPECT_TRUE(x - rad >= -slack && x + rad <= 0.2 + slack && y - rad >= -slack && y + rad <= 0.2 + slack &&
                  z - rad >= -slack && z < 0.2)
          << "particle " << i << " (r = " << rad << ") at (" << x << ", " << y << ", " << z << ")";
    }
    EXPECT_EQ(s["mass_balance_kg"]["through_sinks"].get<double>(), 0.0);
    EXPECT_EQ(s["mass_balance_kg"]["left_domain"].get<double>(), 0.0);
    EXPECT_TRUE(is_png(out + "/psd.png")) << out + "/psd.png";
    EXPECT_TRUE(is_png(out + "/mass.png")) << out + "/mass.png";
  }
  if (name == "hopper-discharge") {
    // the hopper empties through its slot onto the product plane at z = -0.1 m: part of the
    // 4 kg has passed by 1.2 s, nothing left the domain, and what is still in the system is
    // above the plane (less the last step's motion, as above). The 60 mm slot is 3.75-7.5
    // particle diameters wide, where arches form and break: the share that passes is chaotic.
    // Measured 24-54 % over seeds 1-5 and over changes that only reorder the force sums (the
    // skin, partial list builds); a blocked slot or a broken sink gives 0. Hence 10 %.
    const auto& mb = s["mass_balance_kg"];
    EXPECT_GT(mb["through_sinks"].get<double>(), 0.10 * fed);
    EXPECT_EQ(mb["left_domain"].get<double>(), 0.0);
    for (std::size_t i = 0; i < v.points; ++i) EXPECT_GT(v.xyz[3 * i + 2], -0.1 - 1e-3) << "particle " << i;
  }
}

TEST_P(Example, CheckPrintsRayleighTimes) {
  const std::string name = GetParam();
  const std::string file = example_path(name);
  const rubble::Scenario sc = rubble::load_scenario(file);
  TempDir dir;
  const std::vector<std::string> args{"check", file};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  EXPECT_NE(r.output.find(fmt::format("{}: scenario '{}' is valid", file, sc.name)), std::string::npos) << r.output;
  double min_tr = 0;
  std::string min_mat;
  std::size_t initial = 0;
  for (const auto& p : sc.particles) {
    // the smallest particle of the file, with its own material or the file's default
    const rubble::XyzFile xyz = rubble::read_xyz(p.file);
    initial += xyz.particles.size();
    double dmin = 0;
    std::string mat = p.material;
    for (const auto& q : xyz.particles)
      if (dmin == 0 || 2 * q.radius < dmin) {
        dmin = 2 * q.radius;
        if (!q.material.empty()) mat = q.material;
      }
    const auto& m = sc.materials[sc.materials.id(mat)];
    const double tr = rayleigh(0.5 * dmin, m.youngs_modulus, m.poisson_ratio, m.density);
    const std::string line = fmt::format("Rayleigh time of {} at d = {:.4g} mm ({}): {:.4g} s", mat, 1e3 * dmin, p.file, tr);
    EXPECT_NE(r.output.find(line), std::string::npos) << "missing: " << line << "\n" << r.output;
    if (min_tr == 0 || tr < min_tr) {
      min_tr = tr;
      min_mat = mat;
    }
  }
  EXPECT_NE(r.output.find(fmt::format("initial particles: {}; time step", initial)), std::string::npos) << r.output;
  for (const auto& f : sc.feed) {
    double dmin = f.size_classes.front().size;
    for (const auto& c : f.size_classes) dmin = std::min(dmin, c.size);
    for (const auto& [mat, frac] : f.lithology) {
      const auto& m = sc.materials[sc.materials.id(mat)];
      const double tr = rayleigh(0.5 * dmin, m.youngs_modulus, m.poisson_ratio, m.density);
      const std::string line =
          fmt::format("Rayleigh time of {} at d = {:.4g} mm (feed '{}'): {:.4g} s", mat, 1e3 * dmin, f.name, tr);
      EXPECT_NE(r.output.find(line), std::string::npos) << "missing: " << line << "\n" << r.output;
      if (min_tr == 0 || tr < min_tr) {
        min_tr = tr;
        min_mat = mat;
      }
    }
  }
  EXPECT_NE(r.output.find(fmt::format("{:.0f} steps to t = ", std::round(sc.end / sc.dt))), std::string::npos)
      << r.output;
  if (min_tr > 0) {
    EXPECT_NE(r.output.find(fmt::format("time step {:.4g} s = {:.1f} % of the smallest Rayleigh time ({})", sc.dt,
                                        100 * sc.dt / min_tr, min_mat)),
              std::string::npos)
        << r.output;
  }
  if (name == "settling-box") {
    // by hand: dolomite, E 1.38e8 Pa, nu 0.35, rho 2130 kg/m3, d = (8 + 11.3) / 2 = 9.65 mm:
    // G = 5.111e7 Pa, T_R = pi 4.825e-3 sqrt(2130 / 5.111e7) / 0.9337 = 1.048e-4 s;
    // 2e-5 s is 19.1 % of it. The feed: 40 t/h for 0.5 s = 5.556 kg.
    EXPECT_NE(r.output.find("Rayleigh time of dolomite at d = 9.65 mm (feed 'ore'): 0.0001048 s"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("time step 2e-05 s = 19.1 % of the smallest Rayleigh time (dolomite)"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("feed 'ore': 5.556 kg in 0.5 s"), std::string::npos) << r.output;
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, Example, ::testing::ValuesIn(example_files()), string_param_name);

TEST(Examples, AtLeastTheDocumentedOnesExist) {
  const auto ex = example_files();
  EXPECT_NE(std::find(ex.begin(), ex.end(), "settling-box"), ex.end());
}

TEST(Examples, CheckRefusesATooLongStep) {
  // the same example with a step of 1e-4 s: 95 % of dolomite's Rayleigh time at 9.65 mm
  TempDir dir;
  const std::string file = example_path("settling-box");
  const std::vector<std::string> args{"check", file, "--set", "time.step=1e-4 s"};
  const Result r = run(dir, args);
  EXPECT_EQ(r.code, 2) << describe(args, r);
  EXPECT_NE(r.output.find("time step 0.0001 s = 95.4 % of the smallest Rayleigh time (dolomite)"), std::string::npos)
      << r.output;
  // with the message `run` gives (the bad-input corpus holds the two equal)
  EXPECT_NE(r.output.find("time step 0.0001 s exceeds 40 % of the Rayleigh time 0.0001048 s of dolomite"), std::string::npos)
      << r.output;
  // and `run` refuses it before writing anything, naming both times
  const std::vector<std::string> a2{"run", file, "--out", dir.file("out"), "--quiet", "--set", "time.step=1e-4 s"};
  const Result r2 = run(dir, a2);
  EXPECT_EQ(r2.code, 2) << describe(a2, r2);
  EXPECT_NE(r2.output.find("time step 0.0001 s exceeds 40 % of the Rayleigh time 0.0001048 s of dolomite at d = "
                           "0.00965 m fed by 'ore'; the largest allowed step is 4.192e-05 s"),
            std::string::npos)
      << r2.output;
  EXPECT_FALSE(fs::exists(dir.file("out/summary.json")));
}

TEST(Examples, BadInputExitsWithTwo) {
  TempDir dir;
  const std::string f = dir.write("typo.yaml", "materials: {include: builtin:kghm-copper-ore}\n"
                                               "domain: {min: [0, 0, 0], max: [1, 1, 1]}\n"
                                               "time: {step: 1e-5 s, ennd: 1 s}\n");
  for (const char* cmd : {"run", "check"}) {
    const std::vector<std::string> args{cmd, f};
    const Result r = run(dir, args);
    EXPECT_EQ(r.code, 2) << describe(args, r);
    EXPECT_NE(r.output.find(f + ":3:22: time.ennd: unknown key 'ennd' (allowed here: step, end, force_step)"),
              std::string::npos)
        << describe(args, r);
  }
}
