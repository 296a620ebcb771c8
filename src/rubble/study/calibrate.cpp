#include "rubble/study/calibrate.hpp"
#include "rubble/study/quadratic_fit.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "rubble/core/error.hpp"
#include "rubble/io/csv.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/io/yaml_node.hpp"
#include "rubble/study/process.hpp"
#include "rubble/study/study.hpp"

namespace rubble::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string num17(double v) { return fmt::format("{:.17g}", v); }

/// Whether a dotted key path (numbers index lists) names an existing value of a YAML tree.
/// Walks with const access and Node::reset: yaml-cpp's `node = child` would overwrite the tree,
/// and a non-const `node[key]` would create the key.
bool key_exists(const YAML::Node& root, const std::string& path) {
  YAML::Node cur;
  cur.reset(root);
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty()) return false;
    const YAML::Node& c = cur;
    YAML::Node next;
    if (c.IsSequence()) {
      char* end = nullptr;
      const long k = std::strtol(part.c_str(), &end, 10);
      if (*end != '\0' || k < 0 || static_cast<std::size_t>(k) >= c.size()) return false;
      next.reset(c[static_cast<std::size_t>(k)]);
    } else if (c.IsMap()) {
      if (!c[part]) return false;
      next.reset(c[part]);
    } else {
      return false;
    }
    cur.reset(next);
  }
  return true;
}

/// Columns x and y of a CSV file with a header; throws InputError naming the file.
std::pair<std::vector<double>, std::vector<double>> read_curve(const std::string& file, const std::string& xname,
                                                               const std::string& yname) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot read the curve file", file));
  std::string line;
  if (!std::getline(in, line)) throw InputError(fmt::format("{}: the curve file is empty", file));
  const std::vector<std::string> head = csv_fields(line);
  const auto ix = std::find(head.begin(), head.end(), xname), iy = std::find(head.begin(), head.end(), yname);
  if (ix == head.end() || iy == head.end())
    throw InputError(fmt::format("{}: the curve file has no column '{}' or '{}' (its header: {})", file, xname, yname, line));
  const auto cx = static_cast<std::size_t>(ix - head.begin()), cy = static_cast<std::size_t>(iy - head.begin());
  std::vector<double> x, y;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() <= std::max(cx, cy)) throw InputError(fmt::format("{}:{}: too few columns", file, row));
    char* e1 = nullptr;
    char* e2 = nullptr;
    const double a = std::strtod(f[cx].c_str(), &e1), b = std::strtod(f[cy].c_str(), &e2);
    if (e1 == f[cx].c_str() || e2 == f[cy].c_str() || !std::isfinite(a) || !std::isfinite(b))
      throw InputError(fmt::format("{}:{}: '{}' is not a pair of numbers", file, row, line));
    x.push_back(a);
    y.push_back(b);
  }
  if (x.size() < 2) throw InputError(fmt::format("{}: a curve needs at least two points", file));
  return {x, y};
}

/// Linear interpolation of (x, y) (x ascending after sorting) at q; clamped at the ends.
double interp(const std::vector<double>& x, const std::vector<double>& y, double q) {
  if (x.empty()) return 0;
  if (q <= x.front()) return y.front();
  if (q >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), q);
  const std::size_t k = static_cast<std::size_t>(it - x.begin());
  const double t = (q - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

std::optional<double> json_path(const json& j, const std::string& path) {
  const json* p = &j;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (p->is_array()) {
      char* end = nullptr;
      const long k = std::strtol(part.c_str(), &end, 10);
      if (*end != '\0' || k < 0 || static_cast<std::size_t>(k) >= p->size()) return std::nullopt;
      p = &(*p)[static_cast<std::size_t>(k)];
    } else if (p->is_object() && p->contains(part)) {
      p = &(*p)[part];
    } else {
      return std::nullopt;
    }
  }
  if (!p->is_number()) return std::nullopt;
  return p->get<double>();
}

} // namespace

