#include "rubble/study/study.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/io/yaml_node.hpp"
#include "rubble/study/process.hpp"

namespace rubble::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// YAML -> JSON for the report section: numbers and booleans as such, the rest as strings;
/// a relative path under a `file` or `assumptions` key is made absolute from the study's folder.
json to_json(const YAML::Node& n, const fs::path& base, const std::string& key = "") {
  if (n.IsMap()) {
    json o = json::object();
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      o[k] = to_json(kv.second, base, k);
    }
    return o;
  }
  if (n.IsSequence()) {
    json a = json::array();
    for (const auto& v : n) a.push_back(to_json(v, base, key));
    return a;
  }
  if (!n.IsScalar()) return nullptr;
  const auto s = n.as<std::string>();
  if (n.Tag() != "!") { // not quoted: numbers and booleans keep their type
    if (s == "true") return true;
    if (s == "false") return false;
    char* end = nullptr;
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (!s.empty() && end == s.c_str() + s.size()) return i;
    const double v = std::strtod(s.c_str(), &end);
    if (!s.empty() && end == s.c_str() + s.size()) return v;
  }
  if ((key == "file" || key == "assumptions") && !s.empty() && fs::path(s).is_relative())
    return (base / s).lexically_normal().string();
  return s;
}

bool valid_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  }) && s[0] != '.';
}

} // namespace

std::vector<std::string> read_overrides(const YNode& n) {
  std::vector<std::string> out;
  for (const auto& i : n.items(true)) {
    if (!i.is_scalar()) i.fail("expected a path.to.key=value override");
    const auto s = i.str();
    if (s.find('=') == std::string::npos) i.fail(fmt::format("'{}' is not an override: expected path.to.key=value", s));
    out.push_back(s);
  }
  return out;
}

YNode select_profile(const YNode& root, const std::string& file, const std::string& profile) {
  const auto profs = root.get("profiles");
  if (!profs || !profs->has(profile)) {
    std::string names = "full";
    if (profs)
      for (const auto& k : profs->keys()) names += ", " + k;
    throw InputError(fmt::format("{}: profile '{}' is not defined (profiles: {})", file, profile, names));
  }
  return profs->at(profile);
}

