// `rubble study` end to end: the shipped study's quick profile from scenario to report, resume
// after an interruption (bit-identical to an uninterrupted run), bad study files refused with
// exit 2 before anything is written, and the plant feed of the shipped crusher against Table 7.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "regression_support.hpp"
#include "rubble/analysis/size_distribution.hpp"
#include "rubble/io/scenario.hpp"

namespace rubble::regression {
namespace {

const std::string kStudy = kSource + "/studies/doroszuk-krol-2022/study.yaml";

/// Mass balance of one run folder with breakage: initial + fed = in system + through sinks +
/// left the domain + fines, in summary.json (17 digits: 1e-9 of the input is ample room for the
/// ~1e-15 round-off of the sums) and in every timeseries row (10 printed digits on each of
/// five non-negative terms: at most 0.5e-9 each of the input, so 3e-9 of it).
void expect_balance_with_fines(const std::string& dir) {
  const auto s = read_json(dir + "/summary.json");
  const auto& mb = s.at("mass_balance_kg");
  const double in = mb.at("initial").get<double>() + mb.at("fed").get<double>();
  ASSERT_GT(in, 0.0) << dir;
  const double out = mb.at("in_system").get<double>() + mb.at("through_sinks").get<double>() +
                     mb.at("left_domain").get<double>() + mb.at("fines").get<double>();
  EXPECT_LT(std::fabs(in - out), 1e-9 * in) << dir;
  const Csv ts = read_csv(dir + "/timeseries.csv");
  ASSERT_FALSE(ts.rows.empty());
  const double initial = mb.at("initial").get<double>();
  for (std::size_t r = 0; r < ts.rows.size(); ++r) {
    const double lhs = initial + ts.num(r, "mass_fed_kg");
    const double rhs = ts.num(r, "mass_system_kg") + ts.num(r, "mass_sinks_kg") + ts.num(r, "mass_lost_kg") +
                       ts.num(r, "fines_mass_kg");
    EXPECT_LE(std::fabs(lhs - rhs), 3e-9 * std::max(in, 1e-12)) << dir << " row " << r;
  }
}

TEST(Study, QuickProfileRunsThePipelineToTheReport) {
  TempDir dir;
  const std::string out = dir.file("study");
  const std::vector<std::string> args{"study", kStudy, "--profile", "quick", "--out", out, "--quiet"};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  const auto manifest = read_json(out + "/study.json");
  ASSERT_EQ(manifest.at("profile"), "quick");
  // the probe bed's rate as the study started, for a later `rubble check` (a measured speed:
  // positive and finite)
  const double probe = manifest.value("probe_rate_ps_per_s", 0.0);
  EXPECT_TRUE(std::isfinite(probe) && probe > 0) << probe;
  std::vector<double> d50, d80;
  std::size_t runs = 0;
  for (const auto& run : manifest.at("runs")) {
    ++runs;
    EXPECT_EQ(run.at("status"), "done") << run.at("id");
    const std::string rd = out + "/" + run.at("dir").get<std::string>();
    expect_balance_with_fines(rd);
    if (run.at("variant") == "reference") {
      const auto s = read_json(rd + "/summary.json");
      d50.push_back(1e3 * s.at("product").at("d50_m").get<double>());
      d80.push_back(1e3 * s.at("product").at("d80_m").get<double>());
    }
  }
  // the quick profile: 2 jaw batches, reference and single-sided twice, 4 single variants
  EXPECT_EQ(runs, 10u);
  ASSERT_EQ(d50.size(), 2u);
  for (const char* f : {"report.md", "report.html", "figures.csv", "summary.csv", "table7.csv", "mass.csv",
                        "psd_1.png", "psd_2.png", "mass.png", "relative_mass.png", "tornado.png", "power.png"})
    EXPECT_TRUE(fs::exists(out + "/report/" + f)) << f;
  // Table 7: the paper's rows as given, rubble's mean and sample sd of the reference runs
  const Csv t7 = read_csv(out + "/report/table7.csv");
  ASSERT_EQ(t7.header, (std::vector<std::string>{"source", "d50_mm", "d80_mm", "degree50", "degree80"}));
  ASSERT_EQ(t7.rows.size(), 4u);
  EXPECT_EQ(t7.str(0, "source"), "plant");
  EXPECT_EQ(t7.num(0, "d50_mm"), 7.1);
  EXPECT_EQ(t7.num(0, "degree80"), 8.61);
  EXPECT_EQ(t7.str(1, "source"), "edem");
  EXPECT_EQ(t7.num(1, "d80_mm"), 20.5);
  EXPECT_EQ(t7.str(2, "source"), "rubble");
  EXPECT_EQ(t7.str(3, "source"), "rubble_sd");
  const double mean50 = 0.5 * (d50[0] + d50[1]), sd50 = std::fabs(d50[0] - d50[1]) / std::sqrt(2.0);
  EXPECT_NEAR(t7.num(2, "d50_mm"), mean50, 1e-9 * mean50);
  EXPECT_NEAR(t7.num(2, "d80_mm"), 0.5 * (d80[0] + d80[1]), 1e-9 * d80[0]);
  EXPECT_NEAR(t7.num(3, "d50_mm"), sd50, 1e-9 * mean50);
  // the HTML stands alone
  const std::string html = read_bytes(out + "/report/report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
}

/// A small study of the settling box: two variants, checkpoints every 0.02 s.
std::string small_study(const TempDir& dir, const std::string& end) {
  return dir.write("small.yaml", fmt::format(R"(name: small
cores: 2
scenarios:
  box: {{file: {}/examples/settling-box.yaml,
         set: ["time.end={}", "output.plots=false", "output.vtk=false", "output.every=0.02 s",
               "output.checkpoint_every=0.02 s"]}}
variants:
  - {{name: a, scenario: box}}
  - {{name: b, scenario: box, set: ["feed.0.rate=30 t/h"]}}
)",
                                             kSource, end));
}

/// The number printed after `prefix` in `text` (NaN if it is not there).
double number_after(const std::string& text, const std::string& prefix) {
  const auto at = text.find(prefix);
  if (at == std::string::npos) return NAN;
  return std::stod(text.substr(at + prefix.size()));
}

// `rubble check` on a study takes the particle-steps of an earlier run of the same study and
// profile from the results folder beside it (wall_time_s x particle_steps_per_s of each run in
// figures.csv), and counts from the feed the runs it does not have. The printed figures have 3
// significant digits, so each is within 0.5 % of the value it stands for: the sum is checked to 1 %.
TEST(Study, CheckEstimatesFromTheEarlierRunsParticleSteps) {
  TempDir dir;
  const std::string study = small_study(dir, "0.1 s");
  fs::create_directories(dir.file("results"));
  // run a/r1 took 10 h at 2e6 particle-steps/s, where the probe bed ran at 1e7
  auto record = [&](const std::string& profile) {
    dir.write("results/study.json",
              fmt::format(R"({{"name": "small", "profile": "{}", "probe_rate_ps_per_s": 1e7}})", profile));
    dir.write("results/figures.csv", "run,variant,replicate,figure,value\n"
                                     "a/r1,a,1,d50_mm,1.5\n"
                                     "a/r1,a,1,wall_time_s,36000\n"
                                     "a/r1,a,1,particle_steps_per_s,2e6\n");
  };
  // the particle-steps check counts from the feed of a variant (the line of its run): NaN if absent
  auto feed_count = [](const std::string& out, const std::string& variant) {
    const auto at = out.find("  " + variant + ": box");
    return at == std::string::npos ? NAN : number_after(out.substr(at), "about ");
  };
  record("full");
  const std::vector<std::string> args{"check", study};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  EXPECT_NE(r.output.find("7.2e+10 in the earlier run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 of the 2 runs"), std::string::npos) << r.output;
  // variant b is counted from its feed, as without the results folder
  const double feed_b = feed_count(r.output, "b");
  ASSERT_GT(feed_b, 0) << r.output;
  const double total = number_after(r.output, "expected cost: about ");
  EXPECT_NEAR(total, 7.2e10 + feed_b, 0.01 * (7.2e10 + feed_b)) << r.output;
  EXPECT_NE(r.output.find("at 2e+06 particle-steps/s per core"), std::string::npos) << r.output;
  // the earlier core time scaled by the probe rates: 10 h x 1e7 / (this machine's probe rate);
  // printed to 2 significant digits (5 % at most), the rate to 3
  const double here = number_after(r.output, "core-hours at ");
  ASSERT_GT(here, 0) << r.output;
  const double hours = (36000 * 1e7 / here + feed_b / here) / 3600;
  EXPECT_NEAR(number_after(r.output, "from the earlier run's core time: about "), hours, 0.06 * hours) << r.output;

  // another profile's results are not this one's
  record("quick");
  const Result q = run(dir, args);
  ASSERT_EQ(q.code, 0) << describe(args, q);
  EXPECT_EQ(q.output.find("earlier run"), std::string::npos) << q.output;
  EXPECT_EQ(q.output.find("from the earlier run's core time"), std::string::npos) << q.output;
  const double feed_a = feed_count(q.output, "a");
  ASSERT_GT(feed_a, 0) << q.output;
  EXPECT_NEAR(number_after(q.output, "expected cost: about "), feed_a + feed_b, 0.01 * (feed_a + feed_b)) << q.output;
}

// `rubble check` on a breakage scenario as it is reports the runs of a study beside it that ran
// the same file with no overrides, from that study's committed results: here 2 of its 3 runs
// (the third has an override), 1e8 and 3e8 particle-steps, so 2e8 a run on average; their wall
// times 100 s and 200 s at a probe rate of 1e7 there give (150 s x 1e7 / rate here). Printed
// to 3 significant digits: within 1 %.
TEST(Study, CheckOfABreakageScenarioReportsTheStudyRunsOfIt) {
  TempDir dir;
  const std::string scenario = dir.write("box.yaml", fmt::format(R"(name: box
materials: {{include: {}/materials/kghm-copper-ore.yaml}}
contact: {{model: hertz_mindlin, rolling: cdt_edem}}
domain: {{min: [-0.05, -0.05, -0.05], max: [0.25, 0.25, 0.6]}}
time: {{step: 1e-5 s, end: 0.1 s}}
geometry:
  - {{name: box, type: box, material: cast_steel, min: [0, 0, 0], max: [0.2, 0.2, 0.55], open: [top]}}
feed:
  - name: ore
    region: {{type: box, min: [0.01, 0.01, 0.30], max: [0.19, 0.19, 0.50]}}
    rate: 40 t/h
    velocity: [0, 0, -1 m/s]
    lithology: {{dolomite: 1}}
    size_classes: [{{range: [8 mm, 11.3 mm], fraction: 1}}]
breakage:
  model: tavares
  min_fragment: 5 mm
  materials: {{dolomite: {{preset: dolomite}}}}
output: {{every: 0.05 s, checkpoint_every: 0, vtk: false, plots: false}}
)",
                                                                 kSource));
  dir.write("s.yaml", R"(name: s
scenarios:
  box: {file: box.yaml}
variants:
  - {name: a, scenario: box, replicates: 2}
  - {name: b, scenario: box, set: ["feed.0.rate=30 t/h"]}
)");
  fs::create_directories(dir.file("results"));
  dir.write("results/study.json", R"({"name": "s", "profile": "full", "probe_rate_ps_per_s": 1e7})");
  dir.write("results/figures.csv", "run,variant,replicate,figure,value\n"
                                   "a/r1,a,1,wall_time_s,100\n"
                                   "a/r1,a,1,particle_steps_per_s,1e6\n"
                                   "a/r2,a,2,wall_time_s,200\n"
                                   "a/r2,a,2,particle_steps_per_s,1.5e6\n"
                                   "b/r1,b,1,wall_time_s,1000\n"
                                   "b/r1,b,1,particle_steps_per_s,1e6\n");
  const std::vector<std::string> args{"check", scenario};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  EXPECT_NE(r.output.find("earlier runs of this file as it is: 2 in study 's'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2e+08 particle-steps a run"), std::string::npos) << r.output;
  const double here = number_after(r.output, "s at ");
  ASSERT_GT(here, 0) << r.output;
  const double scaled = number_after(r.output, "scaled by the probe rates (1e+07 there): ");
  EXPECT_NEAR(scaled, 150 * 1e7 / here, 0.01 * 150 * 1e7 / here) << r.output;
  // with an override the scenario is not the one those runs ran
  const std::vector<std::string> over{"check", scenario, "--set", "feed.0.rate=30 t/h"};
  const Result o = run(dir, over);
  ASSERT_EQ(o.code, 0) << describe(over, o);
  EXPECT_EQ(o.output.find("earlier runs of this file"), std::string::npos) << o.output;
}

TEST(Study, ResumesAfterAStopAndEndsAsIfNeverStopped) {
  TempDir dir;
  // 0.4 s of the box: above a second of wall time on a fast core, so that the stop sent
  // after the first checkpoint (0.02 s) lands mid-run. At 0.16 s (0.16 s of wall time on a
  // fast machine) both runs could end before the signal arrived, and the test failed there.
  const std::string study = small_study(dir, "0.4 s");
  const std::string out = dir.file("s");
  // reference: the run of variant a straight through, as the study would start it
  const std::vector<std::string> ref{"run", kSource + "/examples/settling-box.yaml", "--out", dir.file("ref"),
                                     "--seed", "1", "--threads", "1", "--quiet",
                                     "--set", "time.end=0.4 s", "--set", "output.plots=false",
                                     "--set", "output.vtk=false", "--set", "output.every=0.02 s",
                                     "--set", "output.checkpoint_every=0.02 s"};
  ASSERT_EQ(run(dir, ref).code, 0);
  // the study, stopped by SIGTERM once variant a has written a checkpoint
  const pid_t pid = spawn({"study", study, "--out", out}, dir.file("study1.log"));
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out + "/runs/a-r1/checkpoint.rbk") &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out + "/runs/a-r1/checkpoint.rbk"));
  ::kill(pid, SIGTERM);
  const int code = wait_code(pid);
  const std::string log1 = read_bytes(dir.file("study1.log"));
  ASSERT_EQ(code, 130) << log1;
  const auto m1 = read_json(out + "/study.json");
  EXPECT_EQ(m1.at("runs").at(0).at("status"), "interrupted") << log1;
  // resumed: the interrupted run continues from its checkpoint and ends bit for bit as the
  // uninterrupted one (the engine's restarts are exact)
  const Result r2 = run(dir, {"study", study, "--out", out});
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_NE(read_bytes(out + "/runs/a-r1/log.txt").find("--restart"), std::string::npos)
      << "the resumed run did not start from its checkpoint";
  EXPECT_EQ(read_bytes(out + "/runs/a-r1/timeseries.csv"), read_bytes(dir.file("ref/timeseries.csv")));
  EXPECT_EQ(read_bytes(out + "/runs/a-r1/product.csv"), read_bytes(dir.file("ref/product.csv")));
  // a third time there is nothing to do: no run starts, the run folders are untouched
  const std::string before = read_bytes(out + "/runs/b-r1/run.json");
  const Result r3 = run(dir, {"study", study, "--out", out});
  ASSERT_EQ(r3.code, 0) << r3.output;
  EXPECT_NE(r3.output.find("2 runs, 2 done already"), std::string::npos) << r3.output;
  EXPECT_EQ(read_bytes(out + "/runs/b-r1/run.json"), before);
  // a changed study starts the changed run again (its folder no longer matches)
  const std::string changed = small_study(dir, "0.04 s");
  const Result r4 = run(dir, {"study", changed, "--out", out});
  ASSERT_EQ(r4.code, 0) << r4.output;
  EXPECT_NE(r4.output.find("2 runs, 0 done already"), std::string::npos) << r4.output;
  EXPECT_NEAR(read_json(out + "/runs/a-r1/summary.json").at("time_s").get<double>(), 0.04, 1e-12);
}

