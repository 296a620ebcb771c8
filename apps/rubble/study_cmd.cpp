// `rubble study`: a study file's runs as parallel processes, resumable, and its report.
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include <fmt/format.h>

#include "commands.hpp"
#include "rubble/core/error.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/study/calibrate.hpp"
#include "rubble/study/study.hpp"

namespace rubble::app {

namespace fs = std::filesystem;

namespace {
std::atomic<bool> g_study_stop{false};
extern "C" void on_study_signal(int) { g_study_stop.store(true); }

/// This program, whose copies run the study's or calibration's runs, and the folder its
/// helper scripts are installed in.
fs::path self_exe() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the rubble program (/proc/self/exe)");
  return exe;
}

/// The first `name` in a PATH directory that can be run (empty if none).
std::string find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t a = 0;
  while (a <= dirs.size()) {
    const std::size_t b = std::min(dirs.find(':', a), dirs.size());
    const fs::path p = fs::path(dirs.substr(a, b - a)) / name;
    if (b > a && ::access(p.c_str(), X_OK) == 0) return p.string();
    a = b + 1;
  }
  return {};
}

/// Ctrl-C and SIGTERM stop the runs at their next step with a checkpoint.
void stop_on_signals() {
  std::signal(SIGINT, on_study_signal);
  std::signal(SIGTERM, on_study_signal);
}
} // namespace

int run_study_file(const StudyCliOptions& o) {
  const study::StudySpec spec = study::load_study(o.file, o.profile);
  const fs::path exe = self_exe();
  study::StudyOptions so;
  so.out = o.out;
  so.exe = exe.string();
  so.report_script = (exe.parent_path() / "rubble_study_report.py").string();
  so.cores = o.cores;
  so.ranks = o.ranks;
  if (o.ranks > 1) { // Open MPI's launcher, from PATH
    so.mpiexec = find_in_path("mpiexec");
    if (so.mpiexec.empty())
      throw InputError(fmt::format("--ranks {}: no mpiexec on PATH (Debian: openmpi-bin)", o.ranks));
  }
  so.quiet = o.quiet;
  so.report_only = o.report_only;
  // this machine's speed as the study starts (measured_rate), for a later `rubble check`
  if (!o.report_only) {
    const auto runs = study::plan_runs(spec);
    if (!runs.empty()) so.probe_rate = measured_rate(load_scenario(runs.front().scenario_file, runs.front().set));
  }
  so.stop = &g_study_stop;
  stop_on_signals();
  return study::run_study(spec, so);
}

int run_calibrate_file(const CalibrateCliOptions& o) {
  const study::CalibrationSpec spec = study::load_calibration(o.file, o.profile);
  const fs::path exe = self_exe();
  study::CalibrateOptions co;
  co.out = o.out;
  co.exe = exe.string();
  co.plot_script = (exe.parent_path() / "rubble_calibration_plot.py").string();
  co.cores = o.cores;
  co.quiet = o.quiet;
  co.stop = &g_study_stop;
  stop_on_signals();
  return study::run_calibration(spec, co);
}

} // namespace rubble::app