CalibrationSpec load_calibration(const std::string& path, const std::string& profile) {
  const YNode root = YNode::load_file(path);
  root.allow_keys({"name", "stand", "set", "stands", "parameters", "targets", "objective", "replicates", "seed", "method",
                   "budget", "grid", "presearch", "presearch_stands", "cores", "scan", "tolerance", "profiles"});
  const fs::path base = fs::absolute(path).parent_path();
  CalibrationSpec s;
  s.file = path;
  s.profile = profile;
  s.name = root.str("name", fs::path(path).stem().string());
  auto stand_file = [&](const YNode& n) {
    const fs::path f = n.str();
    const std::string abs = (f.is_relative() ? base / f : f).lexically_normal().string();
    if (!fs::exists(abs)) n.fail(fmt::format("stand scenario '{}' does not exist", abs));
    return abs;
  };
  auto read_int = [&](const YNode& n, const char* what, int min) {
    const long long v = n.integer();
    if (v < min) n.fail(fmt::format("{} must be >= {}, got {}", what, min, v));
    return static_cast<int>(v);
  };
  if (auto many = root.get("stands")) {
    if (root.has("stand")) root.at("stand").fail("give either `stand` (one) or `stands` (several), not both");
    if (root.has("set")) root.at("set").fail("with `stands`, each stand gives its own `set`");
    for (const auto& st : many->items()) {
      st.allow_keys({"name", "file", "set", "replicates"});
      CalStand cs;
      cs.file = stand_file(st.at("file"));
      cs.name = st.str("name", fs::path(cs.file).stem().string());
      for (const auto& other : s.stands)
        if (other.name == cs.name) st.at("name").fail(fmt::format("a second stand named '{}'", cs.name));
      if (auto ov = st.get("set")) cs.set = read_overrides(*ov);
      if (auto r = st.get("replicates")) {
        cs.replicates = read_int(*r, "replicates", 1);
        if (cs.replicates != 1) r->fail("a stand's replicates can only be 1 (a stand without randomness, run once an evaluation); leave it out to run the calibration's replicates");
      }
      s.stands.push_back(cs);
    }
    if (s.stands.empty()) many->fail("no stands");
  } else {
    CalStand cs;
    cs.file = stand_file(root.at("stand"));
    cs.name = fs::path(cs.file).stem().string();
    if (auto st = root.get("set")) cs.set = read_overrides(*st);
    s.stands.push_back(cs);
  }
  auto stand_named = [&](const std::string& v, const YNode& n) -> std::size_t {
    for (std::size_t k = 0; k < s.stands.size(); ++k)
      if (s.stands[k].name == v) return k;
    std::string names;
    for (const auto& st : s.stands) names += (names.empty() ? "" : ", ") + st.name;
    n.fail(fmt::format("no stand named '{}' (the stands: {})", v, names));
  };
  auto stand_index = [&](const YNode& n) { return stand_named(n.str(), n); };
  if (auto r = root.get("replicates")) s.replicates = read_int(*r, "replicates", 1);
  if (auto b = root.get("budget")) s.budget = read_int(*b, "budget", 1);
  if (auto g = root.get("grid")) s.grid = read_int(*g, "grid", 2);
  if (auto ps = root.get("presearch")) s.presearch = read_int(*ps, "presearch", 2);
  if (auto c = root.get("cores")) s.cores = read_int(*c, "cores", 1);
  if (auto sd = root.get("seed")) s.seed = static_cast<std::uint64_t>(read_int(*sd, "seed", 1));
  if (auto sc = root.get("scan")) s.scan = sc->boolean();
  if (auto tl = root.get("tolerance")) {
    s.tolerance = tl->number();
    if (!(s.tolerance > 0 && s.tolerance < 0.5)) tl->fail(fmt::format("tolerance must be in (0, 0.5) (a fraction of each parameter's range), got {}", s.tolerance));
  }
  if (auto o = root.get("objective")) {
    s.objective = o->str();
    if (s.objective != "relative" && s.objective != "uncertainty")
      o->fail(fmt::format("unknown objective '{}' (relative, uncertainty)", s.objective));
  }
  auto read_method = [&](const YNode& m) {
    const std::string v = m.str();
    if (v != "bobyqa" && v != "neldermead" && v != "cobyla" && v != "grid")
      m.fail(fmt::format("unknown method '{}' (bobyqa, neldermead, cobyla, grid)", v));
    return v;
  };
  if (auto m = root.get("method")) s.method = read_method(*m);
  // a profile changes the budget, not the problem
  if (profile != "full") {
    const YNode p = select_profile(root, path, profile);
    p.allow_keys({"set", "replicates", "budget", "grid", "presearch", "method", "scan"});
    if (auto st = p.get("set")) {
      // one stand: a list of overrides; several: a map from stand name to its list
      if (st->is_map()) {
        for (const auto& k : st->keys()) {
          const auto more = read_overrides(st->at(k));
          auto& to = s.stands[stand_named(k, st->at(k))].set;
          to.insert(to.end(), more.begin(), more.end());
        }
      } else {
        if (s.stands.size() > 1) st->fail("with several stands, a profile's `set` maps each stand's name to its overrides");
        const auto more = read_overrides(*st);
        s.stands[0].set.insert(s.stands[0].set.end(), more.begin(), more.end());
      }
    }
    if (auto r = p.get("replicates")) s.replicates = read_int(*r, "replicates", 1);
    if (auto b = p.get("budget")) s.budget = read_int(*b, "budget", 1);
    if (auto g = p.get("grid")) s.grid = read_int(*g, "grid", 2);
    if (auto ps = p.get("presearch")) s.presearch = read_int(*ps, "presearch", 2);
    if (auto m = p.get("method")) s.method = read_method(*m);
    if (auto sc = p.get("scan")) s.scan = sc->boolean();
  }
  // every stand must load as the calibration sets it
  std::vector<YAML::Node> trees;
  for (const auto& st : s.stands) {
    try {
      (void)load_scenario(st.file, st.set);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: the stand '{}' with this file's overrides: {}", path, st.name, e.what()));
    }
    trees.push_back(YAML::LoadFile(st.file));
    for (const auto& o : st.set) (void)apply_override(trees.back(), o);
  }

  const YNode ps = root.at("parameters");
  for (const auto& p : ps.items()) {
    p.allow_keys({"name", "key", "tied", "bounds", "start", "stands"});
    CalParameter cp;
    cp.key = p.at("key").str();
    cp.name = p.str("name", cp.key);
    if (auto only = p.get("stands")) {
      for (const auto& n : only->items(true)) cp.stands.push_back(stand_index(n));
    } else {
      for (std::size_t k = 0; k < s.stands.size(); ++k) cp.stands.push_back(k);
    }
    std::vector<YNode> tied;
    if (auto t = p.get("tied")) tied = t->items(true);
    for (const auto& tk : tied) cp.tied.push_back(tk.str());
    for (std::size_t k : cp.stands) {
      if (!key_exists(trees[k], cp.key))
        p.at("key").fail(fmt::format("key path '{}' does not exist in the stand {} (give the value in the stand, "
                                     "e.g. an `interactions` entry, then calibrate it{})", cp.key, s.stands[k].file,
                                     s.stands.size() > 1 ? ", or limit the parameter to some stands with `stands:`" : ""));
      for (const auto& tk : tied)
        if (!key_exists(trees[k], tk.str()))
          tk.fail(fmt::format("key path '{}' does not exist in the stand {}", tk.str(), s.stands[k].file));
    }
    const YNode b = p.at("bounds");
    const std::vector<double> v = b.quantities(Dimension::Dimensionless);
    if (v.size() != 2) b.fail("expected [lower, upper]");
    cp.lo = v[0];
    cp.hi = v[1];
    if (!(cp.lo < cp.hi)) b.fail(fmt::format("bounds [{}, {}] are reversed or empty: the lower must be below the upper", cp.lo, cp.hi));
    for (double bound : {cp.lo, cp.hi})
      for (std::size_t k : cp.stands) {
        std::vector<std::string> sets = s.stands[k].set;
        sets.push_back(cp.key + "=" + num17(bound));
        for (const auto& tk : cp.tied) sets.push_back(tk + "=" + num17(bound));
        try {
          (void)load_scenario(s.stands[k].file, sets);
        } catch (const InputError& e) {
          b.fail(fmt::format("bound {} of '{}' is outside what the scenario accepts: {}", bound, cp.key, e.what()));
        }
      }
    cp.start = 0.5 * (cp.lo + cp.hi);
    if (auto st = p.get("start")) {
      cp.start = st->number();
      if (cp.start < cp.lo || cp.start > cp.hi) st->fail(fmt::format("start {} is outside the bounds [{}, {}]", cp.start, cp.lo, cp.hi));
    }
    s.parameters.push_back(cp);
  }
  if (s.parameters.empty()) ps.fail("no parameters to calibrate");

  const YNode ts = root.at("targets");
  for (const auto& t : ts.items()) {
    t.allow_keys({"name", "stand", "summary", "value", "uncertainty", "weight", "curve", "output"});
    CalTarget ct;
    ct.name = t.at("name").str();
    if (auto st = t.get("stand")) ct.stand = stand_index(*st);
    else if (s.stands.size() > 1) t.fail(fmt::format("target '{}' must name its `stand` (there are several)", ct.name));
    if (auto w = t.get("weight")) {
      ct.weight = w->number();
      if (!(ct.weight > 0)) w->fail("weight must be > 0");
    }
    if (auto u = t.get("uncertainty")) {
      ct.uncertainty = u->number();
      if (!(ct.uncertainty > 0)) u->fail("uncertainty must be > 0");
    }
    if (auto c = t.get("curve")) {
      c->allow_keys({"file", "x", "y"});
      const fs::path f = c->at("file").str();
      ct.curve_file = (f.is_relative() ? base / f : f).lexically_normal().string();
      ct.curve_x = c->at("x").str();
      ct.curve_y = c->at("y").str();
      ct.output = t.at("output").str();
      try {
        std::tie(ct.cx, ct.cy) = read_curve(ct.curve_file, ct.curve_x, ct.curve_y);
      } catch (const InputError& e) {
        c->at("file").fail(e.what());
      }
    } else {
      ct.summary = t.at("summary").str();
      if (!t.has("value")) t.fail(fmt::format("target '{}' has no value (the measured number to fit)", ct.name));
      ct.value = t.at("value").number();
      if (s.objective == "relative" && ct.value == 0)
        t.at("value").fail("a relative objective needs a non-zero value (or objective: uncertainty)");
    }
    if (s.objective == "uncertainty" && ct.uncertainty <= 0)
      t.fail(fmt::format("objective: uncertainty needs an uncertainty for target '{}'", ct.name));
    s.targets.push_back(ct);
  }
  if (s.targets.empty()) ts.fail("no targets to fit");
  if (auto pst = root.get("presearch_stands")) {
    if (s.presearch < 2) pst->fail("presearch_stands needs a presearch (presearch: N, N >= 2)");
    for (const auto& n : pst->items(true)) {
      const std::size_t k = stand_index(n);
      if (std::find(s.presearch_stands.begin(), s.presearch_stands.end(), k) == s.presearch_stands.end()) s.presearch_stands.push_back(k);
    }
    const bool targeted = std::any_of(s.targets.begin(), s.targets.end(), [&](const CalTarget& t) {
      return std::find(s.presearch_stands.begin(), s.presearch_stands.end(), t.stand) != s.presearch_stands.end();
    });
    if (!targeted) pst->fail("no target is read from the presearch's stands");
  }
  return s;
}

