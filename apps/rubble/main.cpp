// rubble: discrete element method for rock breakage and crushing machines.
#include <cstdio>
#include <malloc.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "rubble/core/error.hpp"
#include "rubble/core/threads.hpp"
#include "rubble/materials/material.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble::app {
int set_threads(int n) {
  threads::set_team_size(n);
  return static_cast<int>(threads::team_size());
}
} // namespace rubble::app

namespace {
/// Validators that say, in rubble's words, what a bad command-line value is and what is accepted.
CLI::Validator integer_at_least(long long min) {
  return CLI::Validator(
      [min](std::string& v) -> std::string {
        char* end = nullptr;
        const long long x = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0') return fmt::format("'{}' is not a whole number (expected an integer >= {})", v, min);
        if (x < min) return fmt::format("{} is too small (expected an integer >= {})", v, min);
        return {};
      },
      fmt::format("integer >= {}", min));
}
CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        char* end = nullptr;
        const long long x = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || x < lo || x > hi)
          return fmt::format("'{}' is not accepted (expected an integer from {} to {})", v, lo, hi);
        return {};
      },
      fmt::format("integer {}..{}", lo, hi));
}
CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
          return fmt::format("'{}' is not accepted (expected a number > 0)", v);
        return {};
      },
      "number > 0");
}

int list_materials() {
  const auto t = rubble::paper_material_library();
  fmt::print("{:<12} {:>10} {:>6} {:>8} {:>14}\n", "material", "E [Pa]", "nu", "rho", "T_R(r=1mm) [s]");
  for (const auto& m : t.materials())
    fmt::print("{:<12} {:>10.3g} {:>6.3f} {:>8.0f} {:>14.3e}\n", m.name, m.youngs_modulus, m.poisson_ratio,
               m.density, rubble::rayleigh_time(1e-3, m));
  fmt::print("\npair coefficients (e, mu_s, mu_r):\n");
  for (std::size_t a = 0; a < t.size(); ++a)
    for (std::size_t b = a; b < t.size(); ++b) {
      const auto ia = static_cast<rubble::MaterialId>(a), ib = static_cast<rubble::MaterialId>(b);
      if (!t.has_pair(ia, ib)) continue;
      const auto& c = t.pair(ia, ib);
      fmt::print("  {:<11} - {:<11} e={:<6} mu_s={:<6} mu_r={}\n", t[ia].name, t[ib].name, c.restitution,
                 c.sliding_friction, c.rolling_friction);
    }
  return 0;
}

/// Large arrays on transparent huge pages. glibc asks the kernel for them (madvise) only when
/// its tunable says so, and reads tunables at start-up alone: so the program starts itself once
/// more with `glibc.malloc.hugetlb=1` added to GLIBC_TUNABLES, unless that tunable is set
/// already (to anything) or RUBBLE_HUGEPAGES=0. With the kernel's THP mode "madvise" (Debian's
/// default) a 200k bed then ran 1.5 % faster on one thread and 4.5 % on two (fewer TLB misses on
/// the partners' positions and the springs; docs/benchmarks.md, session 5). Nothing changes when
/// the kernel has THP off, and a failed exec goes on as before. Before MPI starts, so a rank is
/// replaced before its launcher's library sees it.
void exec_with_huge_pages(char** argv) {
  const char* off = std::getenv("RUBBLE_HUGEPAGES");
  if (off && std::string(off) == "0") return;
  const char* tun = std::getenv("GLIBC_TUNABLES");
  const std::string have = tun ? tun : "";
  if (have.find("glibc.malloc.hugetlb") != std::string::npos) return;
  const std::string set = have.empty() ? "glibc.malloc.hugetlb=1" : have + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", set.c_str(), 1) != 0) return;
  // (OMP_PROC_BIND: the OpenMP library bound this thread to one place already; the new image
  // must start with all of them, threads.hpp)
  rubble::threads::widen_to_all_places();
  execv("/proc/self/exe", argv);
  // (only when exec failed) as before, without the tunable
  if (tun) setenv("GLIBC_TUNABLES", tun, 1);
  else unsetenv("GLIBC_TUNABLES");
}
} // namespace

