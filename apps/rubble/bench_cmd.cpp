// `rubble bench bed|drum FILE`: the reference workloads of shared/bench/README.md, same
// physics and step counts as the LIGGGHTS inputs bed.lig and drum.lig, each ending with one
// comparable line `rubble CASE N= threads= steps= wall_s= PS/s=`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <sys/resource.h>

#include "commands.hpp"
#include "rubble/core/error.hpp"
#include "rubble/geometry/stl.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/xyz_reader.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble::app {

namespace {
namespace fs = std::filesystem;

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

using Box = std::pair<Vec3, Vec3>;

/// bed case: walls x = 0, x = Lx, y = 0, y = Ly, z = 0 from the box line; the top is open.
Box add_bed_walls(Simulation& sim, const BenchOptions& o, const std::optional<Box>& file_box) {
  if (!file_box) throw InputError(fmt::format("{}: no 'box x0 x1 y0 y1 z0 z1' in the header", o.file));
  const auto [lo, hi] = *file_box;
  sim.add_plane({lo.x, 0, 0}, {1, 0, 0}, "bench");
  sim.add_plane({hi.x, 0, 0}, {-1, 0, 0}, "bench");
  sim.add_plane({0, lo.y, 0}, {0, 1, 0}, "bench");
  sim.add_plane({0, hi.y, 0}, {0, -1, 0}, "bench");
  sim.add_plane({0, 0, lo.z}, {0, 0, 1}, "bench");
  return *file_box;
}

/// The drum mesh: --mesh, else shared/bench/liggghts/drum.stl found next to the particle file
/// (shared/bench/beds/..), in the source tree's shared/ or in the shared/ beside the repo.
std::string drum_mesh_path(const BenchOptions& o) {
  if (!o.mesh.empty()) {
    if (!fs::exists(o.mesh)) throw InputError(fmt::format("drum mesh {} not found", o.mesh));
    return o.mesh;
  }
  const fs::path rel = fs::path("bench") / "liggghts" / "drum.stl";
  const std::vector<fs::path> tried = {fs::path(o.file).parent_path() / ".." / "liggghts" / "drum.stl",
                                       fs::path(RUBBLE_SOURCE_DIR) / "shared" / rel,
                                       fs::path(RUBBLE_SOURCE_DIR) / ".." / "shared" / rel};
  std::string list;
  for (const auto& p : tried) {
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
    list += "\n  " + p.lexically_normal().string();
  }
  throw InputError("drum mesh drum.stl not found; give it with --mesh PATH. Looked for:" + list);
}

/// drum case: drum.stl, a closed cylinder about y through x = z = 0, turning at 30 rpm
/// (period 2 s, right hand about +y as LIGGGHTS' `move/mesh rotate axis 0 1 0 period 2`)
/// from the first step, no ramp. Returns the mesh's bounding box.
Box add_drum(Simulation& sim, const BenchOptions& o, std::string& mesh_path) {
  mesh_path = drum_mesh_path(o);
  const TriangleMesh mesh = read_stl(mesh_path);
  MotionLaw spin;
  spin.kind = MotionKind::Rotation;
  spin.axis = {0, 1, 0};
  spin.point = {0, 0, 0};
  spin.rate = 2 * M_PI / 2.0; // 30 rpm
  spin.ramp = 0;
  sim.add_mesh(mesh.triangles, "bench", sim.add_part("drum", {spin}));
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& t : mesh.triangles)
    for (const Vec3& v : t) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
  return {lo, hi};
}