CalibrationSpec presearch_spec(const CalibrationSpec& s) {
  if (s.presearch_stands.empty()) return s;
  CalibrationSpec sub = s;
  sub.name = s.name + "-presearch";
  std::vector<std::size_t> to(s.stands.size(), SIZE_MAX);
  sub.stands.clear();
  for (std::size_t k : s.presearch_stands) {
    to[k] = sub.stands.size();
    sub.stands.push_back(s.stands[k]);
  }
  sub.targets.clear();
  for (CalTarget t : s.targets)
    if (to[t.stand] != SIZE_MAX) {
      t.stand = to[t.stand];
      sub.targets.push_back(t);
    }
  for (auto& p : sub.parameters) {
    std::vector<std::size_t> on;
    for (std::size_t k : p.stands)
      if (to[k] != SIZE_MAX) on.push_back(to[k]);
    p.stands = on;
  }
  sub.presearch_stands.clear();
  return sub;
}

double calibration_objective(const CalibrationSpec& spec, const std::vector<double>& y,
                             const std::vector<std::pair<std::vector<double>, std::vector<double>>>& curves) {
  double J = 0;
  std::size_t ks = 0, kc = 0;
  for (const auto& t : spec.targets) {
    if (t.curve_file.empty()) {
      const double scale = spec.objective == "relative" ? std::fabs(t.value) : t.uncertainty;
      const double r = (y.at(ks++) - t.value) / scale;
      J += t.weight * r * r;
    } else {
      const auto& [sx, sy] = curves.at(kc++);
      double ymax = 0;
      for (double v : t.cy) ymax = std::max(ymax, std::fabs(v));
      const double scale = spec.objective == "relative" ? std::max(ymax, 1e-300) : t.uncertainty;
      double sum = 0;
      for (std::size_t i = 0; i < t.cx.size(); ++i) {
        const double r = (interp(sx, sy, t.cx[i]) - t.cy[i]) / scale;
        sum += r * r;
      }
      J += t.weight * sum / static_cast<double>(t.cx.size());
    }
  }
  return J;
}

std::vector<std::string> overrides_at(const CalibrationSpec& s, std::size_t stand, const std::vector<double>& theta) {
  std::vector<std::string> sets = s.stands[stand].set;
  for (std::size_t p = 0; p < s.parameters.size(); ++p) {
    const auto& on = s.parameters[p].stands;
    if (std::find(on.begin(), on.end(), stand) == on.end()) continue;
    sets.push_back(s.parameters[p].key + "=" + num17(theta[p]));
    for (const auto& k : s.parameters[p].tied) sets.push_back(k + "=" + num17(theta[p]));
  }
  return sets;
}

namespace {

/// Parameter values scaled to [0, 1] over their bounds (what the optimiser and the quadratic
/// fit work in).
std::vector<double> to_unit(const CalibrationSpec& s, const std::vector<double>& theta) {
  std::vector<double> u(theta.size());
  for (std::size_t p = 0; p < theta.size(); ++p) u[p] = (theta[p] - s.parameters[p].lo) / (s.parameters[p].hi - s.parameters[p].lo);
  return u;
}

struct Evaluation {
  std::vector<double> theta;
  std::string phase;                                  // fit, scan, grid
  std::vector<std::vector<double>> y;                 // per replicate, scalar targets
  std::vector<std::vector<std::pair<std::vector<double>, std::vector<double>>>> curves; // per replicate
  double objective = 0, objective_sd = 0;
  std::vector<double> y_mean, y_sd;
  bool failed = false;
};

class Calibrator {
public:
  Calibrator(const CalibrationSpec& s, const CalibrateOptions& o) : s_(s), o_(o) {
    cores_ = o.cores > 0 ? o.cores : s.cores;
    stand_wall_s_.assign(s.stands.size(), 0.0);
    for (const auto& t : s.targets) nscalar_ += t.curve_file.empty() ? 1 : 0;
    out_ = fs::absolute(o.out.empty() ? fs::path("rubble-out") / (s.profile == "full" ? s.name : s.name + "-" + s.profile)
                                      : fs::path(o.out));
    fs::create_directories(out_ / "evals");
    load_cache();
  }

  [[nodiscard]] const fs::path& out() const { return out_; }
  [[nodiscard]] bool stopped() const { return stopped_; }
  [[nodiscard]] bool failed() const { return failed_; }
  std::vector<Evaluation> evals;
  json presearch_info; ///< a presearch on some stands only (its own folder): what it ran and found

