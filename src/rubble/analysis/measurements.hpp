#pragma once
/// \file
/// What a calibration stand measures, during a run (scenario key `measure:`;
/// docs/calibration.md):
///  * region_mass: mass of the particles whose centre lies in a box or cylinder, at every
///    output row (a timeseries column `<name>_kg`); in the summary the final mass, the bulk
///    density (mass / region volume) and the times at which 5, 50 and 95 % of the final mass
///    had arrived, `flow_time_s` = t95 - t5 (the pouring stand's flow time);
///  * piston: the stroke of a moving part along a direction (from its position at `start`)
///    and the force the particles put against it, at every output row from `start` (`<name>.csv`: displacement, force); in the summary the
///    peak force, the stiffness (least-squares slope of force on displacement over a range)
///    and the force of the particles on every other part along the same direction;
///  * rebound (the paper's Figure 5): per particle, its fall onto a plate and the apex (highest
///    point) of its first rebound flight, tracked every step. Two readings: from heights,
///    e_h = sqrt(rise to the apex / fall to the plate); and as the ellipse method reads it,
///    the normal rebound speed that a frictionless, spin-free reflection needs to put the
///    apex where it is: the take-off velocity u is rebuilt from the apex (rise r and
///    horizontal run s: u_z = sqrt(2 g r), u_h = g s / u_z) and e = (u.n) / (-v_in.n), v_in the
///    velocity at impact, n the plate's normal. For a normal drop without friction both equal
///    the contact's restitution; with friction and spin they do not;
///  * onset: the first time a particle has moved `threshold` relative to a tilting part
///    (tracked every step, in the part's own frame, from `start`), the part's tilt angle then,
///    and whether the particle rolled or slid;
///  * heap: at the end, the surface of the particles in a region against the radial distance
///    from the vertical through their centroid, and the angle of its least-squares slope over
///    a radial range (a heap's angle of repose).
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "rubble/io/scenario.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

class Measurements {
public:
  /// Throws InputError when a named part is not a part of the simulation.
  Measurements(std::vector<MeasureSpec> specs, const Simulation& sim, Vec3 gravity);
  [[nodiscard]] bool empty() const { return specs_.empty(); }
  /// Every step (rebound, onset tracking); cheap when neither is measured.
  /// `ps`: the particles measured (the simulation's, or in a distributed run every rank's,
  /// gathered by id).
  void after_step(const Simulation& sim, const ParticleStore& ps);
  /// True once every measurement with `end_run` has what it measures (and at least one has it):
  /// the run may end.
  [[nodiscard]] bool finished() const;
  /// At every output row: region masses, piston samples.
  void sample(const Simulation& sim, const ParticleStore& ps);
  /// CSV header fragment and values of the last sample (",a,b" / values), for timeseries.csv.
  [[nodiscard]] std::string columns_header() const;
  [[nodiscard]] std::vector<double> columns() const;
  [[nodiscard]] nlohmann::json summary(const Simulation& sim) const;
  /// `<name>.csv` of every piston, atomically.
  void write_files(const std::string& dir) const;
  /// Checkpoints (rubble/io/archive.hpp): the series and the trackers' state of every entry.
  /// Instantiated for Writer and Reader.
  template <class Archive> void serialize(Archive& ar);

private:
  struct Rebound {
    std::vector<std::uint64_t> id;
    std::vector<Vec3> x0, xc, vin, xlo, xap, vlo; // start, contact start, impact velocity, lift-off, apex, lift-off velocity
    std::vector<std::int32_t> phase;         // 0 falling, 1 in contact, 2 rising, 3 done
    std::unordered_map<std::uint64_t, std::size_t> slot; // id -> sample, derived from id
  };
  struct Onset {
    bool started = false, found = false;
    double time = 0, angle = 0, ratio = 0; // ratio: rolling speed / sliding speed at onset
    std::vector<std::uint64_t> id;
    std::vector<Vec3> ref;                 // rest-frame positions at the start
    std::unordered_map<std::uint64_t, std::size_t> slot; // id -> sample, derived from id
  };
  struct Piston {
    Vec3 d0;
    bool have_d0 = false;
    std::vector<double> t, disp, force;
  };
  std::vector<MeasureSpec> specs_;
  std::vector<std::size_t> part_; // part index per spec (piston, onset)
  std::vector<double> last_;      // region masses of the last sample, per spec
  std::vector<std::vector<double>> series_t_, series_m_; // region_mass history
  std::vector<Rebound> rebound_;
  std::vector<Onset> onset_;
  std::vector<Piston> piston_;
  double time_ = 0;
  Vec3 gravity_;
  /// The id -> sample map of `ids`, built when it is missing (after the samples are taken, or
  /// after a checkpoint is read).
  static const std::unordered_map<std::uint64_t, std::size_t>& slots(const std::vector<std::uint64_t>& ids,
                                                                      std::unordered_map<std::uint64_t, std::size_t>& map);
};

} // namespace rubble