/// One line on the drum's state: its torque and drive power, and where the bed is (the
/// checks of a turning drum: all centres inside the mesh's radius and length, the bed lifted
/// on the rising side, -x). `mesh` is the drum's bounding box at rest.
std::string drum_state(const Simulation& sim, const Box& mesh) {
  const double radius = std::max({-mesh.first.x, mesh.second.x, -mesh.first.z, mesh.second.z});
  const Part& d = sim.parts()[1];
  const ParticleStore all = sim.gathered_particles(true); // every rank's, by id (MPI)
  const std::size_t n = all.size();
  double mass = 0, rmax = 0, ymin = 1e300, ymax = -1e300;
  Vec3 mx{};
  std::size_t outside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = all.x()[i];
    const double m = all.mass()[i];
    mass += m;
    mx += m * x;
    const double r = std::hypot(x.x, x.z);
    rmax = std::max(rmax, r);
    ymin = std::min(ymin, x.y);
    ymax = std::max(ymax, x.y);
    if (!(r < radius && x.y >= mesh.first.y && x.y <= mesh.second.y)) ++outside;
  }
  const Vec3 c = (1.0 / mass) * mx;
  const auto dg = sim.diagnostics();
  return fmt::format("# drum t={:.4f} s: torque on the drum about +y {:.5g} N m (bed m g x_c = {:.5g}), drive power "
                     "{:.4g} W, {} wall contacts, {} contacts; bed centre x={:.3f} mm z={:.3f} mm; particle centres: "
                     "r_max={:.3f} mm, y in [{:.3f}, {:.3f}] mm, {} outside the drum\n",
                     sim.time(), d.torque.y, mass * std::fabs(sim.config().gravity.z) * c.x, d.power,
                     dg.wall_contacts, dg.contacts, 1e3 * c.x, 1e3 * c.z, 1e3 * rmax, 1e3 * ymin, 1e3 * ymax,
                     outside);
}

/// --write: the final state, by id when distributed (every rank's particles, gathered), else in
/// store order; rank 0 writes it, whole or not at all.
void write_state(const Simulation& sim, const BenchOptions& o, const Box& box) {
  const auto [lo, hi] = box;
  std::string text = fmt::format("# id x y z radius (SI, metres); box {} {} {} {} {} {}; written by rubble bench {} "
                                 "after {} steps\n", lo.x, hi.x, lo.y, hi.y, lo.z, hi.z, o.kind, sim.steps());
  std::optional<ParticleStore> keep;
  const ParticleStore& ps = sim.output_particles(keep);
  for (std::size_t i = 0; i < ps.size(); ++i)
    text += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g}\n", ps.id()[i], ps.x()[i].x, ps.x()[i].y, ps.x()[i].z,
                        ps.radius()[i]);
  if (Comm::world().root()) write_file_atomic(o.write, text);
}

int warmup_steps(const BenchOptions& o) { return o.warmup >= 0 ? o.warmup : (o.kind == "drum" ? 0 : 10); }