  /// Evaluates a batch of parameter vectors (cached ones are not run again); returns their
  /// indices in `evals`.
  std::vector<std::size_t> evaluate(const std::vector<std::vector<double>>& batch, const std::string& phase) {
    std::vector<std::size_t> idx;
    struct Job {
      std::size_t eval, stand;
      int rep;
    };
    std::vector<Job> jobs;
    for (const auto& th : batch) {
      const std::string key = key_of(th);
      auto it = cache_.find(key);
      if (it != cache_.end()) {
        idx.push_back(it->second);
        continue;
      }
      Evaluation e;
      e.theta = th;
      e.phase = phase;
      e.y.assign(static_cast<std::size_t>(s_.replicates), std::vector<double>(nscalar_, 0.0));
      e.curves.assign(static_cast<std::size_t>(s_.replicates),
                      std::vector<std::pair<std::vector<double>, std::vector<double>>>(s_.targets.size() - nscalar_));
      evals.push_back(std::move(e));
      const std::size_t k = evals.size() - 1;
      cache_[key] = k;
      idx.push_back(k);
      for (std::size_t st = 0; st < s_.stands.size(); ++st)
        for (int r = 0; r < runs_of(st); ++r) jobs.push_back({k, st, r});
    }
    // longest first (the stands' wall time as measured so far; before any is measured, the
    // replicated stands, usually the large ones, before those run once an evaluation), so
    // that the short runs fill the cores at the end of a batch
    std::stable_sort(jobs.begin(), jobs.end(), [&](const Job& a, const Job& b) { return expected_s(a.stand) > expected_s(b.stand); });
    // the runs, one thread each, up to `cores` at a time; an evaluation on its own (an
    // optimiser's step) starts all its runs at once, up to three a core, and the system shares
    // the cores among them: its wall time is then its runs' total over the cores instead of
    // whole rounds of `cores` runs (measured on 2 cores: three pours and two inclines of stage 1
    // in 60 s instead of 80 s)
    const bool one_eval = std::all_of(jobs.begin(), jobs.end(), [&](const Job& j) { return j.eval == jobs.front().eval; });
    const std::size_t limit =
        one_eval ? std::min(jobs.size(), static_cast<std::size_t>(3 * cores_)) : static_cast<std::size_t>(cores_);
    std::size_t next = 0;
    std::map<pid_t, std::pair<Job, std::chrono::steady_clock::time_point>> running;
    std::vector<std::size_t> touched;
    while (next < jobs.size() || !running.empty()) {
      if (o_.stop && o_.stop->load() && !stopped_) {
        stopped_ = true;
        for (const auto& [pid, j] : running) ::kill(pid, SIGTERM);
      }
      while (!stopped_ && running.size() < limit && next < jobs.size()) {
        const Job j = jobs[next++];
        const fs::path dir = run_dir(j.eval, j.stand, j.rep);
        fs::create_directories(dir);
        // one thread a run: a run given the cores that look free here would spin against
        // whatever else shares the machine (measured: a one-particle incline with 2 threads beside
        // another calibration ran for minutes instead of seconds)
        running[launch(o_.exe, args(j.eval, j.stand, j.rep), (dir / "log.txt").string())] = {j, std::chrono::steady_clock::now()};
      }
      if (running.empty()) break;
      int st = 0;
      const pid_t pid = ::waitpid(-1, &st, 0);
      if (pid < 0) break;
      auto it = running.find(pid);
      if (it == running.end()) continue;
      const Job j = it->second.first;
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.second).count();
      running.erase(it);
      const int code = exit_code(st);
      if (code != 0) {
        if (code != 130 && !stopped_) {
          fmt::print(stderr, "calibration: run {} failed (exit {}); its log: {}\n", run_dir(j.eval, j.stand, j.rep).string(), code,
                     (run_dir(j.eval, j.stand, j.rep) / "log.txt").string());
          failed_ = true;
        }
        evals[j.eval].failed = true;
        continue;
      }
      read_run(j.eval, j.stand, j.rep);
      touched.push_back(j.eval);
      stand_wall_s_[j.stand] = took;
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (std::size_t k : touched)
      if (!evals[k].failed) {
        finish(evals[k]);
        append_cache(evals[k]);
        if (!o_.quiet) print_eval(k);
      }
    return idx;
  }

  [[nodiscard]] double noise(const Evaluation& e) const {
    // what the sampling error of the replicate means and the targets' own uncertainty make
    // of the objective: differences below it are noise
    double d = 0;
    std::size_t ks = 0;
    const double R = static_cast<double>(s_.replicates);
    for (const auto& t : s_.targets) {
      if (!t.curve_file.empty()) {
        double ymax = 0;
        for (double v : t.cy) ymax = std::max(ymax, std::fabs(v));
        const double scale = s_.objective == "relative" ? std::max(ymax, 1e-300) : t.uncertainty;
        if (t.uncertainty > 0) d += t.weight * (t.uncertainty / scale) * (t.uncertainty / scale);
        continue;
      }
      const double scale = s_.objective == "relative" ? std::fabs(t.value) : t.uncertainty;
      const double se = R > 1 ? e.y_sd[ks] / std::sqrt(R) : 0.0;
      d += t.weight * (se * se + t.uncertainty * t.uncertainty) / (scale * scale);
      ++ks;
    }
    if (R > 1) d += e.objective_sd / std::sqrt(R) * (s_.targets.size() > ks ? 1.0 : 0.0);
    return std::max(d, 1e-12);
  }

