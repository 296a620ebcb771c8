// `rubble check FILE`: everything a run (a study, a calibration) would refuse at set-up is
// refused here with the same message and exit 2, and what a user decides before a long run is
// printed: particle counts per material and size, the Rayleigh and impact checks, the machine's
// parts, the expected cost. Nothing is written.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "commands.hpp"
#include "rubble/core/error.hpp"
#include "rubble/io/csv.hpp"
#include "rubble/core/random.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/io/xyz_reader.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/study/calibrate.hpp"
#include "rubble/study/machine.hpp"
#include "rubble/study/scenario_run.hpp"
#include "rubble/study/study.hpp"

namespace rubble::app {

namespace fs = std::filesystem;

/// This machine's speed now, in particle-steps per second on one thread: a short calibration
/// run (the fastest of five windows of about 0.1 s) of a probe bed of 16^3 spheres of 10 mm of the scenario's first material,
/// with its contact and rolling model, pressed 1 um into each other on a cubic lattice in a box
/// open at the top (six contacts each, as in a settled bed) and given random velocities of 1 cm/s. It
/// measures what a fixed rate cannot: this CPU, and whatever else is running on it now. A
/// flowing or crushing charge rebuilds its lists more often and costs more per particle-step
/// (docs/benchmarks.md gives measured rates of both kinds).
double measured_rate(const Scenario& sc) {
  const int threads = set_threads(0);
  set_threads(1);
  SimConfig cfg;
  cfg.rolling = sc.rolling;
  cfg.limit_damping = sc.limit_damping;
  cfg.exact_sums = sc.exact_sums; // 20-30 % slower: the estimate must know
  const Material& m = sc.materials[0];
  const double r = 5e-3;
  cfg.dt = 0.2 * rayleigh_time(r, m);
  Simulation sim(sc.materials, cfg);
  const int k = 16;
  const double a = 2 * r * (1 - 1e-4);
  // a floor and four side walls, so that the pressed lattice cannot spread and keeps its contacts
  const double side = k * a;
  sim.add_plane({0, 0, 0}, {0, 0, 1}, m.name);
  sim.add_plane({0, 0, 0}, {1, 0, 0}, m.name);
  sim.add_plane({side, 0, 0}, {-1, 0, 0}, m.name);
  sim.add_plane({0, 0, 0}, {0, 1, 0}, m.name);
  sim.add_plane({0, side, 0}, {0, -1, 0}, m.name);
  const CounterRng rng(2027, 0);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) {
        double u[4];
        rng.uniform4(static_cast<std::uint64_t>((i * k + j) * k + l), u);
        ParticleInit q;
        q.position = {r + i * a, r + j * a, r + l * a};
        q.velocity = {0.02 * (u[0] - 0.5), 0.02 * (u[1] - 0.5), 0.02 * (u[2] - 0.5)};
        q.radius = r;
        q.material = 0;
        q.density = m.density;
        sim.add_particle(q);
      }
  sim.run(20);
  // five windows of about 0.1 s, and the fastest of them: on a shared machine (a VM's
  // neighbours) a single half-second window once read 5.2e6 where the same probe gave 8.4e6 a
  // minute later; a process that keeps the core busy throughout still shows in every window
  double best = 0;
  for (int w = 0; w < 5; ++w) {
    std::size_t steps = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double wall = 0;
    while (wall < 0.1 || steps < 20) {
      sim.run(10);
      steps += 10;
      wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    best = std::max(best, static_cast<double>(sim.particles().size()) * static_cast<double>(steps) / wall);
  }
  set_threads(threads);
  return best;
}

namespace {

/// fmt::print unless quiet.
struct Say {
  bool quiet;
  template <typename... A>
  void operator()(fmt::format_string<A...> f, A&&... a) const {
    if (!quiet) fmt::print(f, std::forward<A>(a)...);
  }
};

/// Particle-steps a run of `sc` is expected to cost; prints its report unless `quiet`.
double report_scenario(const Scenario& sc, bool quiet) {
  const Say say{quiet};
  say("  materials: {}; geometry: {} entries; feeds: {}; sinks: {}\n", sc.materials.size(), sc.geometry.size(),
      sc.feed.size(), sc.sinks.size());
  std::size_t initial = 0;
  double min_tr = 0;
  std::string min_what;
  auto rayleigh_line = [&](const std::string& mat, double d, const std::string& where) {
    const double tr = rayleigh_time(0.5 * d, sc.materials[sc.materials.id(mat)]);
    say("  Rayleigh time of {} at d = {:.4g} mm ({}): {:.4g} s\n", mat, 1e3 * d, where, tr);
    if (min_tr == 0 || tr < min_tr) {
      min_tr = tr;
      min_what = mat;
    }
  };
  for (const auto& p : sc.particles) {
    const XyzFile f = read_xyz(p.file);
    initial += f.particles.size();
    std::map<std::string, std::pair<std::size_t, double>> per; // material -> count, smallest d
    for (const auto& q : f.particles) {
      const std::string mat = q.material.empty() ? p.material : q.material;
      auto& e = per[mat];
      ++e.first;
      e.second = e.second == 0 ? 2 * q.radius : std::min(e.second, 2 * q.radius);
    }
    for (const auto& [mat, e] : per) {
      say("  particles '{}': {} of {}, smallest d = {:.4g} mm\n", p.file, e.first, mat, 1e3 * e.second);
      // an unknown material is left to the set-up below, which names the file and line
      if (e.second > 0 && !mat.empty() && sc.materials.find(mat)) rayleigh_line(mat, e.second, p.file);
    }
  }
  double fed_particles = 0;
  for (const auto& f : sc.feed) {
    const double duration = std::min(f.stop, sc.end) - f.start;
    double mass = f.rate > 0 ? f.rate * std::max(0.0, duration) : f.total_mass;
    if (f.total_mass > 0) mass = std::min(mass, f.total_mass);
    double n = 0, fines = 0;
    say("  feed '{}': {:.4g} kg in {:.3g} s\n", f.name, mass, duration);
    for (const auto& c : f.size_classes)
      for (const auto& [mat, frac] : f.lithology) {
        const double m = mass * c.fraction * frac;
        if (fed_as_fines(sc, c, mat)) { // straight to the fines ledger: no particles
          fines += m;
          say("    {:<10} {:>7.4g} mm: {:9.4g} kg as fines (below the resolved size)\n", mat, 1e3 * c.size, m);
          continue;
        }
        const double m1 = sc.materials[sc.materials.id(mat)].density * std::numbers::pi / 6 * c.size * c.size * c.size;
        n += m / m1;
        say("    {:<10} {:>7.4g} mm: {:9.4g} kg, about {:.0f} particles\n", mat, 1e3 * c.size, m, m / m1);
      }
    for (const auto& [mat, frac] : f.lithology) {
      double dmin = 0;
      for (const auto& c : f.size_classes)
        if (!fed_as_fines(sc, c, mat) && (dmin == 0 || c.size < dmin)) dmin = c.size;
      if (dmin > 0) rayleigh_line(mat, dmin, fmt::format("feed '{}'", f.name));
    }
    say("    in all about {:.0f} particles", n);
    if (fines > 0) say("; {:.4g} kg below the resolved size go to the fines ledger", fines);
    say("\n");
    fed_particles += n;
  }
  const double steps = std::round(sc.end / sc.dt);
  say("  initial particles: {}; time step {:.4g} s", initial, sc.dt);
  if (min_tr > 0) say(" = {:.1f} % of the smallest Rayleigh time ({})", 100 * sc.dt / min_tr, min_what);
  say("\n  {:.0f} steps to t = {} s\n", steps, sc.end);
  // cost: particle count grows from the initial to initial + fed; take the mean
  return steps * (static_cast<double>(initial) + 0.5 * fed_particles);
}

/// Builds and sets up what a run builds before its first step (meshes and generators placed,
/// particle files, feeders, parts and hinges, breakage and its step checks, measurements, the
/// checkpoint given with --restart); throws what the run would throw. Prints the parts.
void probe_setup(const Scenario& sc, const std::string& restart, bool quiet) {
  RunOptions ro;
  ro.out_dir = (fs::temp_directory_path() / "rubble-check-unused").string();
  ro.quiet = true;
  ro.restart = restart;
  // under mpirun, the set-up the distributed run makes: the decomposition over the ranks, and a
  // checkpoint read and split as a restart on this rank count would
  ro.distributed = Comm::mpi_active();
  ScenarioRun probe(sc, ro);
  probe.check_setup();
  if (quiet) return;
  const Simulation& sim = probe.simulation();
  const auto& parts = sim.parts();
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const Part& p = parts[k];
    const double v = part_max_speed(sim, k);
    if (p.hinged) {
      fmt::print("  part '{}': hinged, {:.4g} kg, {:.4g} kg m^2 about its pin, on '{}'; up to {:.3g} m/s with its carrier\n",
                 p.name, p.hinge.mass, p.pin_inertia, parts[p.hinge.carrier].name, v);
    } else if (!p.motion.empty()) {
      fmt::print("  part '{}': prescribed motion, points up to {:.3g} m/s\n", p.name, v);
    } else {
      fmt::print("  part '{}': fixed\n", p.name);
    }
  }
  if (parts.size() > 1) fmt::print("  fastest machine point: {:.3g} m/s\n", max_wall_speed(sim));
  fmt::print("  neighbour skin: {:.3g} mm{}\n", 1e3 * sim.config().skin,
             sc.skin > 0 ? "" : fmt::format(" (default: particles up to {:.3g} m/s, smallest sizes)", probe.fastest_speed()));
  for (const auto& c : probe.impact_checks())
    fmt::print("  impact check: a {} fragment of d = {:.4g} mm at {:.3g} m/s is in contact {:.3g} s = {:.1f} steps "
               "(at least 8, 20 recommended)\n",
               c.material, 1e3 * c.d, c.v, c.contact_time, c.steps);
}

enum class FileKind { Scenario, Study, Calibration };

/// A study has `scenarios` and `variants`; a calibration `parameters` and `targets`; anything
/// else (an unreadable file too) is read as a scenario, whose reader names the problem.
FileKind file_kind(const std::string& file) {
  try {
    const YAML::Node n = YAML::LoadFile(file);
    if (!n.IsMap()) return FileKind::Scenario;
    if (n["parameters"] && n["targets"]) return FileKind::Calibration;
    if (n["scenarios"] && n["variants"]) return FileKind::Study;
  } catch (const std::exception&) {
  }
  return FileKind::Scenario;
}

/// What an earlier run of the same study and profile cost, per run: its particle-steps
/// (wall_time_s x particle_steps_per_s, which summary.json gives) and wall time, from the
/// results folder that is committed with a study (`results/` beside the study file: study.json
/// names the study and profile, figures.csv has every figure of every done run). Only the
/// runs of that folder; empty when there is none, or it belongs to another study or profile.
struct EarlierRun {
  double particle_steps = 0, wall_s = 0;
};
struct EarlierResults {
  std::map<std::string, EarlierRun> runs; ///< by run id (variant/r<k>)
  fs::path folder;                        ///< where they were read from
  double probe_rate = 0; ///< the probe bed's rate where they ran, as the study started (0: not recorded)
  /// `wall_s` of core time there as seconds on this machine, whose probe bed runs at `rate_here`
  [[nodiscard]] double seconds_here(double wall_s, double rate_here) const { return wall_s * probe_rate / rate_here; }
};
EarlierResults earlier_results(const std::string& study_file, const study::StudySpec& spec) {
  EarlierResults out;
  out.folder = fs::path(study_file).parent_path() / "results";
  std::ifstream js(out.folder / "study.json");
  if (!js) return out;
  try {
    const nlohmann::json j = nlohmann::json::parse(js);
    if (j.value("name", "") != spec.name || j.value("profile", "") != spec.profile) return out;
    out.probe_rate = j.value("probe_rate_ps_per_s", 0.0);
  } catch (const std::exception&) {
    return out; // not a study's record: the estimate goes without it
  }
  std::ifstream csv(out.folder / "figures.csv");
  std::map<std::string, double> wall, rate;
  std::string line;
  std::getline(csv, line); // run,variant,replicate,figure,value
  while (std::getline(csv, line)) {
    const std::vector<std::string> col = csv_fields(line);
    if (col.size() != 5) continue;
    try {
      if (col[3] == "wall_time_s") wall[col[0]] = std::stod(col[4]);
      if (col[3] == "particle_steps_per_s") rate[col[0]] = std::stod(col[4]);
    } catch (const std::exception&) {
    }
  }
  for (const auto& [id, w] : wall)
    if (rate.contains(id) && w > 0 && rate[id] > 0) out.runs[id] = {w * rate[id], w};
  return out;
}

/// A scenario checked as it is (no --set): the runs of the studies beside it that ran the same
/// file with no overrides (seeds aside), from those studies' committed results. Prints their
/// mean particle-steps a run and, where the study recorded its probe rate, their mean core time
/// scaled to this machine; prints nothing when there are none.
void report_earlier_runs_of(const std::string& file, double feed_count, double rate) {
  std::error_code ec;
  const fs::path dir = fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  std::vector<fs::path> files; // in name order, so that the report does not depend on the file system's
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& p : files) {
    if (file_kind(p.string()) != FileKind::Study) continue;
    study::StudySpec spec;
    try {
      spec = study::load_study(p.string());
    } catch (const std::exception&) {
      continue; // a broken study is its own check's business
    }
    const EarlierResults earlier = earlier_results(p.string(), spec);
    double ps = 0, wall = 0;
    std::size_t n = 0;
    for (const auto& r : study::plan_runs(spec)) {
      const auto e = earlier.runs.find(r.id);
      if (!r.set.empty() || e == earlier.runs.end() || !fs::equivalent(r.scenario_file, file, ec)) continue;
      ps += e->second.particle_steps;
      wall += e->second.wall_s;
      ++n;
    }
    if (n == 0) continue;
    ps /= static_cast<double>(n);
    wall /= static_cast<double>(n);
    fmt::print("  earlier runs of this file as it is: {} in study '{}' ({}), {:.3g} particle-steps a run ({:.2f} times the "
               "count from the feed), {:.3g} s at this machine's probe rate{}\n",
               n, spec.name, fs::proximate(earlier.folder).string(), ps, ps / feed_count, ps / rate,
               earlier.probe_rate > 0 ? fmt::format("; their core time scaled by the probe rates ({:.3g} there): {:.3g} s",
                                                    earlier.probe_rate, earlier.seconds_here(wall, rate))
                                      : std::string());
  }
}

