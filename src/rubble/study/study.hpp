#pragma once
/// \file
/// A study: many runs of scenarios (variants given as --set overrides, replicates as seeds)
/// run as parallel processes within a core budget, resumable, with one report at the end.
///
/// The study file (YAML; docs/study.md documents every key):
///
///     name: my-study
///     title: What the report is called
///     cores: 2                 # processes x threads_per_run never exceed it
///     threads_per_run: 1
///     scenarios:
///       crusher: {file: hammer-crusher.yaml, set: [..], cost: 10}
///     variants:
///       - {name: reference, scenario: crusher, replicates: 3, seed: 101, label: .., set: [..]}
///     profiles:
///       quick: {replicates: 1, variants: [..], set: {crusher: [..]}}
///     report: {...}            # handed to scripts/study_report.py as JSON
///
/// Runs are planned as (variant, replicate); replicate k uses seed + k - 1 (seed: the variant's,
/// else the scenario file's), the same seeds in
/// every variant (common random numbers: the variants see the same feed sequence, so their
/// difference is not masked by seed noise). Each run is `rubble run` in its own process,
/// in `OUT/runs/<variant>-r<k>/`, with its command recorded in `run.json`: a run whose
/// summary says completed is not repeated; one with a checkpoint continues from it; one
/// whose command changed starts again.
#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rubble/io/yaml_node.hpp"

namespace rubble::study {

struct StudyScenario {
  std::string name;
  std::string file;             ///< absolute or relative to the current directory
  std::vector<std::string> set; ///< overrides of every run of this scenario
  double cost = 0;              ///< relative cost of one run (ordering, ETA); 0: its step count
  std::uint64_t seed = 1;       ///< the scenario file's seed
};

struct StudyVariant {
  std::string name, label, scenario;
  std::vector<std::string> set;
  int replicates = 1;
  std::uint64_t seed = 0; ///< first replicate's seed; 0: the scenario's own
};

struct StudyProfile {
  int max_replicates = 0;                                   ///< 0: no cap
  std::vector<std::string> variants;                        ///< empty: all
  std::map<std::string, std::vector<std::string>> set;      ///< by scenario name
};

struct StudySpec {
  std::string name, title, file, profile = "full";
  int cores = 1, threads_per_run = 1;
  std::vector<StudyScenario> scenarios;
  std::vector<StudyVariant> variants; ///< after the profile's selection
  nlohmann::json report = nlohmann::json::object();
};

struct PlannedRun {
  std::string id;       ///< variant/r<k>
  std::string dir;      ///< runs/<variant>-r<k>, relative to the study folder
  std::string variant, scenario, scenario_file;
  int replicate = 1;
  std::uint64_t seed = 1;
  std::vector<std::string> set; ///< scenario's, profile's, variant's, in that order
  double cost = 1;
  double end_time = 0;          ///< simulated time [s]
};

/// Reads and validates a study file for one profile ("full": the file as written). Every
/// run's scenario is loaded with its overrides, so a bad key or value in any of them is an
/// InputError (file, line, key) before anything runs.
StudySpec load_study(const std::string& path, const std::string& profile = "full");

/// The runs of a study, in a fixed order (variants as written, replicates ascending).
std::vector<PlannedRun> plan_runs(const StudySpec& spec);

struct StudyOptions {
  std::string out;                  ///< study folder; empty: rubble-out/<name>[-<profile>]
  std::string exe;                  ///< the rubble program that runs each run
  std::string report_script;        ///< python script that writes report/; empty: no report
  int cores = 0;                    ///< overrides the file's budget when > 0
  /// MPI ranks a run (> 1: each run is `mpiexec -n ranks --bind-to none rubble run ...`, bitwise
  /// the same on any rank count; a run then takes ranks x threads of the core budget)
  int ranks = 1;
  std::string mpiexec;              ///< the MPI launcher (Open MPI's mpiexec) when ranks > 1
  bool quiet = false;
  bool report_only = false;         ///< do not run anything; write the report of what is there
  const std::atomic<bool>* stop = nullptr; ///< set on SIGINT/SIGTERM
  /// this machine's particle-steps per second on one thread (`rubble check`'s probe bed) as the
  /// study starts, kept in study.json so that a later `rubble check` can scale the runs' wall
  /// times to its own machine; 0: not measured (the one already in study.json stays)
  double probe_rate = 0;
};

/// Runs (or resumes) the study and writes its report. Returns the exit status: 0 when every
/// run completed, 1 if a run failed, 130 when stopped by a signal (runs keep checkpoints).
int run_study(const StudySpec& spec, const StudyOptions& opt);

/// A `set:` entry of a study or calibration file: one or a list of `path.to.key=value`
/// overrides; anything else fails naming the file, line and value.
std::vector<std::string> read_overrides(const YNode& n);

/// The `profiles.<profile>` map of a study or calibration file; InputError listing the
/// profiles the file defines when it has none of that name.
YNode select_profile(const YNode& root, const std::string& file, const std::string& profile);

/// The last "t = a/b s" progress line of a run log, as a fraction a/b (-1 if none).
double progress_from_log(const std::string& text);

} // namespace rubble::study
