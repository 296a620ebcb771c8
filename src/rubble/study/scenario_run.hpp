#pragma once
/// \file
/// Runs a whole scenario: builds the simulation, feeds, removes through sinks, records the
/// product and the mass balance, writes outputs and checkpoints, reports progress.
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rubble/analysis/measurements.hpp"
#include "rubble/breakage/breakage_model.hpp"
#include "rubble/feed/feeder.hpp"
#include "rubble/io/scenario.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/sim/thread_governor.hpp"

namespace rubble {

/// One named part of a checkpoint's scenario fingerprint.
struct FingerprintPart {
  std::string name;
  std::uint32_t crc = 0;
};

struct RunOptions {
  std::string out_dir;     ///< results folder (created)
  std::string restart;     ///< checkpoint to continue from; empty: fresh start
  bool quiet = false;      ///< no progress output
  int threads = 0;         ///< the OpenMP threads the caller set (the most the run uses)
  /// Set from a signal handler: the run writes a checkpoint after the current step and stops.
  const std::atomic<bool>* stop_flag = nullptr;
  /// With threads > 1: a ThreadGovernor may run at one thread while that is faster (a shared
  /// machine); results do not depend on it.
  bool adapt_threads = false;
  /// Split the run over the ranks of MPI_COMM_WORLD (under mpirun; docs/mpi.md). Exact sums
  /// are then on, and results are bitwise the same for any rank count. Rank 0 writes the files.
  bool distributed = false;
};

/// A particle that left through a sink (or the domain).
struct ProductRecord {
  ParticleId id = 0;
  double diameter = 0, mass = 0, time = 0;
  MaterialId material = 0;
  std::int32_t sink = 0; ///< index into the scenario's sinks; -1: left the domain
};

struct TimeseriesRow {
  double time = 0;
  std::uint64_t particles = 0;
  double mass_system = 0, mass_fed = 0, mass_sinks = 0, mass_lost = 0;
  double kinetic = 0;
  std::uint64_t contacts = 0, wall_contacts = 0, builds = 0, feed_short = 0;
  std::uint64_t breakage_events = 0, damage_events = 0;
  double fines_mass = 0, breakage_energy = 0;
  double elastic = 0;    ///< energy in the contact springs, normal and tangential [J]
  double dissipated = 0; ///< dissipated in contacts since t = 0 [J] (energy audit)
  double drive = 0;      ///< work of all machine drives since t = 0 [J]
  double replaced = 0;   ///< mechanical energy breakage's replacements took out since t = 0 [J]
};

/// What `run()` ends with (also written to summary.json).
struct RunResult {
  bool completed = false;   ///< false when stopped by a signal
  double wall_s = 0;
  double particle_steps = 0;
  std::string summary_json; ///< path of summary.json
};

class ScenarioRun {
public:
  ScenarioRun(Scenario sc, RunOptions opt);
  ~ScenarioRun();
  RunResult run();
  /// Everything run() does before its first step, without writing anything: the set-up of a
  /// fresh run (lists, checks), or reading and verifying the checkpoint of `RunOptions::restart`.
  /// `rubble check` calls it, so it refuses what `run` would refuse, with the same message.
  void check_setup();

  [[nodiscard]] const Simulation& simulation() const { return *sim_; }
  /// The impact check of breakage, per breakable material: the smallest fragment (d), the
  /// fastest impact speed (v), its Hertz contact time and the time steps in it.
  struct ImpactCheck {
    std::string material;
    double d = 0, v = 0, contact_time = 0, steps = 0;
  };
  [[nodiscard]] const std::vector<ImpactCheck>& impact_checks() const { return impact_checks_; }
  [[nodiscard]] const std::vector<ProductRecord>& product() const { return product_; }
  [[nodiscard]] const std::vector<TimeseriesRow>& timeseries() const { return rows_; }

  /// Fingerprint of everything that determines the trajectory (not the end time or the
  /// outputs): a checkpoint is only accepted by a scenario with the same fingerprint.
  [[nodiscard]] std::uint32_t fingerprint() const;
  /// The fingerprint by part ("time.step", "geometry[0] ('rotor')", "breakage.materials.dolomite",
  /// ...), so that a refused restart can name what differs.
  [[nodiscard]] std::vector<FingerprintPart> fingerprint_parts() const;