StudySpec load_study(const std::string& path, const std::string& profile) {
  const YNode root = YNode::load_file(path);
  root.allow_keys({"name", "title", "cores", "threads_per_run", "scenarios", "variants", "profiles", "report"});
  const fs::path base = fs::absolute(path).parent_path();
  StudySpec s;
  s.file = path;
  s.profile = profile;
  s.name = root.at("name").str();
  if (!valid_name(s.name)) root.at("name").fail(fmt::format("'{}' is not a valid name (letters, digits, - _ .)", s.name));
  s.title = root.str("title", s.name);
  if (auto c = root.get("cores")) {
    s.cores = static_cast<int>(c->integer());
    if (s.cores < 1) c->fail(fmt::format("cores must be >= 1, got {}", s.cores));
  }
  if (auto t = root.get("threads_per_run")) {
    s.threads_per_run = static_cast<int>(t->integer());
    if (s.threads_per_run < 1) t->fail(fmt::format("threads_per_run must be >= 1, got {}", s.threads_per_run));
  }
  const YNode scs = root.at("scenarios");
  if (!scs.is_map() || scs.keys().empty()) scs.fail("expected a map of scenario names to {file: ...}");
  for (const auto& name : scs.keys()) {
    const YNode e = scs.at(name);
    e.allow_keys({"file", "set", "cost"});
    StudyScenario sc;
    sc.name = name;
    const fs::path f = e.at("file").str();
    sc.file = (f.is_relative() ? base / f : f).lexically_normal().string();
    if (!fs::exists(sc.file)) e.at("file").fail(fmt::format("scenario file '{}' does not exist", sc.file));
    if (auto st = e.get("set")) sc.set = read_overrides(*st);
    sc.cost = e.quantity("cost", Dimension::Dimensionless, 0.0);
    try {
      sc.seed = load_scenario(sc.file).seed;
    } catch (const InputError& err) {
      throw InputError(fmt::format("{}: scenario '{}': {}", path, name, err.what()));
    }
    if (sc.cost < 0) e.at("cost").fail("cost must be >= 0");
    s.scenarios.push_back(sc);
  }
  StudyProfile prof;
  if (profile != "full" || (root.has("profiles") && root.at("profiles").has("full"))) {
    const YNode p = select_profile(root, path, profile);
    p.allow_keys({"replicates", "variants", "set"});
    if (auto r = p.get("replicates")) {
      prof.max_replicates = static_cast<int>(r->integer());
      if (prof.max_replicates < 1) r->fail("replicates must be >= 1");
    }
    if (auto v = p.get("variants"))
      for (const auto& i : v->items(true)) prof.variants.push_back(i.str());
    if (auto st = p.get("set")) {
      for (const auto& k : st->keys()) {
        const bool known = std::any_of(s.scenarios.begin(), s.scenarios.end(), [&](const auto& x) { return x.name == k; });
        if (!known) st->at(k).fail(fmt::format("'{}' is not one of the study's scenarios", k));
        prof.set[k] = read_overrides(st->at(k));
      }
    }
  }
  std::set<std::string> seen;
  for (const auto& v : root.at("variants").items()) {
    v.allow_keys({"name", "label", "scenario", "set", "replicates", "seed"});
    StudyVariant sv;
    sv.name = v.at("name").str();
    if (!valid_name(sv.name)) v.at("name").fail(fmt::format("'{}' is not a valid name (letters, digits, - _ .)", sv.name));
    if (!seen.insert(sv.name).second) v.at("name").fail(fmt::format("variant '{}' is given twice", sv.name));
    sv.label = v.str("label", sv.name);
    sv.scenario = v.at("scenario").str();
    if (std::none_of(s.scenarios.begin(), s.scenarios.end(), [&](const auto& x) { return x.name == sv.scenario; })) {
      std::string names;
      for (const auto& x : s.scenarios) names += (names.empty() ? "" : ", ") + x.name;
      v.at("scenario").fail(fmt::format("'{}' is not one of the study's scenarios ({})", sv.scenario, names));
    }
    if (auto st = v.get("set")) sv.set = read_overrides(*st);
    if (auto r = v.get("replicates")) {
      sv.replicates = static_cast<int>(r->integer());
      if (sv.replicates < 1) r->fail(fmt::format("replicates must be >= 1, got {}", sv.replicates));
    }
    if (auto sd = v.get("seed")) {
      const long long x = sd->integer();
      if (x < 1) sd->fail("seed must be >= 1");
      sv.seed = static_cast<std::uint64_t>(x);
    }
    if (prof.max_replicates > 0) sv.replicates = std::min(sv.replicates, prof.max_replicates);
    if (prof.variants.empty() || std::find(prof.variants.begin(), prof.variants.end(), sv.name) != prof.variants.end())
      s.variants.push_back(sv);
  }
  for (const auto& name : prof.variants)
    if (!seen.count(name))
      throw InputError(fmt::format("{}: profile '{}' names variant '{}', which the study does not define", path,
                                   profile, name));
  if (s.variants.empty()) root.at("variants").fail("no variants to run");
  if (auto r = root.get("report")) s.report = to_json(r->raw(), base);
  // the profile's per-scenario overrides go first in each scenario's list
  for (auto& sc : s.scenarios) {
    auto it = prof.set.find(sc.name);
    if (it != prof.set.end()) sc.set.insert(sc.set.end(), it->second.begin(), it->second.end());
  }
  // every run's scenario must load with its overrides before anything runs
  for (const auto& run : plan_runs(s)) {
    try {
      (void)load_scenario(run.scenario_file, run.set);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: variant '{}': {}", path, run.variant, e.what()));
    }
  }
  return s;
}

std::vector<PlannedRun> plan_runs(const StudySpec& spec) {
  std::vector<PlannedRun> out;
  for (const auto& v : spec.variants) {
    const auto sc = std::find_if(spec.scenarios.begin(), spec.scenarios.end(), [&](const auto& x) { return x.name == v.scenario; });
    for (int k = 1; k <= v.replicates; ++k) {
      PlannedRun r;
      r.id = fmt::format("{}/r{}", v.name, k);
      r.dir = fmt::format("runs/{}-r{}", v.name, k);
      r.variant = v.name;
      r.scenario = v.scenario;
      r.scenario_file = sc->file;
      r.replicate = k;
      r.seed = (v.seed > 0 ? v.seed : sc->seed) + static_cast<std::uint64_t>(k - 1);
      r.set = sc->set;
      r.set.insert(r.set.end(), v.set.begin(), v.set.end());
      out.push_back(std::move(r));
    }
  }
  return out;
}