int main(int argc, char** argv) {
  exec_with_huge_pages(argv);
  // MPI when a launcher started the program (mpirun -np R): ends with main
  rubble::MpiSession mpi(argc, argv);
  // Big arrays (particle fields, lists of a large run) come from mmap, so memory freed by a
  // list build or a sort goes back to the system at once; glibc's default threshold grows after
  // the first large free and then keeps such blocks on the heap, raising the peak RSS. Below
  // 8 MB they stay on the heap, and so does up to 8 MB freed at its top: each list build of a
  // small run (the 20k drum's 2 MB springs) had paid a page fault for every 4 KB of its new
  // arrays, a tenth of its list phase. The 1M bed's peak went from 374 to 383 B a particle.
  mallopt(M_MMAP_THRESHOLD, 8 << 20);
  mallopt(M_TRIM_THRESHOLD, 8 << 20);
  CLI::App app{"rubble: DEM for rock breakage and crushing machines"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rubble ") + RUBBLE_VERSION);

  rubble::app::RunCliOptions run;
  auto* r = app.add_subcommand("run", "run a scenario file (YAML)");
  r->add_option("file", run.file, "scenario file")->required();
  r->add_option("--out", run.out, "results folder (default rubble-out/<scenario name>)");
  r->add_option("--set", run.sets, "override a value: path.to.key=value (repeatable)");
  r->add_option("--threads", run.threads, "OpenMP threads (0: default); with more than one, a run that finds them "
                                          "slower than one thread (a shared machine) uses one until that changes")
      ->check(integer_at_least(0));
  r->add_flag("--fixed-threads", run.fixed_threads, "use --threads throughout, even where one thread is faster");
  r->add_option("--seed", run.seed, "random seed (overrides the file)")->check(integer_at_least(0));
  r->add_option("--replicates", run.replicates, "runs with seeds seed, seed+1, ...; mean and spread of every figure")
      ->check(integer_in(1, 1000));
  r->add_option("--restart", run.restart, "continue from this checkpoint");
  r->add_flag("--quiet", run.quiet, "no progress output");

  std::string check_file;
  std::vector<std::string> check_sets;
  std::string check_profile = "full";
  auto* c = app.add_subcommand("check", "set up a scenario, study or calibration as its run would, without running; "
                                        "print counts, Rayleigh times, parts and the expected cost");
  c->add_option("file", check_file, "scenario, study or calibration file")->required();
  c->add_option("--profile", check_profile, "profile of a study or calibration file (default: full)");
  c->add_option("--set", check_sets, "override a value: path.to.key=value (repeatable)");
  std::string check_restart;
  c->add_option("--restart", check_restart, "also read and verify this checkpoint, as run --restart would");

  std::string psd_file;
  double psd_anchor = 1e-3;
  auto* p = app.add_subcommand("psd", "sieve analysis, d50 and d80 of a product.csv");
  p->add_option("file", psd_file, "product.csv of a run")->required();
  p->add_option("--anchor", psd_anchor, "the sqrt(2) sieve series passes through this size [m]")->check(positive_number());

  rubble::app::DemoOptions demo;
  auto* d = app.add_subcommand("demo", "pour spheres into a box and let them settle");
  d->add_option("--time", demo.seconds, "simulated time [s]")->check(positive_number());
  d->add_option("--threads", demo.threads, "OpenMP threads (0: default)")->check(integer_at_least(0));
  d->add_option("--seed", demo.seed, "random seed")->check(integer_at_least(0));
  d->add_option("--out", demo.out, "results folder (default rubble-out/demo)");

  rubble::app::BenchOptions bench;
  auto* b = app.add_subcommand("bench", "reference workloads (see bench/README.md)");
  b->add_option("case", bench.kind, "workload: bed | drum")->required()->check(CLI::IsMember({"bed", "drum"}));
  b->add_option("file", bench.file, "particle file (id x y z radius), gzip or plain")->required();
  b->add_option("--threads", bench.threads, "OpenMP threads")->check(integer_at_least(1));
  b->add_option("--steps", bench.steps, "timed steps")->check(integer_at_least(1));
  b->add_option("--warmup", bench.warmup, "untimed steps first (default: bed 10, drum 0)")
      ->check(integer_at_least(0));
  b->add_option("--mesh", bench.mesh, "drum: the drum STL (default: shared/bench/liggghts/drum.stl)");
  b->add_option("--every", bench.every, "drum: print the drum's state every N timed steps (timed with them)")
      ->check(integer_at_least(0));
  // the names --rolling and --against take ("cdt" is let through, so that its refusal can say
  // which of the three to write)
  const std::vector<std::string> rolling_names{"off", "cdt", "cdt_edem", "cdt_liggghts", "cdt_relative", "epsd", "epsd2"};
  b->add_option("--rolling", bench.rolling, "rolling friction: off | cdt_edem | cdt_liggghts | cdt_relative | epsd2")
      ->check(CLI::IsMember(rolling_names));
  b->add_option("--write", bench.write, "write the final state (id x y z radius) to this file (with --against: A's)");
  b->add_option("--against", bench.against,
                "a second rolling model B: both run in this process, taking turns in blocks of --block timed "
                "steps, and the report gives the cost of B over --rolling (A)")
      ->check(CLI::IsMember(rolling_names));
  b->add_option("--block", bench.block, "with --against: timed steps a block (default 200)")
      ->check(integer_at_least(1));
  b->add_flag("--exact-sums", bench.exact_sums, "order-independent fixed-point sums (contact.exact_sums)");
  b->add_option("--chunk", bench.chunk, "particles per force chunk (default 2048; results depend on it, not on threads)")
      ->check(CLI::PositiveNumber);
  b->add_option("--dt", bench.dt, "time step [s] (the reference case uses 1e-5)")->check(positive_number());

  rubble::app::StudyCliOptions study;
  auto* st = app.add_subcommand("study", "run a study file: variants x replicates as parallel runs, resumable, with a report");
  st->add_option("file", study.file, "study file (YAML)")->required();
  st->add_option("--profile", study.profile, "profile of the study file (default: full, the file as written)");
  st->add_option("--out", study.out, "study folder (default rubble-out/<name>[-<profile>])");
  st->add_option("--cores", study.cores, "core budget (default: the file's cores)")->check(integer_at_least(1));
  st->add_option("--ranks", study.ranks, "MPI ranks a run: each run under mpiexec -n RANKS (default 1: no MPI)")
      ->check(integer_at_least(1));
  st->add_flag("--report-only", study.report_only, "run nothing; write the report of the runs that are there");
  st->add_flag("--quiet", study.quiet, "no progress output");

  rubble::app::CalibrateCliOptions cal;
  auto* ca = app.add_subcommand("calibrate", "fit stand parameters to measured targets (NLopt or a grid), resumable");
  ca->add_option("file", cal.file, "calibration file (YAML)")->required();
  ca->add_option("--profile", cal.profile, "profile of the calibration file (default: full)");
  ca->add_option("--out", cal.out, "folder (default rubble-out/<name>[-<profile>])");
  ca->add_option("--cores", cal.cores, "core budget (default: the file's cores)")->check(integer_at_least(1));
  ca->add_flag("--quiet", cal.quiet, "no progress output");

  auto* m = app.add_subcommand("materials", "list the built-in material library (paper Tables 3-5)");

  // bad command-line values are bad input: exit 2 with a message that names the option and
  // what it accepts (CLI11's own exit codes stay for --help and --version)
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string sub = app.get_subcommands().empty() ? std::string() : app.get_subcommands().front()->get_name() + " ";
    fmt::print(stderr, "rubble: {}\n(rubble {}--help lists the options)\n", e.what(), sub);
    return 2;
  }
  try {
    // MPI: `bench` and `run` are distributed. Studies, calibrations and the demo run many
    // scenarios one after another and stay on one process; R copies would write the same
    // files. One rank (mpirun -np 1) is fine.
    if (rubble::Comm::world().size() > 1 && !r->parsed() && !b->parsed() && !m->parsed() && !p->parsed() && !c->parsed())
      throw rubble::InputError(fmt::format(
          "this command runs on one process; under MPI ({} ranks) `rubble run` and `rubble bench` are distributed. "
          "Start it without mpirun, or with -np 1 (`rubble study --ranks R` runs each of a study's runs on R ranks)",
          rubble::Comm::world().size()));
    if (r->parsed()) return rubble::app::run_scenario(run);
    if (c->parsed()) {
      // under mpirun every rank checks (a scenario: its distributed set-up); rank 0 reports
      if (!rubble::Comm::world().root() && std::freopen("/dev/null", "w", stdout) == nullptr) return 1;
      return rubble::app::check_file(check_file, check_sets, check_restart, check_profile);
    }
    if (p->parsed()) return rubble::app::psd_of_product(psd_file, psd_anchor);
    if (d->parsed()) return rubble::app::run_demo(demo);
    if (b->parsed()) return rubble::app::run_bench(bench);
    if (m->parsed()) return list_materials();
    if (st->parsed()) return rubble::app::run_study_file(study);
    if (ca->parsed()) return rubble::app::run_calibrate_file(cal);
  } catch (const rubble::InputError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("run failed: {}", e.what());
    // MPI: a failure on one rank would leave the others waiting in a collective
    if (rubble::Comm::world().size() > 1) rubble::MpiSession::abort(1);
    return 1;
  }
  return 1;
}