  void write_outputs(std::size_t best, const std::vector<std::array<double, 3>>& ranges, double delta, double wall,
                     const QuadraticProfile& prof) const {
    // evaluations.csv
    std::string csv = "eval,phase";
    for (const auto& p : s_.parameters) csv += "," + p.name;
    csv += ",objective,objective_sd";
    for (const auto& t : s_.targets)
      if (t.curve_file.empty()) csv += "," + t.name + "," + t.name + "_sd";
    csv += "\n";
    for (std::size_t k = 0; k < evals.size(); ++k) {
      const Evaluation& e = evals[k];
      if (e.failed) continue;
      csv += fmt::format("{},{}", k, e.phase);
      // append(), not "," + s: GCC 12 warns falsely (-Wrestrict) on a literal plus a temporary
      for (double v : e.theta) csv.append(",").append(num17(v));
      csv.append(",").append(num17(e.objective)).append(",").append(num17(e.objective_sd));
      for (std::size_t q = 0; q < e.y_mean.size(); ++q)
        csv.append(",").append(num17(e.y_mean[q])).append(",").append(num17(e.y_sd[q]));
      csv += "\n";
    }
    write_file_atomic((out_ / "evaluations.csv").string(), csv);
    // calibration.json
    const Evaluation& b = evals[best];
    json j;
    j["name"] = s_.name;
    j["file"] = fs::absolute(s_.file).lexically_normal().string();
    j["stand"] = s_.stands[0].file;
    json stj = json::array();
    for (const auto& st : s_.stands) stj.push_back({{"name", st.name}, {"file", st.file}, {"set", st.set}, {"runs", st.replicates > 0 ? st.replicates : s_.replicates}});
    j["stands"] = stj;
    j["profile"] = s_.profile;
    j["method"] = s_.method;
    j["objective_form"] = s_.objective;
    j["replicates"] = s_.replicates;
    j["seeds"] = {s_.seed, s_.seed + static_cast<std::uint64_t>(s_.replicates) - 1};
    json params = json::array(), bestj = json::object();
    for (std::size_t p = 0; p < s_.parameters.size(); ++p) {
      const auto& cp = s_.parameters[p];
      json on = json::array();
      for (std::size_t k : cp.stands) on.push_back(s_.stands[k].name);
      params.push_back({{"name", cp.name}, {"key", cp.key}, {"tied", cp.tied}, {"bounds", {cp.lo, cp.hi}}, {"start", cp.start},
                        {"stands", on}});
      bestj[cp.name] = {{"value", b.theta[p]}, {"uncertainty", ranges[p][2]}, {"lower", ranges[p][0]}, {"upper", ranges[p][1]},
                        {"reaches_bound", ranges[p][0] <= cp.lo || ranges[p][1] >= cp.hi}};
    }
    j["parameters"] = params;
    j["best"] = bestj;
    j["objective"] = b.objective;
    j["noise"] = delta;
    j["evaluations"] = evals.size();
    json tj = json::array();
    std::size_t ks = 0;
    for (const auto& t : s_.targets) {
      if (!t.curve_file.empty()) {
        tj.push_back({{"name", t.name}, {"stand", s_.stands[t.stand].name}, {"curve", t.curve_file}});
        continue;
      }
      tj.push_back({{"name", t.name}, {"stand", s_.stands[t.stand].name}, {"summary", t.summary}, {"measured", t.value}, {"uncertainty", t.uncertainty},
                    {"simulated", b.y_mean[ks]}, {"simulated_sd", b.y_sd[ks]}});
      ++ks;
    }
    j["targets"] = tj;
    j["uncertainty_rule"] = "the larger of: half the range of each parameter, scanned from the best with the others "
                            "fixed, within which the objective stays below best + noise; and the extent along the "
                            "parameter, the others free, of the region below best + noise of a quadratic fitted to the "
                            "evaluations nearest the best (noise: the objective that the replicates' standard error and "
                            "the targets' uncertainties alone make, or twice the fit's rms residual when that is "
                            "larger). No minimum of the quadratic: the whole range";
    json pj = {{"ok", prof.ok}, {"points", prof.points}, {"rms_residual", prof.rms_residual}, {"noise", prof.noise}};
    if (!prof.ok) pj["note"] = prof.note;
    if (prof.ok) {
      json hw = json::object(), corr = json::object(), mn = json::object();
      for (std::size_t p = 0; p < s_.parameters.size(); ++p) {
        const auto& cp = s_.parameters[p];
        hw[cp.name] = prof.half_width[p] * (cp.hi - cp.lo);
        mn[cp.name] = cp.lo + prof.minimum[p] * (cp.hi - cp.lo);
        for (std::size_t r = 0; r < s_.parameters.size(); ++r)
          if (r != p) corr[cp.name + "," + s_.parameters[r].name] = prof.correlation[p][r];
      }
      pj["half_width"] = hw;
      pj["model_minimum"] = mn;
      pj["correlation"] = corr;
    }
    j["quadratic"] = pj;
    j["wall_time_s"] = wall;
    if (!presearch_info.is_null()) j["presearch"] = presearch_info;
    write_file_atomic((out_ / "calibration.json").string(), j.dump(2) + "\n");
    // calibrated.yaml: the stand's material library at the best parameters
    // from the first stand (with several, the parameters set in it)
    const Scenario sc = load_scenario(s_.stands[0].file, overrides_at(s_, 0, b.theta));
    std::string y = fmt::format("# Calibrated by `rubble calibrate {}` ({} evaluations, objective {:.4g}).\n"
                                "# The stand's whole material table at the best parameters; include it from a scenario:\n"
                                "#   materials: {{include: calibrated.yaml}}\n",
                                s_.file, evals.size(), b.objective);
    for (std::size_t p = 0; p < s_.parameters.size(); ++p)
      y += fmt::format("#   {} ({}) = {:.6g} +- {:.3g}\n", s_.parameters[p].name, s_.parameters[p].key, b.theta[p], ranges[p][2]);
    y += fmt::format("source: rubble calibrate {}\nmaterials:\n", s_.name);
    for (const auto& m : sc.materials.materials())
      y += fmt::format("  - {{name: {}, youngs_modulus: {} Pa, poisson_ratio: {}, density: {} kg/m3}}\n", m.name,
                       num17(m.youngs_modulus), num17(m.poisson_ratio), num17(m.density));
    y += "interactions:\n";
    for (MaterialId a = 0; a < sc.materials.size(); ++a)
      for (MaterialId c = a; c < sc.materials.size(); ++c) {
        if (!sc.materials.has_pair(a, c)) continue;
        const auto& pc = sc.materials.pair(a, c);
        y += fmt::format("  - {{materials: [{}, {}], restitution: {}, sliding_friction: {}, rolling_friction: {}}}\n",
                         sc.materials[a].name, sc.materials[c].name, num17(pc.restitution), num17(pc.sliding_friction),
                         num17(pc.rolling_friction));
      }
    write_file_atomic((out_ / "calibrated.yaml").string(), y);
  }

private:
  [[nodiscard]] std::string key_of(const std::vector<double>& th) const {
    std::string k;
    for (double v : th) k += num17(v) + ";";
    return k;
  }
  /// What the runs of an evaluation depend on besides the parameters: the stands, their
  /// overrides, the seeds and the targets read (a cached evaluation made otherwise is not reused;
  /// target values and the objective's form may change, the objective is recomputed).
  [[nodiscard]] std::string runs_key() const {
    std::string k = fmt::format("seed {} replicates {}", s_.seed, s_.replicates);
    for (const auto& st : s_.stands) {
      k += fmt::format("|{} {} {}", st.name, st.file, st.replicates);
      for (const auto& o : st.set) k += ";" + o;
    }
    for (const auto& p : s_.parameters) k += "|" + p.key;
    for (const auto& t : s_.targets) k += "|" + t.summary + t.output + t.curve_x + t.curve_y;
    return k;
  }
  /// Runs of a stand per evaluation: the calibration's replicates, or 1 for a stand without randomness.
  [[nodiscard]] int runs_of(std::size_t stand) const {
    return s_.stands[stand].replicates > 0 ? s_.stands[stand].replicates : s_.replicates;
  }
  [[nodiscard]] fs::path run_dir(std::size_t eval, std::size_t stand, int rep) const {
    if (s_.stands.size() == 1) return out_ / "evals" / fmt::format("e{:04d}-r{}", eval, rep + 1);
    return out_ / "evals" / fmt::format("e{:04d}-{}-r{}", eval, s_.stands[stand].name, rep + 1);
  }
  [[nodiscard]] std::vector<std::string> args(std::size_t eval, std::size_t stand, int rep) const {
    std::vector<std::string> a = {"run", s_.stands[stand].file, "--out", run_dir(eval, stand, rep).string(), "--seed",
                                  std::to_string(s_.seed + static_cast<std::uint64_t>(rep)), "--threads", "1",
                                  "--set", "output.plots=false", "--set", "output.vtk=false"};
    for (const auto& o : overrides_at(s_, stand, evals[eval].theta)) {
      a.push_back("--set");
      a.push_back(o);
    }
    return a;
  }
  /// Reads the targets of one stand from one run; a stand run once an evaluation gives every replicate its values.
  void read_run(std::size_t eval, std::size_t stand, int rep) {
    Evaluation& e = evals[eval];
    const fs::path dir = run_dir(eval, stand, rep);
    json sm;
    try {
      sm = json::parse(read_text((dir / "summary.json").string()));
    } catch (const std::exception&) {
      e.failed = true;
      failed_ = true;
      return;
    }
    const bool once = runs_of(stand) == 1 && s_.replicates > 1;
    std::size_t ks = 0, kc = 0;
    for (const auto& t : s_.targets) {
      const bool scalar = t.curve_file.empty();
      const std::size_t slot = scalar ? ks++ : kc++;
      if (t.stand != stand) continue;
      if (scalar) {
        const auto v = json_path(sm, t.summary);
        if (!v) {
          fmt::print(stderr, "calibration: {}: summary.json has no number at '{}' (target '{}')\n", dir.string(), t.summary, t.name);
          e.failed = true;
          failed_ = true;
          return;
        }
        for (std::size_t r = 0; r < e.y.size(); ++r)
          if (once || r == static_cast<std::size_t>(rep)) e.y[r][slot] = *v;
      } else {
        try {
          auto c = read_curve((dir / t.output).string(), t.curve_x, t.curve_y);
          // sort by x for interpolation
          std::vector<std::size_t> o(c.first.size());
          std::iota(o.begin(), o.end(), std::size_t{0});
          std::stable_sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return c.first[a] < c.first[b]; });
          std::vector<double> xs, ys;
          for (std::size_t i : o) {
            xs.push_back(c.first[i]);
            ys.push_back(c.second[i]);
          }
          for (std::size_t r = 0; r < e.curves.size(); ++r)
            if (once || r == static_cast<std::size_t>(rep)) e.curves[r][slot] = {xs, ys};
        } catch (const InputError& err) {
          fmt::print(stderr, "calibration: {}\n", err.what());
          e.failed = true;
          failed_ = true;
          return;
        }
      }
    }
  }
  void finish(Evaluation& e) const {
    const std::size_t R = e.y.size(), ns = e.y.empty() ? 0 : e.y[0].size();
    e.y_mean.assign(ns, 0.0);
    e.y_sd.assign(ns, 0.0);
    for (std::size_t q = 0; q < ns; ++q) {
      for (std::size_t r = 0; r < R; ++r) e.y_mean[q] += e.y[r][q] / static_cast<double>(R);
      if (R > 1) {
        double ss = 0;
        for (std::size_t r = 0; r < R; ++r) ss += (e.y[r][q] - e.y_mean[q]) * (e.y[r][q] - e.y_mean[q]);
        e.y_sd[q] = std::sqrt(ss / static_cast<double>(R - 1));
      }
    }
    // the mean curve: replicate curves on the first replicate's x
    std::vector<std::pair<std::vector<double>, std::vector<double>>> mc;
    if (R > 0)
      for (std::size_t c = 0; c < e.curves[0].size(); ++c) {
        auto m = e.curves[0][c];
        for (std::size_t i = 0; i < m.first.size(); ++i) {
          double sum = 0;
          for (std::size_t r = 0; r < R; ++r) sum += interp(e.curves[r][c].first, e.curves[r][c].second, m.first[i]);
          m.second[i] = sum / static_cast<double>(R);
        }
        mc.push_back(std::move(m));
      }
    e.objective = calibration_objective(s_, e.y_mean, mc);
    if (R > 1) {
      std::vector<double> per;
      for (std::size_t r = 0; r < R; ++r) per.push_back(calibration_objective(s_, e.y[r], e.curves[r]));
      const double m = std::accumulate(per.begin(), per.end(), 0.0) / static_cast<double>(R);
      double ss = 0;
      for (double v : per) ss += (v - m) * (v - m);
      e.objective_sd = std::sqrt(ss / static_cast<double>(R - 1));
    }
  }
  void print_eval(std::size_t k) const {
    const Evaluation& e = evals[k];
    std::string p;
    for (std::size_t q = 0; q < e.theta.size(); ++q) p += fmt::format(" {}={:.4g}", s_.parameters[q].name, e.theta[q]);
    fmt::print("eval {:3d} ({}):{}  objective {:.4g}\n", k, e.phase, p, e.objective);
    std::fflush(stdout);
  }
  void load_cache() {
    std::ifstream in(out_ / "evaluations.jsonl");
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        const json j = json::parse(line);
        Evaluation e;
        e.theta = j.at("theta").get<std::vector<double>>();
        e.phase = j.at("phase").get<std::string>();
        e.y = j.at("y").get<std::vector<std::vector<double>>>();
        e.curves = j.at("curves").get<decltype(e.curves)>();
        e.objective = j.at("objective").get<double>();
        e.objective_sd = j.at("objective_sd").get<double>();
        e.y_mean = j.at("y_mean").get<std::vector<double>>();
        e.y_sd = j.at("y_sd").get<std::vector<double>>();
        if (e.theta.size() != s_.parameters.size() || static_cast<int>(e.y.size()) != s_.replicates) continue;
        // runs made otherwise (other stands, overrides, seeds) are not this calibration's
        if (!j.contains("runs") || j.at("runs").get<std::string>() != runs_key()) continue;
        bool fits = true;
        for (std::size_t r = 0; r < e.y.size(); ++r)
          fits = fits && e.y[r].size() == nscalar_ && e.curves[r].size() == s_.targets.size() - nscalar_;
        if (!fits) continue;
        finish(e); // the objective from the stored readings, for this file's targets and objective
        evals.push_back(std::move(e));
        cache_[key_of(evals.back().theta)] = evals.size() - 1;
      } catch (const std::exception&) {
        // a torn last line from an interruption: that evaluation is simply run again
      }
    }
    if (!evals.empty() && !o_.quiet) fmt::print("calibration {}: {} evaluations reused from {}\n", s_.name, evals.size(), out_.string());
  }
  void append_cache(const Evaluation& e) const {
    const json j = {{"theta", e.theta}, {"phase", e.phase}, {"y", e.y}, {"curves", e.curves}, {"objective", e.objective},
                    {"objective_sd", e.objective_sd}, {"y_mean", e.y_mean}, {"y_sd", e.y_sd}, {"runs", runs_key()}};
    std::ofstream(out_ / "evaluations.jsonl", std::ios::app) << j.dump() << "\n";
  }

  const CalibrationSpec& s_;
  const CalibrateOptions& o_;
  fs::path out_;
  int cores_ = 1;
  std::vector<double> stand_wall_s_; ///< the last run's wall time of each stand [s]; 0: none yet

  /// What a run of the stand is expected to take, for ordering only: its last run's wall time;
  /// before one is known, a replicated stand counts as longer than one run once an evaluation.
  [[nodiscard]] double expected_s(std::size_t stand) const {
    if (stand_wall_s_[stand] > 0) return stand_wall_s_[stand];
    return s_.stands[stand].replicates > 0 ? -2.0 : -1.0;
  }
  std::size_t nscalar_ = 0; // scalar targets (the others are curves)
  std::map<std::string, std::size_t> cache_;
  bool stopped_ = false, failed_ = false;
};

