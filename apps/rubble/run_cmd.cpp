// `rubble run`, `rubble check` and `rubble psd`: whole scenarios from a YAML file.
#include <atomic>
#include <charconv>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rubble/analysis/size_distribution.hpp"
#include "rubble/core/error.hpp"
#include "rubble/io/csv.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/io/xyz_reader.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/study/scenario_run.hpp"

namespace rubble::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

/// Plots with Debian's matplotlib (scripts/plot_run.py, copied next to the binary).
void make_plots(const std::string& out_dir, const Scenario& sc, bool quiet) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path script = exe.parent_path() / "rubble_plot.py";
  if (ec || !fs::exists(script)) {
    if (!quiet) fmt::print(stderr, "warning: {} not found; no plots\n", script.string());
    return;
  }
  std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'", script.string(), out_dir);
  if (!sc.analysis.reference_psd.empty()) cmd += fmt::format(" --reference '{}'", sc.analysis.reference_psd);
  if (std::system(cmd.c_str()) != 0 && !quiet)
    fmt::print(stderr, "warning: plotting failed (is python3-matplotlib installed?); the CSV files are complete\n");
}

} // namespace

int run_scenario(const RunCliOptions& o) {
  std::vector<std::string> sets = o.sets;
  const Scenario base = load_scenario(o.file, sets);
  const int threads = set_threads(o.threads);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const int reps = std::max(1, o.replicates);
  // under mpirun every run is split over the ranks; rank 0 writes and reports
  const bool distributed = Comm::mpi_active();
  const bool root = Comm::world().root();
  const bool quiet = o.quiet || !root;
  const std::string out_root = o.out.empty() ? (fs::path("rubble-out") / base.name).string() : o.out;
  std::vector<nlohmann::json> summaries;
  for (int k = 0; k < reps; ++k) {
    Scenario sc = base;
    if (o.seed) sc.seed = *o.seed;
    sc.seed += static_cast<std::uint64_t>(k);
    RunOptions ro;
    ro.out_dir = reps == 1 ? out_root : (fs::path(out_root) / fmt::format("replicate-{}", k + 1)).string();
    ro.restart = o.restart;
    ro.quiet = quiet;
    ro.distributed = distributed;
    ro.threads = threads;
    ro.adapt_threads = !o.fixed_threads;
    ro.stop_flag = &g_stop;
    if (!quiet)
      fmt::print("rubble run {}: '{}' seed {} -> {} ({}{} threads)\n", o.file, sc.name, sc.seed, ro.out_dir,
                 distributed ? fmt::format("{} ranks x ", Comm::world().size()) : std::string(), threads);
    ScenarioRun run(sc, ro);
    const RunResult res = run.run();
    if (!res.completed) return 130;
    if (!root) continue; // the files are rank 0's
    if (sc.output.plots) make_plots(ro.out_dir, sc, o.quiet);
    std::ifstream in(res.summary_json);
    summaries.push_back(nlohmann::json::parse(in));
    if (!o.quiet) {
      const auto& s = summaries.back();
      fmt::print("done: {} particles, {:.3g} particle-steps/s, wall {:.1f} s; summary {}\n", s["particles"].get<long>(),
                 s["particle_steps_per_s"].get<double>(), s["wall_time_s"].get<double>(), res.summary_json);
      if (!s["product"].is_null())
        fmt::print("  product d50 = {:.4g} mm, d80 = {:.4g} mm\n", 1e3 * s["product"]["d50_m"].get<double>(),
                   1e3 * s["product"]["d80_m"].get<double>());
    }
    g_stop.store(false);
  }
  if (reps > 1 && root) {
    // mean and spread of every figure over the replicates, as the paper averages three runs
    nlohmann::json agg;
    auto collect = [&](const std::string& name, auto get) {
      std::vector<double> v;
      for (const auto& s : summaries) {
        const auto x = get(s);
        if (x) v.push_back(*x);
      }
      if (v.empty()) return;
      const auto sp = analysis::spread(v);
      agg[name] = {{"mean", sp.mean}, {"stddev", std::isnan(sp.stddev) ? nlohmann::json(nullptr) : nlohmann::json(sp.stddev)},
                   {"min", sp.min}, {"max", sp.max}, {"n", sp.n}, {"values", v}};
    };
    using J = nlohmann::json;
    auto num = [](const J& j, std::initializer_list<const char*> path) -> std::optional<double> {
      const J* p = &j;
      for (const char* k : path) {
        if (!p->contains(k) || (*p)[k].is_null()) return std::nullopt;
        p = &(*p)[k];
      }
      return p->get<double>();
    };
    collect("product_d50_m", [&](const J& s) { return num(s, {"product", "d50_m"}); });
    collect("product_d80_m", [&](const J& s) { return num(s, {"product", "d80_m"}); });
    collect("feed_d50_m", [&](const J& s) { return num(s, {"feed", "d50_m"}); });
    collect("feed_d80_m", [&](const J& s) { return num(s, {"feed", "d80_m"}); });
    collect("fragmentation_D50/d50", [&](const J& s) { return num(s, {"fragmentation_degree", "D50/d50"}); });
    collect("fragmentation_D80/d80", [&](const J& s) { return num(s, {"fragmentation_degree", "D80/d80"}); });
    collect("stabilisation_time_s", [&](const J& s) { return num(s, {"stabilisation_time_s"}); });
    collect("mass_in_system_kg", [&](const J& s) { return num(s, {"mass_balance_kg", "in_system"}); });
    collect("mass_through_sinks_kg", [&](const J& s) { return num(s, {"mass_balance_kg", "through_sinks"}); });
    collect("wall_time_s", [&](const J& s) { return num(s, {"wall_time_s"}); });
    nlohmann::json top{{"scenario", base.name}, {"replicates", reps}, {"figures", agg}};
    fs::create_directories(out_root);
    write_file_atomic((fs::path(out_root) / "summary.json").string(), top.dump(2) + "\n");
    if (!o.quiet) fmt::print("replicates: {} runs, summary {}\n", reps, (fs::path(out_root) / "summary.json").string());
  }
  return 0;
}