int check_study(const std::string& file, const std::string& profile) {
  const study::StudySpec spec = study::load_study(file, profile);
  const auto runs = study::plan_runs(spec);
  fmt::print("{}: study '{}' ({} profile) is valid: {} variants, {} runs on {} cores\n", file, spec.name, spec.profile,
             spec.variants.size(), runs.size(), spec.cores);
  // breakage adds fragments that the feed's count does not know: where the committed results
  // have the run, its particle-steps are the estimate (they depend on the study, not on the
  // machine); the probe bed's rate then turns them into this machine's time
  const EarlierResults earlier = earlier_results(file, spec);
  double total = 0, rate = 0, before = 0, earlier_wall = 0, earlier_ps = 0;
  std::size_t from_earlier = 0;
  for (const auto& r : runs) {
    Scenario sc = load_scenario(r.scenario_file, r.set);
    sc.seed = r.seed;
    if (rate == 0) rate = measured_rate(sc);
    const double ps = report_scenario(sc, true);
    const auto e = earlier.runs.find(r.id);
    before += ps;
    if (e != earlier.runs.end()) {
      total += e->second.particle_steps;
      earlier_ps += e->second.particle_steps;
      earlier_wall += e->second.wall_s;
      ++from_earlier;
    } else {
      total += ps;
    }
    if (r.replicate == 1) {
      probe_setup(sc, {}, true);
      std::string cost = fmt::format("about {:.3g} particle-steps a run{}", ps,
                                     sc.breakage.enabled ? " before breakage adds fragments" : "");
      if (e != earlier.runs.end())
        cost += fmt::format(", {:.3g} in the earlier run ({:.2f} times)", e->second.particle_steps,
                            e->second.particle_steps / ps);
      fmt::print("  {}: {} ({}), t = {} s, {}; set up and checked\n", r.variant, r.scenario,
                 fs::proximate(r.scenario_file).string(), sc.end, cost);
    }
  }
  if (from_earlier > 0) {
    fmt::print("  earlier run ({}): {} of the {} runs, {:.3g} particle-steps against {:.3g} counted from the feed; "
               "they took {:.2g} core-hours where they ran, at {:.3g} particle-steps/s per core\n",
               fs::proximate(earlier.folder).string(), from_earlier, runs.size(), total, before, earlier_wall / 3600,
               earlier_ps / earlier_wall);
  }
  fmt::print("  expected cost: about {:.3g} particle-steps, {:.2g} core-hours at {:.3g} particle-steps/s per core (measured "
             "now on a probe bed{})\n",
             total, total / rate / 3600, rate,
             from_earlier == runs.size() ? "; particle-steps of the earlier run"
             : from_earlier > 0          ? "; particle-steps of the earlier run where it has the run, else from the feed"
                                         : "");
  // a crushing charge costs more per particle-step than the probe bed (list builds, walls,
  // breakage), and runs side by side share the memory: the earlier run's own core time, scaled
  // by how fast the probe bed ran there and runs here, carries all of that
  if (from_earlier > 0 && earlier.probe_rate > 0) {
    const double hours = (earlier.seconds_here(earlier_wall, rate) + (total - earlier_ps) / rate) / 3600;
    fmt::print("  from the earlier run's core time: about {:.2g} core-hours, {:.2g} h on {} cores (the probe bed ran at "
               "{:.3g} particle-steps/s there, {:.3g} here)\n",
               hours, hours / spec.cores, spec.cores, earlier.probe_rate, rate);
  }
  return 0;
}