/// Warm-up, the timed loop and the report, the same for every case. `state` (optional)
/// prints a line on the case's state, every `o.every` steps and at the end.
int timed_run(Simulation& sim, const BenchOptions& o, int threads, double rss0, const Box& box,
              const std::string& setting, const std::function<std::string(const Simulation&)>& state) {
  const int warmup = warmup_steps(o);
  sim.run(static_cast<std::size_t>(warmup));
  Comm::world().barrier(); // the ranks start the timed steps together
  const std::size_t builds0 = sim.neighbors().stats().builds, wall_builds0 = sim.neighbors().stats().wall_builds;
  const std::size_t partial0 = sim.neighbors().stats().refreshes;
  std::function<void(std::size_t)> progress;
  const bool root = Comm::world().root(); // MPI: rank 0 reports
  auto say = [root](const std::string& s) {
    if (!root) return;
    fmt::print("{}", s);
    std::fflush(stdout);
  };
  if (state && o.every > 0) progress = [&](std::size_t) { say(state(sim)); };
  sim.time_phases(true);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(static_cast<std::size_t>(o.steps), progress, static_cast<std::size_t>(std::max(o.every, 0)));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Simulation::StepTimes ph = sim.step_times();
  sim.time_phases(false);
  const auto n = static_cast<double>(sim.live_particles());
  const auto n_local = static_cast<double>(sim.owned());
  const auto dg = sim.diagnostics();
  const auto& st = sim.neighbors().stats();
  say(fmt::format("# {}: {} particles, {}rolling {}, {} untimed steps, {} grid levels, {:.2f} list pairs ({:.2f} "
                  "across chunks), {:.3f} wall "
                  "list pairs and {:.2f} contacts per particle, {} list builds, {} partial builds and {} wall-list "
                  "rebuilds in the timed steps\n",
                  o.file, sim.live_particles(), setting, o.rolling, warmup, st.levels,
                  static_cast<double>(st.pairs) / n_local, static_cast<double>(st.cross_slots) / n_local,
                  static_cast<double>(st.wall_pairs) / n_local,
                  2.0 * static_cast<double>(dg.contacts) / n + static_cast<double>(dg.wall_contacts) / n,
                  st.builds - builds0, st.refreshes - partial0, st.wall_builds - wall_builds0));
  if (state && o.every <= 0) say(state(sim));
  if (sim.distributed()) {
    const auto& cs = sim.comm_stats();
    const double s = static_cast<double>(std::max<std::size_t>(ph.steps, 1));
    say(fmt::format("# MPI: {} ranks; rank 0 owns {} particles and holds {} ghosts; since the start it sent {:.1f} kB "
                    "a step (ghost updates {:.1f} kB, ghosts at builds and migrants {:.1f} kB) and spent {:.3f} ms a "
                    "step in exchanges ({} migrants received, {} rebalances)\n",
                    Comm::world().size(), sim.owned(), cs.ghosts,
                    1e-3 * static_cast<double>(cs.update_bytes + cs.ghost_bytes + cs.migrated_bytes) / s,
                    1e-3 * static_cast<double>(cs.update_bytes) / s,
                    1e-3 * static_cast<double>(cs.ghost_bytes + cs.migrated_bytes) / s, 1e3 * cs.exchange_seconds / s,
                    cs.migrated, cs.rebalances));
  }
  // per phase: ms a step and ns a particle-step; the force loop split by evaluating pairs and
  // walls alone (5 evaluations each, springs not advanced)
  {
    const double s = static_cast<double>(std::max<std::size_t>(ph.steps, 1));
    auto cell = [&](const char* name, double t) {
      return fmt::format("{} {:.3f} ms ({:.1f} ns/PS, {:.1f} %)", name, 1e3 * t / s, 1e9 * t / (s * n_local),
                         100 * t / wall);
    };
    constexpr int kReps = 5;
    const auto [tp, tw] = sim.time_force_parts(kReps);
    say(fmt::format("# phases per step{}: {}; {}; {}; {} [pairs {:.3f} ms, walls {:.3f} ms alone]; {}; {}; {}\n",
                    sim.distributed() ? " (rank 0)" : "", cell("drift", ph.drift), cell("parts", ph.parts),
                    cell("lists", ph.lists), cell("forces+kick", ph.forces), 1e3 * tp / kReps, 1e3 * tw / kReps,
                    cell("after", ph.gather), cell("reductions+parts", ph.finish), cell("hook", ph.hook)));
  }
  say(fmt::format("# memory: {:.0f} bytes/particle in arrays ({:.0f} particles, {:.0f} lists), peak RSS {:.1f} MiB "
                  "({:.0f} bytes/particle above start-up)\n",
                  static_cast<double>(sim.bytes()) / n_local, static_cast<double>(sim.particles().bytes()) / n_local,
                  static_cast<double>(sim.neighbors().bytes()) / n_local, peak_rss_bytes() / (1 << 20),
                  (peak_rss_bytes() - rss0) / n_local));
  if (!o.write.empty()) write_state(sim, o, box);
  say(fmt::format("rubble {} N={} {}threads={} steps={} wall_s={:.3f} PS/s={:.4g}\n", o.kind, sim.live_particles(),
                  sim.distributed() ? fmt::format("ranks={} ", Comm::world().size()) : std::string(), threads, o.steps,
                  wall, n * o.steps / wall));
  return 0;
}

/// One case, made and set up: the simulation, the box of its file (or the drum's mesh), the
/// report's setting and the drum's state line.
struct BenchCase {
  std::unique_ptr<Simulation> sim;
  Box box;
  std::string setting;
  std::function<std::string(const Simulation&)> state;
};

/// `option` names the model's option in messages (--rolling or --against).
BenchCase make_case(const BenchOptions& o, const std::string& rolling, const std::string& option) {
  // both cases: d = 2 mm, rho 2500, E 1e7, nu 0.3, e 0.5, mu_s 0.5, mu_r 0.1 (cdt_*/epsd2),
  // walls of the same material; dt 1e-5 s, skin 0.4 mm, gravity 9.81 along -z
  MaterialTable mats;
  mats.add({"bench", 1e7, 0.3, 2500.0});
  mats.set_pair("bench", "bench", {0.5, 0.5, 0.1});
  SimConfig cfg;
  cfg.dt = o.dt;
  cfg.skin = 0.4e-3;
  cfg.gravity = {0, 0, -9.81};
  cfg.exact_sums = o.exact_sums;
  if (o.chunk > 0) cfg.chunk_size = o.chunk;
  if (std::string why; !parse_rolling_model(rolling, cfg.rolling, &why)) throw InputError(option + ": " + why);
  BenchCase c;
  c.sim = std::make_unique<Simulation>(std::move(mats), cfg);
  Simulation& sim = *c.sim;
  std::optional<Box> file_box;
  load_xyz(sim, o.file, "bench", &file_box);
  // under an MPI launcher (mpirun -np R, R = 1 included): the domain split over the ranks, with
  // exact sums, so that the final state is bitwise the same for every R
  if (Comm::mpi_active()) sim.distribute(Comm::world());
  if (o.kind == "drum") {
    std::string path;
    const Box mesh = add_drum(sim, o, path);
    c.box = file_box ? *file_box : mesh;
    c.setting = fmt::format("mesh {} ({} triangles) at 30 rpm, ", path, sim.walls().size());
    c.state = [mesh](const Simulation& s) { return drum_state(s, mesh); };
  } else {
    c.box = add_bed_walls(sim, o, file_box);
  }
  sim.setup();
  return c;
}

