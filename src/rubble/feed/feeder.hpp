#pragma once
/// \file
/// Particle factories: feed by size classes and lithology mix, at a mass rate or as a total
/// mass, inserted without overlaps inside a box region.
///
/// Mass accounting is cumulative and exact per (size class, lithology): at each insertion
/// event the target mass of every class is rate x (time to the end of the coming interval)
/// x class fraction x lithology fraction, and particles are placed while the class is owed
/// at least half a particle. What a full region could not take is simply still owed at the
/// next event, so the fed PSD and lithology mix follow the specification to within half a
/// particle per class, whatever the packing does.
///
/// Positions come from a counter-based generator (Philox) keyed by (seed, feed index) with
/// the placement attempt as counter, so a run is reproducible from its seed and independent
/// of the thread count; the counter is part of the checkpoint.
#include <cstdint>
#include <string>
#include <vector>

#include "rubble/io/scenario.hpp"

namespace rubble {

class Simulation;

/// State of one feed that a checkpoint must keep.
struct FeederState {
  std::vector<double> fed_mass;  ///< per (class, lithology), class-major [kg]
  std::uint64_t attempts = 0;    ///< placement attempts so far (random counter)
  std::uint64_t placed = 0;      ///< particles placed
  double next_event = 0;         ///< time of the next insertion event [s]
  std::uint64_t short_events = 0; ///< events at which the region could not take what was owed
};

/// Checkpoints (rubble/io/archive.hpp).
template <class Archive> void serialize(Archive& ar, FeederState& s) {
  ar.vec(s.fed_mass);
  ar(s.attempts, s.placed, s.next_event, s.short_events);
}

/// Feed mass below the resolved size, handed to the fines ledger instead of being placed.
struct FeedFines {
  double diameter = 0; ///< the class size [m]
  double mass = 0;     ///< [kg]
  MaterialId material = 0;
};

struct FeedEventReport {
  std::vector<FeedFines> fines; ///< what went to the fines ledger in this event
  std::size_t placed = 0;
  double placed_mass = 0;
  double owed_mass = 0; ///< still owed after the event (> 0: region too full)
};

class Feeder {
public:
  Feeder(FeedSpec spec, std::size_t index, std::uint64_t seed, const MaterialTable& mats);
  /// Inserts what is due at time t (if an event is due). Returns what happened.
  FeedEventReport update(Simulation& sim, double t);
  [[nodiscard]] double fed_mass() const;
  [[nodiscard]] const FeedSpec& spec() const { return spec_; }
  FeederState& state() { return st_; }
  const FeederState& state() const { return st_; }
  /// Classes (class-major, per lithology) fed as fines: their owed mass is reported in
  /// FeedEventReport::fines, counted as fed, and not placed. Set before the first update.
  void set_fines_classes(std::vector<char> by_class_lithology) { fines_ = std::move(by_class_lithology); }
  [[nodiscard]] bool is_fines(std::size_t c, std::size_t l) const {
    return !fines_.empty() && fines_[c * spec_.lithology.size() + l] != 0;
  }
  [[nodiscard]] MaterialId lithology_material(std::size_t l) const { return lith_mat_[l]; }
  /// Mass the feed will have given by time t if space allows [kg].
  [[nodiscard]] double target_mass(double t) const;

private:
  FeedSpec spec_;
  std::size_t index_;
  std::uint64_t seed_;
  std::vector<MaterialId> lith_mat_;
  std::vector<double> lith_density_;
  std::vector<char> fines_;
  FeederState st_;
};

} // namespace rubble
