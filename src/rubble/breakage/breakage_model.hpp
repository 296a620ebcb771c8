#pragma once
/// \file
/// The Tavares breakage model in the engine: particle replacement driven by the strain
/// energy each particle holds in its contacts (Simulation::enable_strain_energy).
///
/// Per step, for every breakable particle (a material with Tavares parameters, diameter at
/// least d_min):
///  * its fracture energy E_f [J/kg] is drawn once, lazily, from the upper-truncated
///    log-normal of its size (eqs 1-3), with a counter-based draw keyed by its id;
///  * e = strain energy / mass is its current specific collision energy (normal + C_t
///    tangential, split between the bodies by compliance);
///  * a collision is the loading period of the particle's contacts: its energy is the peak
///    of e. When e reaches E_f the particle breaks at once (so slow compression, as in a jaw
///    crusher, breaks a particle during loading). When e has fallen below half its peak the
///    collision is over: if the peak energy (absolute) is at least E_min, the particle is
///    damaged (eqs 4-5) and E_f drops;
///  * a broken particle is replaced, in the same step and for all events of the step
///    together, by progeny from the t10 of eq 6 and the t-family, packed inside its volume,
///    moving with the mother's velocity field (v + omega x r), same material, generation + 1;
///    what is below the smallest resolved size goes to the fines ledger with its exact mass.
/// Young siblings meet through sibling_contact() for the global damping time.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rubble/breakage/fines_ledger.hpp"
#include "rubble/breakage/tavares.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

struct BreakageSettings {
  std::vector<std::optional<breakage::TavaresParams>> per_material; ///< by MaterialId; empty: unbreakable
  double min_fragment = 0;     ///< smallest resolved fragment [m]; 0: each material's d_min
  std::uint64_t seed = 1;
  bool log_events = false;     ///< keep every event for breakage.csv
  double fines_anchor = 1e-3;  ///< the sieve anchor of the analysis: the fines ledger's bins nest in its classes [m]
  /// Age [s] after which a fragment may break again; < 0: each material's global damping
  /// time (Table 6: 0.5 s), the default. docs/breakage.md, "Re-breakage of young fragments".
  double rebreak_after = -1;
};

struct BreakageEvent {
  double time = 0;
  ParticleId mother = 0;
  MaterialId material = 0;
  std::uint32_t generation = 0; ///< of the mother (0: fed or initial)
  double diameter = 0;        ///< mother [m]
  double energy = 0;          ///< collision energy [J]
  double specific_energy = 0; ///< [J/kg]
  double t10 = 0;             ///< fraction
  std::uint32_t progeny = 0;
  std::uint32_t pad2_ = 0;
  double fines_mass = 0;      ///< [kg]
};

struct BreakageTotals {
  std::uint64_t breakage_events = 0;
  std::uint64_t damage_events = 0;
  std::uint64_t progeny = 0;
  double fines_mass = 0;      ///< [kg], held outside the particle system
  double breakage_energy = 0; ///< sum of the collision energies that broke particles [J]
};

/// Where the hook's wall time goes, for the benchmark figures (summary.json `breakage`). Not
/// in the checkpoint: like the run's wall time, it describes the steps of this process.
struct BreakageTiming {
  double hook_s = 0;                        ///< inside after_step(), replacement included [s]
  std::uint64_t steps_with_replacement = 0; ///< steps in which at least one particle was replaced
  /// Whether the last after_step() replaced particles (so Simulation::step() rebuilds the
  /// lists right after it), and when it returned: the caller of step() times that rebuild
  /// as the time from `last_end` to the return of step().
  bool replaced_last_step = false;
  std::chrono::steady_clock::time_point last_end{};
};

class TavaresBreakage : public StepHook {
public:
  /// Adds the state fields to the simulation's particles and turns on its strain energy.
  TavaresBreakage(BreakageSettings settings, Simulation& sim);
  void after_step(Simulation& sim) override;

  [[nodiscard]] const BreakageTotals& totals() const { return totals_; }
  [[nodiscard]] const std::vector<BreakageEvent>& events() const { return events_; }
  /// Mass below the resolved size as a size distribution (feed fines included).
  [[nodiscard]] const FinesLedger& fines() const { return ledger_; }
  /// Breakage events by the mother's generation (index 0: fed or initial particles).
  [[nodiscard]] const std::vector<std::uint64_t>& events_by_generation() const { return by_generation_; }
  /// Feed below the resolved size goes straight to the ledger at its class size, mass exact.
  void add_feed_fines(double diameter, double mass);
  [[nodiscard]] const BreakageTiming& timing() const { return timing_; }
  /// Checkpoints (rubble/io/archive.hpp): totals, event log, fines ledger, events by
  /// generation. Instantiated for Writer and Reader.
  template <class Archive> void serialize(Archive& ar);

  // state field indices in the particle store (f_family: an id field, the mother's id)
  std::size_t f_fracture = 0, f_fracture0 = 0, f_damage = 0, f_generation = 0, f_peak = 0, f_family = 0,
              f_birth = 0, f_strain = 0;

private:
  /// One step of the model; returns how many particles it replaced.
  std::size_t apply(Simulation& sim);

  BreakageSettings set_;
  BreakageTotals totals_;
  BreakageTiming timing_;
  std::vector<BreakageEvent> events_;
  FinesLedger ledger_;
  std::vector<std::uint64_t> by_generation_;
};

} // namespace rubble