TEST(Study, BadStudyFilesExit2NamingFileLineAndKeyAndWriteNothing) {
  TempDir dir;
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> words; ///< the message must contain each
  };
  const std::string box = kSource + "/examples/settling-box.yaml";
  const std::vector<Case> cases = {
      {"unknown top-level key", "name: s\nscenarios: {b: {file: " + box + "}}\nvariants: [{name: a, scenario: b}]\ncore: 2\n",
       {"bad.yaml:4", "core"}},
      {"variant of an unknown scenario", "name: s\nscenarios: {b: {file: " + box + "}}\nvariants:\n  - {name: a, scenario: c}\n",
       {"bad.yaml:4", "scenario", "'c' is not one of the study's scenarios"}},
      {"override of a key that does not exist",
       "name: s\nscenarios: {b: {file: " + box + "}}\nvariants:\n  - {name: a, scenario: b, set: [\"feed.0.rat=3 t/h\"]}\n",
       {"variant 'a'", "feed.0.rat=3 t/h", "rat"}},
      {"a scenario file that is missing", "name: s\nscenarios: {b: {file: nothere.yaml}}\nvariants: [{name: a, scenario: b}]\n",
       {"bad.yaml:2", "nothere.yaml", "does not exist"}},
      {"no cores", "name: s\ncores: 0\nscenarios: {b: {file: " + box + "}}\nvariants: [{name: a, scenario: b}]\n",
       {"bad.yaml:2", "cores", "0"}},
      {"a variant twice",
       "name: s\nscenarios: {b: {file: " + box + "}}\nvariants: [{name: a, scenario: b}, {name: a, scenario: b}]\n",
       {"bad.yaml:3", "variant 'a' is given twice"}},
      {"zero replicates", "name: s\nscenarios: {b: {file: " + box + "}}\nvariants:\n  - {name: a, scenario: b, replicates: 0}\n",
       {"bad.yaml:4", "replicates", "0"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string f = dir.write("bad.yaml", c.text);
    const std::string out = dir.file("out");
    const Result r = run(dir, {"study", f, "--out", out});
    EXPECT_EQ(r.code, 2) << r.output;
    for (const auto& w : c.words) EXPECT_NE(r.output.find(w), std::string::npos) << "'" << w << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << "a refused study wrote its folder";
  }
  // a profile the file does not define
  const Result r = run(dir, {"study", kStudy, "--profile", "fast", "--out", dir.file("out")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("profile 'fast' is not defined (profiles: full, quick)"), std::string::npos) << r.output;
}

TEST(Study, PlantFeedOfTheShippedCrusherGivesTable7Within2Percent) {
  // Table 7: the plant's feed has D50 = 109.3 mm and D80 = 223.8 mm. The shipped crusher's
  // classes, each at its mean size as the paper feeds them, analysed as rubble analyses every
  // feed (sqrt(2) sieves through 1 mm, log-linear interpolation), give them within 2 %.
  const Scenario sc = load_scenario(kSource + "/studies/doroszuk-krol-2022/makrum-40-80.yaml");
  ASSERT_EQ(sc.feed.size(), 1u);
  std::vector<double> d, m;
  double fines = 0, top = 0;
  for (const auto& c : sc.feed[0].size_classes) {
    d.push_back(c.size);
    m.push_back(c.fraction);
    if (c.upper <= 0.010 + 1e-12) fines += c.fraction;
    top = std::max(top, c.upper);
  }
  EXPECT_NEAR(fines, 0.082, 1e-12); // 8.2 % in one 0-10 mm class ...
  EXPECT_EQ(sc.feed[0].size_classes.front().size, 0.005); // ... fed at 5 mm
  EXPECT_EQ(top, 0.3);              // top size 300 mm
  const auto sieves = analysis::sqrt2_sieve_series(*std::min_element(d.begin(), d.end()),
                                                   *std::max_element(d.begin(), d.end()), 1e-3);
  const auto psd = analysis::mass_psd(d, m, sieves);
  EXPECT_NEAR(analysis::passing_size(psd, 0.5), 0.1093, 0.02 * 0.1093);
  EXPECT_NEAR(analysis::passing_size(psd, 0.8), 0.2238, 0.02 * 0.2238);
}

} // namespace
} // namespace rubble::regression