int check_calibration(const std::string& file, const std::string& profile) {
  const study::CalibrationSpec spec = study::load_calibration(file, profile);
  fmt::print("{}: calibration '{}' ({} profile) is valid: {} parameter(s), {} target(s), method {}, budget {}, {} "
             "replicate(s)\n",
             file, spec.name, spec.profile, spec.parameters.size(), spec.targets.size(), spec.method, spec.budget,
             spec.replicates);
  std::vector<double> start;
  for (const auto& p : spec.parameters) start.push_back(p.start);
  double per_eval = 0, per_presearch = 0, rate = 0;
  for (std::size_t k = 0; k < spec.stands.size(); ++k) {
    const auto& st = spec.stands[k];
    const Scenario sc = load_scenario(st.file, study::overrides_at(spec, k, start));
    probe_setup(sc, {}, true);
    if (rate == 0) rate = measured_rate(sc);
    const int runs = st.replicates > 0 ? st.replicates : spec.replicates;
    const double ps = report_scenario(sc, true);
    per_eval += runs * ps;
    const auto& pst = spec.presearch_stands;
    if (pst.empty() || std::find(pst.begin(), pst.end(), k) != pst.end()) per_presearch += runs * ps;
    fmt::print("  stand '{}' ({}): {} run(s) an evaluation, about {:.3g} particle-steps each; set up and checked at "
               "the start values\n",
               st.name, fs::proximate(st.file).string(), runs, ps);
  }
  const double evals = spec.method == "grid" ? std::pow(spec.grid, static_cast<double>(spec.parameters.size()))
                                             : spec.budget + (spec.scan ? 8.0 * static_cast<double>(spec.parameters.size()) : 0.0);
  // the presearch grid, on its own stands (every parameter that one of them sets varies)
  double pre = 0;
  if (spec.method != "grid" && spec.presearch >= 2) {
    const study::CalibrationSpec sub = study::presearch_spec(spec);
    pre = 1;
    for (const auto& p : sub.parameters)
      if (!p.stands.empty()) pre *= spec.presearch;
  }
  const double total = evals * per_eval + pre * per_presearch;
  fmt::print("  expected cost: about {:.0f} evaluations at most (with the scans){}, {:.3g} particle-steps, {:.2g} h on {} "
             "cores at {:.3g} particle-steps/s per core (measured now on a probe bed)\n",
             evals, pre > 0 ? fmt::format(" and {:.0f} presearch points", pre) : std::string(), total,
             total / rate / 3600 / spec.cores, spec.cores, rate);
  return 0;
}

} // namespace

