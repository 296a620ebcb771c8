#pragma once
/// \file
/// `rubble calibrate CAL.yaml`: fit scenario parameters (friction, stiffness, density,
/// restitution) of a calibration stand to measured targets. docs/calibration.md documents the
/// file; in short:
///
///     stand: pouring-stand.yaml            # the scenario every evaluation runs
///     set: ["feed.0.lithology={dolomite: 1}"]
///     # or several: stands: [{name: pour, file: pouring-stand.yaml, set: [...]},
///     #                      {name: incline, file: inclined-plane.yaml, replicates: 1}]
///     # (then each target names its `stand:`, and a parameter may be limited to `stands: [..]`)
///     parameters:                          # scenario key paths, with bounds; `tied` keys take the same value
///       - {name: mu_s, key: interactions.0.sliding_friction, bounds: [0.1, 0.9], start: 0.3}
///     targets:                             # a figure of the run's summary.json, or a curve
///       - {name: poured, summary: measurements.lower.mass_kg, value: 2.6, uncertainty: 0.05}
///       - {name: force, curve: {file: measured.csv, x: displacement_m, y: force_N}, output: press.csv}
///     objective: relative                  # or `uncertainty`: residuals over each target's uncertainty
///     replicates: 3                        # seeds seed .. seed + 2, the same in every evaluation
///     method: bobyqa                       # neldermead, cobyla (NLopt) or grid
///     budget: 30                           # evaluations of the optimiser; grid: `grid` points a parameter
///     tolerance: 0.004                     # the optimiser stops at steps below this fraction of a range (1e-3)
///     cores: 2
///     profiles: {quick: {...}}
///
/// Each evaluation runs the stand once per replicate (in parallel, one thread each) with the
/// parameters as --set overrides, and reads the targets from the runs. Every replicate of every
/// evaluation uses the same seeds (common random numbers), so the optimiser sees a smooth
/// function of the parameters. Evaluations are kept in `evaluations.jsonl`; a calibration
/// started again reuses them (the optimiser's path is deterministic, so it replays to where it
/// stopped and goes on).
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace rubble::study {

/// A scenario that every evaluation runs. A calibration has one (`stand:`, `set:`) or several
/// (`stands:`), so that one fit uses targets from different stands (the inclined plane's onset
/// and the pouring stand's mass, which together separate rolling from sliding friction).
struct CalStand {
  std::string name, file;
  std::vector<std::string> set; ///< overrides of this stand, for every evaluation
  int replicates = 0;           ///< runs per evaluation; 0: the calibration's (1 for a stand without randomness)
};

struct CalParameter {
  std::string name, key;
  std::vector<std::string> tied;   ///< further keys set to the same value
  std::vector<std::size_t> stands; ///< the stands it is set in (default: all)
  double lo = 0, hi = 1, start = 0.5;
};

struct CalTarget {
  std::string name;
  std::size_t stand = 0;         ///< which stand's run it is read from
  std::string summary;           ///< dotted path into summary.json ("" for a curve)
  double value = 0;              ///< the measured value
  double uncertainty = 0;        ///< of the measurement (same units); 0: not given
  double weight = 1;
  // a curve: measured points (x, y) against a CSV the run writes
  std::string curve_file, curve_x, curve_y, output;
  std::vector<double> cx, cy;
};

struct CalibrationSpec {
  std::string name, file, profile = "full";
  std::vector<CalStand> stands;
  std::vector<CalParameter> parameters;
  std::vector<CalTarget> targets;
  std::string objective = "relative"; ///< relative | uncertainty
  std::string method = "bobyqa";      ///< bobyqa | neldermead | cobyla | grid
  int replicates = 1, budget = 20, grid = 5, cores = 1;
  double tolerance = 1e-3;            ///< the optimiser's smallest step, a fraction of each parameter's range
  int presearch = 0;                  ///< >= 2: a grid of this many points a parameter first; the optimiser starts at its best
  /// the stands the presearch runs (indices into `stands`); empty: all. Cheap, precise stands
  /// (the inclines) place the optimiser; the fit then runs every stand.
  std::vector<std::size_t> presearch_stands;
  std::uint64_t seed = 1;
  bool scan = true;                   ///< after the fit, scan each parameter for its uncertainty
};

/// Reads and validates a calibration file (exit-2 errors with file, line and key): every stand
/// loads, every parameter's key exists in each stand it is set in, bounds are ordered and valid
/// for the scenario (the stand loads at both bounds), every target has a value (or a readable
/// curve) and names an existing stand.
CalibrationSpec load_calibration(const std::string& path, const std::string& profile = "full");
/// The calibration the presearch runs: only `presearch_stands` and the targets read from them
/// (the spec itself when it names none).
CalibrationSpec presearch_spec(const CalibrationSpec& s);

struct CalibrateOptions {
  std::string out;          ///< folder; empty: rubble-out/<name>[-<profile>]
  std::string exe;          ///< the rubble program
  std::string plot_script;  ///< calibration plot (python); empty: none
  int cores = 0;            ///< overrides the file's when > 0
  bool quiet = false;
  const std::atomic<bool>* stop = nullptr;
};

/// A stand's overrides, then every parameter set in it (and its tied keys) at `theta`: what one
/// run of an evaluation sets, what calibrated.yaml is made from, and what `rubble check` sets
/// up at the start values.
std::vector<std::string> overrides_at(const CalibrationSpec& s, std::size_t stand, const std::vector<double>& theta);

/// Runs (or resumes) the calibration; writes calibration.json, evaluations.csv, calibrated.yaml
/// and the plot. 0 on success, 1 if a run failed, 130 when stopped.
int run_calibration(const CalibrationSpec& spec, const CalibrateOptions& opt);

/// The objective of simulated target values y against the targets: the sum over targets of
/// weight * ((y - value) / scale)^2, scale = |value| (relative) or the uncertainty; a curve
/// contributes the mean over its points, scaled by the largest |y| of the measured curve
/// (relative) or its uncertainty. `y` holds one value per scalar target; `curves` one
/// simulated curve (x, y) per curve target, in target order.
double calibration_objective(const CalibrationSpec& spec, const std::vector<double>& y,
                             const std::vector<std::pair<std::vector<double>, std::vector<double>>>& curves);

} // namespace rubble::study
