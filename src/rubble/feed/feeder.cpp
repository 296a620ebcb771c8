#include "rubble/feed/feeder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "rubble/core/random.hpp"
#include "rubble/sim/simulation.hpp"

namespace rubble {

namespace {

/// Hashed grid of spheres for overlap checks during insertion.
class PlacementGrid {
public:
  explicit PlacementGrid(double cell) : h_(cell) {}
  void add(Vec3 x, double r) {
    const std::size_t k = xs_.size();
    xs_.push_back(x);
    rs_.push_back(r);
    for_cells(x, r, [&](std::uint64_t key) { cells_[key].push_back(k); });
  }
  [[nodiscard]] bool overlaps(Vec3 x, double r) const {
    bool hit = false;
    for_cells(x, r, [&](std::uint64_t key) {
      if (hit) return;
      auto it = cells_.find(key);
      if (it == cells_.end()) return;
      for (std::size_t k : it->second) {
        const double s = r + rs_[k];
        if (norm2(xs_[k] - x) < s * s) {
          hit = true;
          return;
        }
      }
    });
    return hit;
  }

private:
  template <class F> void for_cells(Vec3 x, double r, F f) const {
    auto c = [&](double v) { return static_cast<std::int64_t>(std::floor(v / h_)); };
    for (auto iz = c(x.z - r); iz <= c(x.z + r); ++iz)
      for (auto iy = c(x.y - r); iy <= c(x.y + r); ++iy)
        for (auto ix = c(x.x - r); ix <= c(x.x + r); ++ix)
          f(static_cast<std::uint64_t>(ix) * 73856093ull ^ static_cast<std::uint64_t>(iy) * 19349663ull ^
            static_cast<std::uint64_t>(iz) * 83492791ull);
  }
  double h_;
  std::vector<Vec3> xs_;
  std::vector<double> rs_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

} // namespace

Feeder::Feeder(FeedSpec spec, std::size_t index, std::uint64_t seed, const MaterialTable& mats)
    : spec_(std::move(spec)), index_(index), seed_(seed) {
  for (const auto& [name, frac] : spec_.lithology) {
    lith_mat_.push_back(mats.id(name));
    lith_density_.push_back(mats[lith_mat_.back()].density);
  }
  st_.fed_mass.assign(spec_.size_classes.size() * spec_.lithology.size(), 0.0);
  st_.next_event = spec_.start;
}

double Feeder::fed_mass() const { return std::accumulate(st_.fed_mass.begin(), st_.fed_mass.end(), 0.0); }

double Feeder::target_mass(double t) const {
  double m = spec_.rate > 0 ? spec_.rate * std::max(0.0, std::min(t, spec_.stop) - spec_.start)
                            : std::numeric_limits<double>::infinity();
  if (spec_.total_mass > 0) m = std::min(m, spec_.total_mass);
  return m;
}

FeedEventReport Feeder::update(Simulation& sim, double t) {
  FeedEventReport rep;
  if (t + 1e-12 < st_.next_event || t >= spec_.stop) return rep;
  // the mass for the coming interval is inserted now
  const double horizon = st_.next_event + spec_.insert_every;
  st_.next_event += spec_.insert_every * std::max(1.0, std::floor((t - st_.next_event) / spec_.insert_every) + 1.0);
  const double target = target_mass(horizon);

  // existing particles near the region, and the biggest size fed, define the check grid
  double dmax = 0;
  for (const auto& c : spec_.size_classes) dmax = std::max(dmax, c.size);
  const Vec3 lo = spec_.region_min, hi = spec_.region_max;
  PlacementGrid grid(std::max(dmax, 1e-9));
  // MPI: every rank's particles in the region, so that every rank places the same particles
  // with the same ids (the owner of each position adds it; the overlap test is order-free)
  for (const Simulation::Sphere& s : sim.spheres_in_box(lo, hi)) grid.add(s.x, s.r);

  const CounterRng rng(seed_, 0x5eed0000ull + index_);
  const std::size_t nl = spec_.lithology.size();
  // biggest classes first: they are the hardest to fit
  std::vector<std::size_t> order(spec_.size_classes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return spec_.size_classes[a].size > spec_.size_classes[b].size; });
  bool short_of_space = false;
  for (std::size_t c : order) {
    const SizeClass& sc = spec_.size_classes[c];
    const double r = 0.5 * sc.size;
    const Vec3 span{hi.x - lo.x - 2 * r, hi.y - lo.y - 2 * r, hi.z - lo.z - 2 * r};
    for (std::size_t l = 0; l < nl; ++l) {
      const double m = lith_density_[l] * std::numbers::pi / 6.0 * sc.size * sc.size * sc.size;
      double& fed = st_.fed_mass[c * nl + l];
      const double want = target * sc.fraction * spec_.lithology[l].second;
      if (is_fines(c, l)) { // below the resolution: straight to the fines ledger, mass exact
        if (std::isfinite(want) && want > fed) {
          rep.fines.push_back({sc.size, want - fed, lith_mat_[l]});
          fed = want;
        }
        continue;
      }
      while (want - fed >= 0.5 * m) {
        bool ok = false;
        for (int a = 0; a < spec_.max_attempts && !ok; ++a) {
          double u[4];
          rng.uniform4(st_.attempts++, u);
          const Vec3 x{lo.x + r + u[0] * span.x, lo.y + r + u[1] * span.y, lo.z + r + u[2] * span.z};
          if (grid.overlaps(x, r)) continue;
          ParticleInit p;
          p.position = x;
          p.velocity = spec_.velocity;
          p.radius = r;
          p.material = lith_mat_[l];
          p.density = lith_density_[l];
          sim.add_particle(p);
          grid.add(x, r);
          fed += m;
          rep.placed++;
          rep.placed_mass += m;
          st_.placed++;
          ok = true;
        }
        if (!ok) { // this class does not fit now; smaller ones may still
          short_of_space = true;
          break;
        }
      }
    }
  }
  if (std::isfinite(target)) {
    for (std::size_t c = 0; c < spec_.size_classes.size(); ++c)
      for (std::size_t l = 0; l < nl; ++l)
        rep.owed_mass += std::max(0.0, target * spec_.size_classes[c].fraction * spec_.lithology[l].second -
                                           st_.fed_mass[c * nl + l]);
  }
  if (short_of_space) st_.short_events++;
  return rep;
}

} // namespace rubble