int check_file(const std::string& file, const std::vector<std::string>& sets, const std::string& restart,
               const std::string& profile) {
  const FileKind kind = file_kind(file);
  if (kind != FileKind::Scenario) {
    if (!sets.empty()) throw InputError(fmt::format("--set '{}': overrides apply to a scenario; {} is a {} file", sets[0], file,
                                                    kind == FileKind::Study ? "study" : "calibration"));
    if (!restart.empty()) throw InputError(fmt::format("--restart applies to a scenario; {} is not one", file));
    return kind == FileKind::Study ? check_study(file, profile) : check_calibration(file, profile);
  }
  if (profile != "full") throw InputError(fmt::format("--profile '{}': profiles belong to study and calibration files; {} is a scenario", profile, file));
  const Scenario sc = load_scenario(file, sets);
  fmt::print("{}: scenario '{}' is valid\n", file, sc.name);
  const double ps = report_scenario(sc, false);
  probe_setup(sc, restart, false);
  // under mpirun every rank measures at once (as the ranks of the run will share the machine);
  // the slowest sets the pace
  Comm& world = Comm::world();
  Scenario measured = sc;
  measured.exact_sums = sc.exact_sums || Comm::mpi_active();
  const double rate = world.min(measured_rate(measured));
  fmt::print("  expected cost: about {:.3g} particle-steps, {:.0f} s at {:.3g} particle-steps/s per core (measured now "
             "on a probe bed{})\n",
             ps, ps / rate, rate, sc.breakage.enabled ? "; breakage adds fragments and costs more" : "");
  if (sc.breakage.enabled && sets.empty() && restart.empty()) report_earlier_runs_of(file, ps, rate);
  if (world.size() > 1)
    fmt::print("  on {} ranks: about {:.0f} s at that rate per rank (measured with exact sums, which a distributed run has)\n",
               world.size(), ps / (rate * world.size()));
  fmt::print("  set-up: everything a run builds before its first step was built and checked\n");
  return 0;
}

} // namespace rubble::app