/// --against: the case with the two rolling models side by side in this process. After the
/// warm-up of both, their timed steps take turns in blocks of --block steps, A then B, then B
/// then A in the next round, so that a machine whose speed drifts (docs/benchmarks.md) slows
/// a round's two blocks alike: the cost of B over A, t_B / t_A - 1 a round, is then read from
/// the median of the rounds. Each simulation keeps its own state, so each one's results are
/// those of a run alone (--write writes A's; tested).
int paired_run(BenchCase& a, BenchCase& b, const BenchOptions& o, int threads) {
  const auto warmup = static_cast<std::size_t>(warmup_steps(o));
  a.sim->run(warmup);
  b.sim->run(warmup);
  using Clock = std::chrono::steady_clock;
  auto timed = [](Simulation& sim, std::size_t steps) {
    const auto t0 = Clock::now();
    sim.run(steps);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  std::vector<double> cost;
  double wall_a = 0, wall_b = 0;
  for (int done = 0, k = 0; done < o.steps; ++k) {
    const auto s = static_cast<std::size_t>(std::min(o.block, o.steps - done));
    double ta = 0, tb = 0;
    if (k % 2 == 0) {
      ta = timed(*a.sim, s);
      tb = timed(*b.sim, s);
    } else {
      tb = timed(*b.sim, s);
      ta = timed(*a.sim, s);
    }
    wall_a += ta;
    wall_b += tb;
    cost.push_back(tb / ta - 1);
    done += static_cast<int>(s);
  }
  std::vector<double> sorted = cost;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t r = sorted.size();
  const double median = r % 2 ? sorted[r / 2] : 0.5 * (sorted[r / 2 - 1] + sorted[r / 2]);
  fmt::print("# {}: {} particles, rolling {} (A) against {} (B), {} untimed steps each, then {} rounds of {} timed "
             "steps of each, in alternating order\n",
             o.file, a.sim->live_particles(), o.rolling, o.against, warmup, r, o.block);
  fmt::print("# paired: cost of {} over {}: {:.1f} % (median of the rounds), {:.1f} % (whole runs); rounds {:.1f} "
             "to {:.1f} %\n",
             o.against, o.rolling, 100 * median, 100 * (wall_b / wall_a - 1), 100 * sorted.front(), 100 * sorted.back());
  if (!o.write.empty()) write_state(*a.sim, o, a.box);
  for (const auto& [c, wall, name] : {std::tuple{&a, wall_a, o.rolling}, std::tuple{&b, wall_b, o.against}})
    fmt::print("rubble {} N={} threads={} steps={} wall_s={:.3f} PS/s={:.4g} rolling={}\n", o.kind,
               c->sim->live_particles(), threads, o.steps, wall,
               static_cast<double>(c->sim->live_particles()) * o.steps / wall, name);
  return 0;
}

} // namespace

int run_bench(const BenchOptions& o) {
  if (!o.against.empty()) {
    if (Comm::mpi_active()) throw InputError("--against: the paired run is for one process (it was started under MPI)");
    if (o.every > 0) throw InputError("--against: --every is for one model's run; leave it out");
  }
  const int threads = set_threads(o.threads);
  const double rss0 = peak_rss_bytes();
  BenchCase a = make_case(o, o.rolling, "--rolling");
  if (!o.against.empty()) {
    BenchCase b = make_case(o, o.against, "--against");
    return paired_run(a, b, o, threads);
  }
  return timed_run(*a.sim, o, threads, rss0, a.box, a.setting, a.state);
}

} // namespace rubble::app
