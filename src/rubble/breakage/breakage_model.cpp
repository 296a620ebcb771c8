#include "rubble/breakage/breakage_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "rubble/core/random.hpp"
#include "rubble/io/archive.hpp"

namespace rubble {

namespace {
constexpr std::uint64_t kFractureStream = 0xB4EA0001ull;
constexpr double kUndrawn = -1.0; // fracture energy not drawn yet
} // namespace

TavaresBreakage::TavaresBreakage(BreakageSettings settings, Simulation& sim)
    : set_(std::move(settings)), ledger_(set_.fines_anchor) {
  ParticleStore& ps = sim.particles();
  f_fracture = ps.add_state_field("fracture_energy", kUndrawn);
  f_fracture0 = ps.add_state_field("fracture_energy_initial", kUndrawn);
  f_damage = ps.add_state_field("damage", 0.0);
  f_generation = ps.add_state_field("generation", 0.0);
  f_peak = ps.add_state_field("collision_energy_peak", 0.0);
  f_family = ps.add_id_field("family");
  f_birth = ps.add_state_field("birth_time", -std::numeric_limits<double>::infinity());
  f_strain = ps.add_state_field("strain_energy", 0.0);
  std::vector<double> ct(sim.materials().size(), 0.0);
  double damp_time = 0, local = 1, global = 0;
  for (std::size_t m = 0; m < ct.size() && m < set_.per_material.size(); ++m)
    if (set_.per_material[m]) {
      breakage::validate(*set_.per_material[m]);
      ct[m] = set_.per_material[m]->c_t;
      // one setting for the run: the scenario refuses materials that disagree
      damp_time = set_.per_material[m]->global_damping_time;
      local = set_.per_material[m]->local_damping_strength;
      global = set_.per_material[m]->global_damping_strength;
    }
  sim.enable_strain_energy(ct);
  if (damp_time > 0) sim.set_fragment_damping(f_family, f_birth, damp_time, local, global);
}

void TavaresBreakage::after_step(Simulation& sim) {
  // two clock reads a step; the rebuild the replacement triggers is timed by the caller
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t replaced = apply(sim);
  timing_.last_end = std::chrono::steady_clock::now();
  timing_.hook_s += std::chrono::duration<double>(timing_.last_end - t0).count();
  timing_.replaced_last_step = replaced > 0;
  if (replaced > 0) timing_.steps_with_replacement++;
}

namespace {
/// A particle that breaks this step, as its owner saw it (sent to every rank when distributed).
struct Mother {
  ParticleId id;
  Vec3 x, v, w;
  double radius, mass, energy, fracture, generation;
  MaterialId material;
  std::uint32_t pad_ = 0;
};
static_assert(kNoPadding<Mother, ParticleId, Vec3, Vec3, Vec3, double, double, double, double, double, MaterialId,
                         std::uint32_t>);
} // namespace

std::size_t TavaresBreakage::apply(Simulation& sim) {
  ParticleStore& ps = sim.particles();
  const std::size_t n = ps.size();
  const double* strain = sim.strain_energy();
  double* ef = ps.state(f_fracture);
  double* ef0 = ps.state(f_fracture0);
  double* dmg = ps.state(f_damage);
  double* peak = ps.state(f_peak);
  double* se = ps.state(f_strain);
  const double* birth = ps.state(f_birth);
  const double* generation = ps.state(f_generation);
  const double now = sim.time();
  const CounterRng rng(set_.seed, kFractureStream);
  std::vector<Mother> breaking;
  std::vector<Index> local; // breaking[q]'s index here
  std::uint64_t damaged = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Index>(i);
    if (!sim.is_live(i)) continue; // MPI: the owner decides
    const MaterialId mat = ps.material()[i];
    se[i] = strain[i];
    if (mat >= set_.per_material.size() || !set_.per_material[mat]) continue;
    const breakage::TavaresParams& P = *set_.per_material[mat];
    const double d = 2 * ps.radius()[i];
    if (d < P.d_min) continue;
    // a fragment does not break again during the global damping time: it was born inside
    // its mother's contacts (with the mother's overlap, hence a far larger specific energy at
    // its smaller size) and the collision that made it is accounted for by the mother's t10
    if (now - birth[i] < (set_.rebreak_after >= 0 ? set_.rebreak_after : P.global_damping_time)) {
      peak[i] = 0;
      continue;
    }
    if (ef[i] == kUndrawn) {
      ef[i] = breakage::sample_fracture_energy(P, d, breakage::uniform_open(rng, ps.id()[i]));
      ef0[i] = ef[i];
    }
    const double m = ps.mass()[i];
    const double e = strain[i] / m;
    // breakage only while a collision is loading (the energy at a new maximum): after a
    // damage event the weakened particle does not break on the unloading of that collision
    const bool loading = e >= peak[i];
    if (e > peak[i]) peak[i] = e;
    if (loading && e >= ef[i] && strain[i] >= P.e_min) {
      breaking.push_back({ps.id()[i], ps.x()[i], ps.v()[i], ps.w()[i], ps.radius()[i], m, strain[i], ef[i],
                          generation[i], mat});
      local.push_back(ii);
    } else if (peak[i] > 0 && e < 0.5 * peak[i]) {
      // the loading of this collision is over: damage by its peak (eqs 4-5)
      if (peak[i] * m >= P.e_min) {
        const double D = breakage::damage(P.gamma, peak[i] / ef[i]);
        ef[i] = breakage::weakened_fracture_energy(ef[i], D);
        dmg[i] = 1.0 - ef[i] / ef0[i];
        ++damaged;
      }
      peak[i] = e;
    }
  }
  // MPI: every rank gets every rank's events and replays them alike (ids, ledger, totals); the
  // owner of each mother removes it, the owner of each fragment's position adds it
  const bool distributed = sim.distributed();
  if (distributed) { // one reduction for both counts; the gather only when something broke
    std::uint64_t counts[2] = {damaged, breaking.size()};
    sim.sum_ranks(counts);
    damaged = counts[0];
    if (counts[1] > 0) breaking = sim.gather_all(std::span<const Mother>(breaking));
  }
  totals_.damage_events += damaged;
  if (breaking.empty()) return 0;
  // with exact sums, the events in the order of the mothers' ids, not of their indices: the
  // fragments' ids, the ledger's and the totals' sums then depend on the particles alone, not
  // on their numbering nor on the MPI ranks
  std::vector<std::size_t> order(breaking.size());
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  if (sim.config().exact_sums)
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return breaking[a].id < breaking[b].id; });
  // this rank's index of a mother (those of other ranks: none)
  auto index_of = [&](std::size_t q) {
    if (!distributed) return local[q];
    for (const Index i : local) // few events per step
      if (ps.id()[i] == breaking[q].id) return i;
    return NeighborList::kNone;
  };
  // replacement, all events of the step together (one list rebuild for all of them)
  if (!breaking.empty()) sim.begin_replacement();
  for (const std::size_t q : order) {
    const Mother& mo = breaking[q];
    const MaterialId mat = mo.material;
    const breakage::TavaresParams& P = *set_.per_material[mat];
    const double r = mo.radius, d = 2 * r, m = mo.mass;
    const double rho = sim.materials()[mat].density;
    const double e_spec = mo.energy / m;
    const double t10 = breakage::t10(P, e_spec, mo.fracture, breakage::median_fracture_energy(P, d));
    const ParticleId mother = mo.id;
    const double dres = set_.min_fragment > 0 ? set_.min_fragment : P.d_min;
    const breakage::Progeny prog = breakage::sample_progeny(P, d, m, rho, t10, dres, set_.seed, mother);
    const std::vector<Vec3> pos = breakage::pack_progeny(prog.diameters, r, set_.seed, mother);
    const double gen = mo.generation;
    for (std::size_t k = 0; k < prog.diameters.size(); ++k) {
      ParticleInit pi;
      pi.position = mo.x + pos[k];
      pi.velocity = mo.v + cross(mo.w, pos[k]);
      pi.angular_velocity = mo.w;
      pi.radius = 0.5 * prog.diameters[k];
      pi.material = mat;
      pi.density = rho;
      const Index j = sim.add_particle(pi);
      if (j == NeighborList::kNone) continue; // another rank's
      ps.state(f_generation)[j] = gen + 1;
      ps.id_state(f_family)[j] = mother;
      ps.state(f_birth)[j] = sim.time();
    }
    if (prog.fines_mass > 0)
      ledger_.add_curve(breakage::ProgenyCurve(P, t10), d, prog.fines_ceiling, prog.fines_mass, prog.fines_diameter);
    totals_.fines_mass += prog.fines_mass;
    const auto g = static_cast<std::size_t>(gen);
    if (by_generation_.size() <= g) by_generation_.resize(g + 1, 0);
    by_generation_[g]++;
    totals_.breakage_events++;
    totals_.progeny += prog.diameters.size();
    totals_.breakage_energy += mo.energy;
    if (set_.log_events)
      events_.push_back({sim.time(), mother, mat, static_cast<std::uint32_t>(gen), d, mo.energy, e_spec, t10,
                         static_cast<std::uint32_t>(prog.diameters.size()), 0, prog.fines_mass});
    if (const Index i = index_of(q); i != NeighborList::kNone) sim.remove_particle(i);
  }
  return breaking.size();
}

template <class Archive> void TavaresBreakage::serialize(Archive& ar) {
  // raw structs: no padding may reach the file
  static_assert(kNoPadding<BreakageTotals, std::uint64_t, std::uint64_t, std::uint64_t, double, double>);
  static_assert(kNoPadding<BreakageEvent, double, ParticleId, MaterialId, std::uint32_t, double, double, double, double,
                           std::uint32_t, std::uint32_t, double>);
  ar(totals_);
  ar.vec(events_);
  ledger_.serialize(ar);
  ar.vec(by_generation_);
}

template void TavaresBreakage::serialize(Writer&);
template void TavaresBreakage::serialize(Reader&);

void TavaresBreakage::add_feed_fines(double diameter, double mass) {
  if (!(mass > 0)) return;
  ledger_.add_at(diameter, mass);
  totals_.fines_mass += mass;
}

} // namespace rubble