struct NloptData {
  Calibrator* cal;
  const CalibrationSpec* spec;
};

double nlopt_objective(const std::vector<double>& u, std::vector<double>& /*grad*/, void* data) {
  auto* d = static_cast<NloptData*>(data);
  std::vector<double> th(u.size());
  for (std::size_t p = 0; p < u.size(); ++p) {
    const auto& cp = d->spec->parameters[p];
    th[p] = std::clamp(cp.lo + u[p] * (cp.hi - cp.lo), cp.lo, cp.hi);
  }
  const auto idx = d->cal->evaluate({th}, "fit");
  if (d->cal->stopped()) throw nlopt::forced_stop();
  const Evaluation& e = d->cal->evals[idx[0]];
  if (e.failed) throw nlopt::forced_stop();
  return e.objective;
}

} // namespace

int run_calibration(const CalibrationSpec& spec, const CalibrateOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Calibrator cal(spec, opt);
  const std::size_t n = spec.parameters.size();
  if (!opt.quiet)
    fmt::print("calibration {} ({} profile): {} parameter(s), {} target(s), {} replicate(s) an evaluation, method {}; folder {}\n",
               spec.name, spec.profile, n, spec.targets.size(), spec.replicates, spec.method, cal.out().string());
  // every combination of `points` values a parameter, bounds included; a parameter that none
  // of the stands of `on` sets stays at its start
  auto grid_of = [&](int points, const CalibrationSpec& on) {
    std::vector<std::vector<double>> batch;
    std::vector<std::size_t> k(n, 0);
    std::vector<bool> active(n);
    for (std::size_t p = 0; p < n; ++p) active[p] = !on.parameters[p].stands.empty();
    while (true) {
      std::vector<double> th(n);
      for (std::size_t p = 0; p < n; ++p) {
        const auto& cp = spec.parameters[p];
        th[p] = active[p] ? cp.lo + (cp.hi - cp.lo) * static_cast<double>(k[p]) / static_cast<double>(points - 1) : cp.start;
      }
      batch.push_back(th);
      std::size_t p = 0;
      while (p < n && (!active[p] || ++k[p] == static_cast<std::size_t>(points))) k[p++] = 0;
      if (p == n) break;
    }
    return batch;
  };
  if (spec.method == "grid") {
    cal.evaluate(grid_of(spec.grid, spec), "grid");
  } else {
    const nlopt::algorithm alg = spec.method == "neldermead" ? nlopt::LN_NELDERMEAD
                                 : spec.method == "cobyla"   ? nlopt::LN_COBYLA
                                 : n >= 2                    ? nlopt::LN_BOBYQA
                                                             : nlopt::LN_COBYLA; // BOBYQA needs two or more
    nlopt::opt o(alg, static_cast<unsigned>(n));
    o.set_lower_bounds(std::vector<double>(n, 0.0));
    o.set_upper_bounds(std::vector<double>(n, 1.0));
    NloptData data{&cal, &spec};
    o.set_min_objective(nlopt_objective, &data);
    o.set_maxeval(spec.budget);
    o.set_initial_step(std::vector<double>(n, 0.2));
    o.set_xtol_abs(spec.tolerance);
    std::vector<double> start(n);
    for (std::size_t p = 0; p < n; ++p) start[p] = spec.parameters[p].start;
    std::vector<double> u = to_unit(spec, start);
    // a coarse grid first (its runs in parallel): the optimiser starts from its best point, so a
    // start on a plateau (a rolling friction above the sliding one, which the incline cannot see)
    // does not hold it there
    // `presearch_stands`: the grid on some stands only (its own calibrator, folder presearch/,
    // resumed like the fit), whose objective is that of their targets
    if (spec.presearch >= 2) {
      const CalibrationSpec sub = presearch_spec(spec);
      std::optional<Calibrator> own;
      CalibrateOptions so = opt;
      so.out = (cal.out() / "presearch").string();
      if (!spec.presearch_stands.empty()) own.emplace(sub, so);
      Calibrator& pc = own ? *own : cal;
      const auto idx = pc.evaluate(grid_of(spec.presearch, sub), "presearch");
      if (pc.stopped()) return 130;
      std::optional<std::size_t> b;
      for (std::size_t k : idx)
        if (!pc.evals[k].failed && (!b || pc.evals[k].objective < pc.evals[*b].objective)) b = k;
      if (b) u = to_unit(spec, pc.evals[*b].theta);
      if (own) {
        std::vector<std::string> names;
        for (const auto& st : sub.stands) names.push_back(st.name);
        cal.presearch_info = {{"stands", names}, {"evaluations", idx.size()}, {"points", spec.presearch},
                              {"best", b ? json(pc.evals[*b].theta) : json()}, {"best_objective", b ? pc.evals[*b].objective : 0.0},
                              {"folder", so.out}};
        if (!opt.quiet)
          fmt::print("calibration {}: presearch on {} ({} points); the fit starts at its best\n", spec.name,
                     fmt::join(names, ", "), idx.size());
      }
    }
    double f = 0;
    try {
      o.optimize(u, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const std::exception& e) {
      if (!cal.stopped() && !cal.failed()) fmt::print(stderr, "calibration: the optimiser stopped: {}\n", e.what());
    }
  }
  if (cal.stopped()) {
    if (!opt.quiet) fmt::print("stopped; run the same command again to continue (finished evaluations are kept)\n");
    return 130;
  }
  auto best_of = [&]() -> std::optional<std::size_t> {
    std::optional<std::size_t> b;
    for (std::size_t k = 0; k < cal.evals.size(); ++k)
      if (!cal.evals[k].failed && (!b || cal.evals[k].objective < cal.evals[*b].objective)) b = k;
    return b;
  };
  auto first = best_of();
  if (!first) {
    fmt::print(stderr, "calibration {}: no evaluation succeeded\n", spec.name);
    return 1;
  }
  std::size_t best = *first;
  double delta = 0;
  // uncertainty: scan each parameter from the best, the others fixed, until the objective leaves
  // the noise band on each side (the crossing interpolated); a scan that finds a better point
  // moves the best there and scans again (at most three rounds)
  std::vector<std::array<double, 3>> ranges(n);
  for (int round = 0; round < 3; ++round) {
    const Evaluation bestE = cal.evals[best];
    delta = cal.noise(bestE);
    const double limit = bestE.objective + delta;
    for (std::size_t p = 0; p < n; ++p) {
      const auto& cp = spec.parameters[p];
      double side[2] = {cp.lo, cp.hi};
      for (int sgn : {-1, 1}) {
        double last_in = bestE.theta[p], last_j = bestE.objective;
        double edge = sgn < 0 ? cp.lo : cp.hi;
        bool crossed = false;
        if (spec.scan) {
          for (double h : {0.02, 0.05, 0.1, 0.2, 0.4, 1.0}) {
            const double v = std::clamp(bestE.theta[p] + sgn * h * (cp.hi - cp.lo), cp.lo, cp.hi);
            if (v == last_in) break;
            std::vector<double> th = bestE.theta;
            th[p] = v;
            const auto idx = cal.evaluate({th}, "scan");
            if (cal.stopped()) return 130;
            const Evaluation& e = cal.evals[idx[0]];
            if (e.failed) break;
            if (e.objective > limit) {
              // near a minimum the objective grows quadratically: interpolate sqrt(J - J_best)
              // linearly between the last point inside the band and this one
              const double g0 = std::sqrt(std::max(0.0, last_j - bestE.objective));
              const double g1 = std::sqrt(e.objective - bestE.objective), gl = std::sqrt(delta);
              edge = last_in + (v - last_in) * (gl - g0) / std::max(g1 - g0, 1e-300);
              crossed = true;
              break;
            }
            last_in = v;
            last_j = e.objective;
            if (v == cp.lo || v == cp.hi) break;
          }
        } else {
          // without a scan: the range of the evaluated points inside the noise band
          edge = bestE.theta[p];
          for (const auto& e : cal.evals)
            if (!e.failed && e.objective <= limit)
              edge = sgn < 0 ? std::min(edge, e.theta[p]) : std::max(edge, e.theta[p]);
          crossed = true;
        }
        if (!crossed) edge = sgn < 0 ? std::max(cp.lo, last_in) : std::min(cp.hi, last_in);
        side[sgn < 0 ? 0 : 1] = edge;
      }
      ranges[p] = {side[0], side[1], 0.5 * (side[1] - side[0])};
    }
    const std::size_t b2 = *best_of();
    if (b2 == best || !spec.scan) break;
    if (!opt.quiet) fmt::print("calibration {}: the scan found a better point; scanning around it\n", spec.name);
    best = b2;
  }
  const Evaluation bestE = cal.evals[best];
  // the confidence region with the parameters' correlation: a quadratic through the evaluated
  // points nearest the best (in the parameters scaled to [0, 1]); its profile half-width sees a
  // valley that the one-at-a-time scan does not. The reported uncertainty is the larger of the two;
  // a fit without a minimum means the targets do not determine the parameters: the whole range.
  QuadraticProfile prof;
  {
    std::vector<std::vector<double>> pts;
    std::vector<double> fs;
    for (const auto& e : cal.evals) {
      if (e.failed) continue;
      pts.push_back(to_unit(spec, e.theta));
      fs.push_back(e.objective);
    }
    const std::vector<double> centre = to_unit(spec, bestE.theta);
    const std::size_t ncoef = 1 + n + n * (n + 1) / 2;
    // (a chaotic stand, a pour that jams now and then, scatters the objective about the fit by
    // more than the targets' uncertainties say; the fit then draws its region for that scatter)
    prof = fit_quadratic_profile(pts, fs, centre, delta, 3 * ncoef);
    for (std::size_t p = 0; p < n; ++p) {
      const auto& cp = spec.parameters[p];
      if (prof.ok) {
        const double h = prof.half_width[p] * (cp.hi - cp.lo);
        if (h > ranges[p][2]) ranges[p] = {std::max(cp.lo, bestE.theta[p] - h), std::min(cp.hi, bestE.theta[p] + h), h};
      } else if (prof.no_minimum) {
        ranges[p] = {cp.lo, cp.hi, 0.5 * (cp.hi - cp.lo)};
      }
    }
    if (!prof.ok && !opt.quiet) fmt::print("calibration {}: quadratic fit: {}\n", spec.name, prof.note);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cal.write_outputs(best, ranges, delta, wall, prof);
  if (!opt.plot_script.empty() && fs::exists(opt.plot_script)) {
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}'", opt.plot_script, cal.out().string());
    if (std::system(cmd.c_str()) != 0 && !opt.quiet) fmt::print(stderr, "warning: the calibration plot failed\n");
  }
  if (!opt.quiet) {
    fmt::print("calibration {}: best after {} evaluations (objective {:.4g}, noise {:.3g}):\n", spec.name, cal.evals.size(),
               bestE.objective, delta);
    for (std::size_t p = 0; p < n; ++p)
      fmt::print("  {} = {:.4g} +- {:.3g}   [{}]\n", spec.parameters[p].name, bestE.theta[p], ranges[p][2], spec.parameters[p].key);
    fmt::print("results: {}\n", (cal.out() / "calibration.json").string());
  }
  return cal.failed() ? 1 : 0;
}

} // namespace rubble::study