double progress_from_log(const std::string& text) {
  // the last line "t = a/b s (..." that `rubble run` prints
  std::size_t pos = text.rfind("t = ");
  while (pos != std::string::npos) {
    double a = 0, b = 0;
    if (std::sscanf(text.c_str() + pos, "t = %lf/%lf s", &a, &b) == 2 && b > 0) return std::clamp(a / b, 0.0, 1.0);
    if (pos == 0) break;
    pos = text.rfind("t = ", pos - 1);
  }
  return -1;
}

namespace {

enum class Status { Pending, Running, Done, Failed, Interrupted };

const char* status_name(Status s) {
  switch (s) {
  case Status::Pending: return "pending";
  case Status::Running: return "running";
  case Status::Done: return "done";
  case Status::Failed: return "failed";
  case Status::Interrupted: return "interrupted";
  }
  return "?";
}

struct RunState {
  PlannedRun plan;
  Status status = Status::Pending;
  pid_t pid = -1;
  int exit_code = 0;
  double wall_s = 0, progress = 0, progress0 = -1;
  std::chrono::steady_clock::time_point started;
  std::vector<std::string> args;
  bool restart = false;
};

std::string tail_text(const fs::path& p, std::size_t n) {
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  if (!in) return {};
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t from = size > n ? size - n : 0;
  in.seekg(static_cast<std::streamoff>(from));
  std::string s(size - from, '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const auto t = static_cast<long>(std::llround(s));
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

/// The command of a run, without its restart: what must match for a run folder to be reused.
std::vector<std::string> run_args(const PlannedRun& r, const fs::path& out, int threads) {
  std::vector<std::string> a = {"run", r.scenario_file, "--out", (out / r.dir).string(),
                                "--seed", std::to_string(r.seed), "--threads", std::to_string(threads)};
  for (const auto& s : r.set) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

/// A run folder's state on disk: done (completed summary, same command), resumable
/// (checkpoint, same command), or to start afresh (anything else; the folder is cleared).
void inspect(RunState& rs, const fs::path& out) {
  const fs::path dir = out / rs.plan.dir;
  rs.restart = false;
  std::error_code ec;
  if (!fs::exists(dir / "run.json")) {
    fs::remove_all(dir, ec);
    return;
  }
  json rec;
  try {
    rec = json::parse(read_text((dir / "run.json").string()));
  } catch (const std::exception&) {
    fs::remove_all(dir, ec);
    return;
  }
  if (!rec.contains("args") || rec["args"] != json(rs.args)) { // the study changed: start again
    fs::remove_all(dir, ec);
    return;
  }
  if (fs::exists(dir / "summary.json")) {
    try {
      const json s = json::parse(read_text((dir / "summary.json").string()));
      if (s.value("completed", false)) {
        rs.status = Status::Done;
        rs.progress = 1;
        rs.wall_s = rec.value("wall_s", s.value("wall_time_s", 0.0));
        return;
      }
    } catch (const std::exception&) {
    }
  }
  if (fs::exists(dir / "checkpoint.rbk")) rs.restart = true;
  rs.wall_s = rec.value("wall_s", 0.0);
}

void write_record(const RunState& rs, const fs::path& out) {
  const json rec = {{"id", rs.plan.id}, {"args", rs.args}, {"status", status_name(rs.status)},
                    {"exit_code", rs.exit_code}, {"wall_s", rs.wall_s}};
  write_file_atomic((out / rs.plan.dir / "run.json").string(), rec.dump(2) + "\n");
}

void write_manifest(const StudySpec& spec, const std::vector<RunState>& runs, const fs::path& out, double wall,
                    int cores, int ranks, double probe_rate) {
  json j;
  j["name"] = spec.name;
  j["title"] = spec.title;
  j["file"] = fs::absolute(spec.file).lexically_normal().string();
  j["profile"] = spec.profile;
  j["cores"] = cores;
  j["threads_per_run"] = spec.threads_per_run;
  j["ranks_per_run"] = ranks;
  j["wall_time_s"] = wall;
  if (probe_rate > 0) j["probe_rate_ps_per_s"] = probe_rate;
  json vs = json::array();
  for (const auto& v : spec.variants)
    vs.push_back({{"name", v.name}, {"label", v.label}, {"scenario", v.scenario}, {"replicates", v.replicates},
                  {"seed", v.seed}, {"set", v.set}});
  j["variants"] = vs;
  json rs = json::array();
  for (const auto& r : runs)
    rs.push_back({{"id", r.plan.id}, {"variant", r.plan.variant}, {"replicate", r.plan.replicate},
                  {"seed", r.plan.seed}, {"scenario", r.plan.scenario}, {"scenario_file", r.plan.scenario_file},
                  {"dir", r.plan.dir}, {"status", status_name(r.status)}, {"wall_s", r.wall_s}, {"set", r.plan.set}});
  j["runs"] = rs;
  j["report"] = spec.report;
  write_file_atomic((out / "study.json").string(), j.dump(2) + "\n");
}

void make_report(const StudyOptions& opt, const fs::path& out) {
  if (opt.report_script.empty()) return;
  if (!fs::exists(opt.report_script)) {
    fmt::print(stderr, "warning: {} not found; no report\n", opt.report_script);
    return;
  }
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'", opt.report_script, out.string());
  if (std::system(cmd.c_str()) != 0)
    fmt::print(stderr, "warning: the report script failed (is python3-matplotlib installed?); the runs are complete\n");
  else if (!opt.quiet)
    fmt::print("report: {}\n", (out / "report" / "report.md").string());
}

} // namespace

int run_study(const StudySpec& spec, const StudyOptions& opt) {
  const int cores = opt.cores > 0 ? opt.cores : spec.cores;
  const int ranks = std::max(1, opt.ranks);
  const int threads = std::max(1, std::min(spec.threads_per_run, cores / ranks));
  const int slots = std::max(1, cores / (threads * ranks));
  const fs::path out = fs::absolute(opt.out.empty() ? fs::path("rubble-out") /
                                                          (spec.profile == "full" ? spec.name : spec.name + "-" + spec.profile)
                                                    : fs::path(opt.out));
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw InputError(fmt::format("{}: cannot create the study folder: {}", out.string(), ec.message()));

  std::vector<RunState> runs;
  for (auto& p : plan_runs(spec)) {
    RunState rs;
    rs.plan = p;
    const Scenario sc = load_scenario(p.scenario_file, p.set);
    rs.plan.end_time = sc.end;
    const auto scit = std::find_if(spec.scenarios.begin(), spec.scenarios.end(), [&](const auto& x) { return x.name == p.scenario; });
    rs.plan.cost = scit->cost > 0 ? scit->cost : std::max(1.0, sc.end / sc.dt);
    rs.args = run_args(rs.plan, out, threads);
    inspect(rs, out);
    runs.push_back(std::move(rs));
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  double prior_wall = 0, probe = opt.probe_rate;
  if (fs::exists(out / "study.json")) {
    try {
      const json prior = json::parse(read_text((out / "study.json").string()));
      prior_wall = prior.value("wall_time_s", 0.0);
      if (probe <= 0) probe = prior.value("probe_rate_ps_per_s", 0.0);
    } catch (const std::exception&) {
    }
  }
  const std::size_t already = static_cast<std::size_t>(
      std::count_if(runs.begin(), runs.end(), [](const RunState& r) { return r.status == Status::Done; }));
  if (!opt.quiet)
    fmt::print("study {} ({} profile): {} runs, {} done already; {} at a time x {}{} thread(s); folder {}\n", spec.name,
               spec.profile, runs.size(), already, slots, ranks > 1 ? fmt::format("{} ranks x ", ranks) : std::string(),
               threads, out.string());
  write_manifest(spec, runs, out, prior_wall, cores, ranks, probe);
  if (opt.report_only) {
    make_report(opt, out);
    return 0;
  }

  // most expensive first (longest-processing-time order), ties in plan order
  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].status != Status::Done) queue.push_back(i);
  std::stable_sort(queue.begin(), queue.end(), [&](std::size_t a, std::size_t b) { return runs[a].plan.cost > runs[b].plan.cost; });
  std::size_t next = 0;
  int running = 0;
  bool stopping = false, forwarded = false;
  const bool tty = isatty(STDOUT_FILENO) != 0;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
  const double total_cost = std::accumulate(runs.begin(), runs.end(), 0.0, [](double a, const RunState& r) { return a + r.plan.cost; });

  while (true) {
    if (opt.stop && opt.stop->load()) stopping = true;
    if (stopping && !forwarded) { // the runs write their checkpoints and stop
      for (auto& r : runs)
        if (r.status == Status::Running) ::kill(r.pid, SIGTERM);
      forwarded = true;
    }
    while (!stopping && running < slots && next < queue.size()) {
      RunState& r = runs[queue[next++]];
      fs::create_directories(out / r.plan.dir, ec);
      std::vector<std::string> args = r.args;
      if (r.restart) {
        args.push_back("--restart");
        args.push_back((out / r.plan.dir / "checkpoint.rbk").string());
      }
      r.status = Status::Running;
      write_record(r, out);
      if (ranks > 1) { // the run on its ranks; several runs side by side must not pin to the same cores
        std::vector<std::string> mpi{"-n", std::to_string(ranks), "--bind-to", "none", opt.exe};
        args.insert(args.begin(), mpi.begin(), mpi.end());
      }
      r.pid = launch(ranks > 1 ? opt.mpiexec : opt.exe, args, (out / r.plan.dir / "log.txt").string());
      r.started = std::chrono::steady_clock::now();
      ++running;
      write_manifest(spec, runs, out, prior_wall + elapsed(), cores, ranks, probe);
    }
    if (running == 0 && (stopping || next >= queue.size())) break;
    // reap finished runs
    int wst = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &wst, WNOHANG)) > 0) {
      for (auto& r : runs) {
        if (r.pid != pid || r.status != Status::Running) continue;
        --running;
        r.pid = -1;
        r.exit_code = exit_code(wst);
        r.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - r.started).count();
        // a run asked to stop exits 130; under mpiexec the launcher's own status is another one
        r.status = r.exit_code == 0                           ? Status::Done
                   : r.exit_code == 130 || (forwarded && ranks > 1) ? Status::Interrupted
                                                                    : Status::Failed;
        if (r.status == Status::Done) r.progress = 1;
        write_record(r, out);
        write_manifest(spec, runs, out, prior_wall + elapsed(), cores, ranks, probe);
        if (r.status == Status::Failed && !opt.quiet)
          fmt::print(stderr, "{}run {} failed (exit {}); its log: {}\n", tty ? "\n" : "", r.plan.id, r.exit_code,
                     (out / r.plan.dir / "log.txt").string());
      }
    }
    // progress over the whole study: runs weighted by their cost, the rate from this session
    const auto now = std::chrono::steady_clock::now();
    if (!opt.quiet && std::chrono::duration<double>(now - last_print).count() > (tty ? 1.0 : 30.0)) {
      last_print = now;
      double done_cost = 0, gained = 0;
      int n_done = 0, n_run = 0;
      for (auto& r : runs) {
        if (r.status == Status::Running) {
          const double f = progress_from_log(tail_text(out / r.plan.dir / "log.txt", 4096));
          if (f >= 0) {
            // progress made in this session: from 0 for a fresh run, from the first line
            // seen for one continued from its checkpoint
            if (r.progress0 < 0) r.progress0 = r.restart ? f : 0.0;
            r.progress = f;
          }
          ++n_run;
        }
        if (r.status == Status::Done) ++n_done;
        done_cost += r.plan.cost * r.progress;
        if (r.status == Status::Running || (r.status == Status::Done && r.progress0 >= 0))
          gained += r.plan.cost * (r.progress - std::max(0.0, r.progress0));
      }
      const double el = elapsed();
      const double frac = total_cost > 0 ? done_cost / total_cost : 0;
      const double eta = gained > 0 ? el * (total_cost - done_cost) / gained : -1;
      const std::string line = fmt::format("study {}: {}/{} runs done, {} running; {:5.1f} %  elapsed {}  ETA {}",
                                           spec.name, n_done, runs.size(), n_run, 100 * frac, fmt_duration(el),
                                           fmt_duration(eta));
      if (tty) fmt::print("\r{:<100}", line);
      else fmt::print("{}\n", line);
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (tty && !opt.quiet) fmt::print("\n");
  const double wall = prior_wall + elapsed();
  write_manifest(spec, runs, out, wall, cores, ranks, probe);
  const auto count = [&](Status s) { return std::count_if(runs.begin(), runs.end(), [&](const RunState& r) { return r.status == s; }); };
  if (!opt.quiet)
    fmt::print("study {}: {} done, {} failed, {} interrupted, {} pending; wall {} (this session {})\n", spec.name,
               count(Status::Done), count(Status::Failed), count(Status::Interrupted), count(Status::Pending),
               fmt_duration(wall), fmt_duration(elapsed()));
  if (stopping) {
    if (!opt.quiet) fmt::print("stopped; run the same command again to continue\n");
    return 130;
  }
  make_report(opt, out);
  return count(Status::Failed) > 0 ? 1 : 0;
}

} // namespace rubble::study