  /// An upper bound of any particle's speed: the fastest machine point, plus the fastest feed,
  /// plus a free fall over the domain's height [m/s] (the impact check and the default skin).
  [[nodiscard]] double fastest_speed() const;

private:
  /// The smallest fragment a breakable material is resolved to: breakage.min_fragment, or its d_min.
  [[nodiscard]] double smallest_fragment(const breakage::TavaresParams& p) const;
  void build();
  void apply_sinks();
  /// Refuses a step too large for the smallest fragment (Rayleigh) or for its impact at the
  /// fastest speed in the machine; warns below 20 steps per impact.
  void check_fragment_time_step();
  void record_row();
  void check_mass_balance(const TimeseriesRow& row) const;
  void write_frame();
  void write_tables() const;
  void write_checkpoint() const;
  void read_checkpoint(const std::string& path);
  /// The checkpoint's payload both ways (rubble/io/archive.hpp): the fingerprint, the
  /// simulation, the feeds, the run's tables and counters, breakage and measurements.
  /// Reading refuses a checkpoint of another scenario, naming `file`.
  template <class Archive> void serialize_checkpoint(Archive& ar, const std::string& file);
  /// The fingerprint with its parts; reading compares it with this scenario's.
  template <class Archive> void serialize_fingerprint(Archive& ar, const std::string& file) const;
  // the end of a run: psd.csv and summary.json
  struct FinalSizes;
  struct FinalPsds;
  void write_final(double wall_s, bool completed, double particle_steps);
  [[nodiscard]] FinalSizes final_sizes() const;
  /// The sqrt(2) sieve series over every size of `z` and the three PSDs on it.
  [[nodiscard]] static FinalPsds final_psds(const FinalSizes& z, double sieve_anchor);
  [[nodiscard]] nlohmann::json summary_json(double wall_s, bool completed, double particle_steps,
                                            const FinalPsds& psd) const;
  [[nodiscard]] nlohmann::json mass_balance_json() const;
  [[nodiscard]] nlohmann::json breakage_json(double wall_s) const; ///< with breakage only
  void add_size_summary(nlohmann::json& summary, const FinalPsds& psd) const;
  void add_stabilisation_summary(nlohmann::json& summary) const;
  void add_performance_summary(nlohmann::json& summary, double wall_s, double particle_steps) const;
  [[nodiscard]] nlohmann::json energy_json() const; ///< with at least one row only
  [[nodiscard]] nlohmann::json parts_json() const;
  void write_psd_csv(const FinalPsds& psd) const;
  void write_final_particles() const;
  [[nodiscard]] double mass_in_system() const;
  /// The particles the measurements read: the store, or with exact sums every rank's in id
  /// order, on every rank, in `keep` (a collective when distributed).
  const ParticleStore& measured_particles(std::optional<ParticleStore>& keep) const;
  [[nodiscard]] std::string path(const std::string& name) const;

  Scenario sc_;
  RunOptions opt_;
  std::unique_ptr<Simulation> sim_;
  std::vector<ImpactCheck> impact_checks_; ///< filled by check_fragment_time_step()
  std::unique_ptr<TavaresBreakage> breakage_;
  std::vector<Feeder> feeders_;
  std::vector<ProductRecord> product_;
  std::vector<TimeseriesRow> rows_;
  std::vector<double> part_rows_; ///< sample_parts() of every row, concatenated
  std::unique_ptr<Measurements> measure_; ///< the scenario's `measure:` entries (stands)
  std::vector<double> measure_rows_;      ///< Measurements::columns() of every row, concatenated
  std::vector<double> sink_mass_;
  std::vector<double> frame_times_;
  double initial_mass_ = 0, lost_mass_ = 0;
  double rebuild_after_breakage_s_ = 0; ///< list rebuilds after breakage replacements, this process [s]
  ThreadGovernor governor_{1}; ///< the thread count of run(); what it measured goes to summary.json
  /// A measurement with `end_run` has what it measures: the run ends (or ended) there.
  [[nodiscard]] bool ended_by_measurement() const { return measure_ && measure_->finished(); }
  double next_output_ = 0, next_checkpoint_ = 0;
  std::uint64_t frame_ = 0;
  bool walls_per_frame_ = false;
  std::uint64_t warned_short_ = 0;
};

} // namespace rubble