int psd_of_product(const std::string& file, double anchor) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot open", file));
  std::string line;
  std::getline(in, line);
  // columns by name, so the file may come from another tool with other columns too
  const std::vector<std::string> head = csv_fields(line);
  auto col = [&](const char* name) {
    for (std::size_t k = 0; k < head.size(); ++k)
      if (head[k] == name) return k;
    throw InputError(fmt::format("{}:1: no column '{}' (found: {})", file, name, line));
  };
  const std::size_t cd = col("diameter_m"), cm = col("mass_kg");
  std::vector<double> d, m;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() < head.size()) throw InputError(fmt::format("{}:{}: {} columns, expected {}", file, lineno, f.size(), head.size()));
    auto number = [&](const std::string& text, const char* what) {
      double v = 0;
      const char* end = text.data() + text.size();
      auto [p, ec] = std::from_chars(text.data(), end, v);
      if (ec != std::errc() || p != end || !std::isfinite(v))
        throw InputError(fmt::format("{}:{}: {} '{}' is not a finite number", file, lineno, what, text));
      return v;
    };
    const double dd = number(f[cd], "diameter_m"), mm = number(f[cm], "mass_kg");
    if (!(dd > 0)) throw InputError(fmt::format("{}:{}: diameter_m = {} must be > 0", file, lineno, f[cd]));
    if (!(mm >= 0)) throw InputError(fmt::format("{}:{}: mass_kg = {} must be >= 0", file, lineno, f[cm]));
    d.push_back(dd);
    m.push_back(mm);
  }
  if (d.empty()) throw InputError(fmt::format("{}: no particles", file));
  const double dmin = *std::min_element(d.begin(), d.end()), dmax = *std::max_element(d.begin(), d.end());
  const auto sieves = analysis::sqrt2_sieve_series(dmin, dmax, anchor);
  const auto psd = analysis::mass_psd(d, m, sieves);
  fmt::print("{}: {} particles, {:.6g} kg\n", file, d.size(), psd.total_mass);
  fmt::print("{:>12} {:>12}\n", "sieve [mm]", "passing [%]");
  for (std::size_t k = 0; k < sieves.size(); ++k) fmt::print("{:>12.4g} {:>12.2f}\n", 1e3 * sieves[k], 100 * psd.passing[k]);
  fmt::print("d50 = {:.4g} mm\nd80 = {:.4g} mm\n", 1e3 * analysis::passing_size(psd, 0.5), 1e3 * analysis::passing_size(psd, 0.8));
  return 0;
}

} // namespace rubble::app
