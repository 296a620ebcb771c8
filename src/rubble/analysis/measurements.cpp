#include "rubble/analysis/measurements.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/archive.hpp"

namespace rubble {

namespace {

Vec3 to_rest(const RigidState& s, Vec3 x) { return transpose(s.rot) * (x - s.d); }

/// First time the series reaches `level`, linearly interpolated; NaN if never.
double first_crossing(const std::vector<double>& t, const std::vector<double>& m, double level) {
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (m[k] < level) continue;
    if (k == 0 || m[k] == m[k - 1]) return t[k];
    return t[k - 1] + (level - m[k - 1]) / (m[k] - m[k - 1]) * (t[k] - t[k - 1]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// The heap's surface at the end of the run, from the particles whose centre lies in the
/// region: the axis is the vertical (along `normal`) through their mass centroid; in radial
/// bins the surface height is the highest top (centre + radius, above `point`) of a particle
/// at rest (speed below `still`, so that a trickle still falling onto it does not count); the
/// angle is atan of minus the least-squares slope of those heights on the bin centres over
/// `range` (the angle of repose as a heap's profile reads it).
void heap_summary(const MeasureSpec& m, const ParticleStore& ps, nlohmann::json& j) {
  using nlohmann::json;
  const Vec3 n = m.normal;
  double mass = 0, dmax = 0;
  Vec3 c{0, 0, 0};
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.removed(static_cast<Index>(i)) || !m.region.contains(ps.x()[i])) continue;
    in.push_back(i);
    mass += ps.mass()[i];
    c = c + ps.mass()[i] * ps.x()[i];
    dmax = std::max(dmax, 2 * ps.radius()[i]);
  }
  j["mass_kg"] = mass;
  j["particles"] = in.size();
  if (in.empty()) {
    j["angle_deg"] = nullptr;
    j["height_m"] = nullptr;
    return;
  }
  c = (1.0 / mass) * c;
  const double bin = m.bin > 0 ? m.bin : dmax;
  const auto nbins = static_cast<std::size_t>(std::ceil((m.range_hi - m.range_lo) / bin));
  std::vector<double> top(nbins, -std::numeric_limits<double>::infinity());
  double height = -std::numeric_limits<double>::infinity();
  for (std::size_t i : in) {
    if (norm(ps.v()[i]) > m.still) continue; // still falling or rolling: not the heap's surface
    const Vec3 d = ps.x()[i] - c;
    const double r = norm(d - dot(d, n) * n);
    const double h = dot(ps.x()[i] - m.point, n) + ps.radius()[i];
    height = std::max(height, h);
    if (r < m.range_lo || r >= m.range_lo + static_cast<double>(nbins) * bin) continue;
    const auto b = static_cast<std::size_t>((r - m.range_lo) / bin);
    top[std::min(b, nbins - 1)] = std::max(top[std::min(b, nbins - 1)], h);
  }
  double cnt = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  json prof = json::array();
  for (std::size_t b = 0; b < nbins; ++b) {
    if (!std::isfinite(top[b])) continue;
    const double r = m.range_lo + (static_cast<double>(b) + 0.5) * bin;
    prof.push_back({r, top[b]});
    cnt += 1;
    sx += r;
    sy += top[b];
    sxx += r * r;
    sxy += r * top[b];
  }
  const double den = cnt * sxx - sx * sx;
  const double slope = cnt >= 2 && den > 0 ? (cnt * sxy - sx * sy) / den : std::numeric_limits<double>::quiet_NaN();
  j["angle_deg"] = num_or_null(std::atan(-slope) * 180.0 / std::numbers::pi);
  j["height_m"] = height;
  j["bin_m"] = bin;
  j["still_m_per_s"] = m.still;
  j["profile"] = prof; // [radius, surface height] per bin
  j["axis"] = {c.x, c.y, c.z};
}

} // namespace

Measurements::Measurements(std::vector<MeasureSpec> specs, const Simulation& sim, Vec3 gravity)
    : specs_(std::move(specs)), gravity_(gravity) {
  const auto& parts = sim.parts();
  part_.assign(specs_.size(), 0);
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    if (specs_[k].part.empty()) continue;
    const auto it = std::find_if(parts.begin(), parts.end(), [&](const Part& p) { return p.name == specs_[k].part; });
    if (it == parts.end())
      throw InputError(fmt::format("measure '{}': '{}' is not a single machine part (copies are named part.1, part.2, ...)",
                                   specs_[k].name, specs_[k].part));
    part_[k] = static_cast<std::size_t>(it - parts.begin());
  }
  last_.assign(specs_.size(), 0.0);
  series_t_.resize(specs_.size());
  series_m_.resize(specs_.size());
  rebound_.resize(specs_.size());
  onset_.resize(specs_.size());
  piston_.resize(specs_.size());
}

const std::unordered_map<std::uint64_t, std::size_t>& Measurements::slots(
    const std::vector<std::uint64_t>& ids, std::unordered_map<std::uint64_t, std::size_t>& map) {
  if (map.size() != ids.size()) {
    map.clear();
    for (std::size_t s = 0; s < ids.size(); ++s) map[ids[s]] = s;
  }
  return map;
}

void Measurements::after_step(const Simulation& sim, const ParticleStore& ps) {
  time_ = sim.time();
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    const MeasureSpec& m = specs_[k];
    if (m.type == "rebound") {
      Rebound& rb = rebound_[k];
      if (rb.id.empty()) { // the particles present at the first step are the samples
        for (std::size_t i = 0; i < ps.size(); ++i) {
          if (ps.removed(static_cast<Index>(i))) continue;
          rb.id.push_back(ps.id()[i]);
          rb.x0.push_back(ps.x()[i]);
          rb.xc.push_back(ps.x()[i]);
          rb.vin.push_back(ps.v()[i]);
          rb.xlo.push_back(ps.x()[i]);
          rb.xap.push_back(ps.x()[i]);
          rb.vlo.push_back(ps.v()[i]);
          rb.phase.push_back(0);
        }
        continue;
      }
      const auto& slot = slots(rb.id, rb.slot);
      const Vec3 up = norm(gravity_) > 0 ? (-1.0 / norm(gravity_)) * gravity_ : Vec3{0, 0, 1};
      for (std::size_t i = 0; i < ps.size(); ++i) {
        if (ps.removed(static_cast<Index>(i))) continue;
        const auto it = slot.find(ps.id()[i]);
        if (it == slot.end()) continue;
        const std::size_t s = it->second;
        const Vec3 x = ps.x()[i], v = ps.v()[i];
        const double h = dot(x - m.point, m.normal) - ps.radius()[i];
        switch (rb.phase[s]) {
        case 0: // falling: the last state before touching is the impact
          if (h <= 0) {
            rb.phase[s] = 1;
          } else {
            rb.xc[s] = x;
            rb.vin[s] = v;
          }
          break;
        case 1: // in contact until it has left the plate moving away
          if (h > 0 && dot(v, m.normal) > 0) {
            rb.phase[s] = 2;
            rb.xlo[s] = x;
            rb.xap[s] = x;
            rb.vlo[s] = v;
          }
          break;
        case 2:
          if (dot(x, up) > dot(rb.xap[s], up)) rb.xap[s] = x;
          if (dot(v, up) < 0) rb.phase[s] = 3;
          break;
        default: break;
        }
      }
    } else if (m.type == "onset") {
      Onset& on = onset_[k];
      if (on.found || time_ < m.start) continue;
      const Part& part = sim.parts()[part_[k]];
      if (!on.started) {
        on.started = true;
        for (std::size_t i = 0; i < ps.size(); ++i) {
          if (ps.removed(static_cast<Index>(i))) continue;
          on.id.push_back(ps.id()[i]);
          on.ref.push_back(to_rest(part.pose, ps.x()[i]));
        }
        continue;
      }
      const auto& slot = slots(on.id, on.slot);
      for (std::size_t i = 0; i < ps.size() && !on.found; ++i) {
        if (ps.removed(static_cast<Index>(i))) continue;
        const auto it = slot.find(ps.id()[i]);
        if (it == slot.end()) continue;
        if (norm(to_rest(part.pose, ps.x()[i]) - on.ref[it->second]) < m.threshold) continue;
        on.found = true;
        on.time = time_;
        on.angle = rotation_angle(part.pose.rot);
        // rolling speed against sliding speed, both relative to the part
        const Vec3 vrel = ps.v()[i] - point_velocity(part.pose, ps.x()[i]);
        const Vec3 wrel = ps.w()[i] - part.pose.w;
        const double vs = norm(vrel);
        on.ratio = vs > 0 ? norm(wrel) * ps.radius()[i] / vs : 0.0;
      }
    }
  }
}

bool Measurements::finished() const {
  bool any = false;
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    if (!specs_[k].end_run) continue;
    if (!onset_[k].found) return false;
    any = true;
  }
  return any;
}

void Measurements::sample(const Simulation& sim, const ParticleStore& ps) {
  time_ = sim.time();
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    const MeasureSpec& m = specs_[k];
    if (m.type == "region_mass") {
      double mass = 0;
      for (std::size_t i = 0; i < ps.size(); ++i)
        if (!ps.removed(static_cast<Index>(i)) && m.region.contains(ps.x()[i])) mass += ps.mass()[i];
      last_[k] = mass;
      series_t_[k].push_back(time_);
      series_m_[k].push_back(mass);
    } else if (m.type == "piston") {
      Piston& p = piston_[k];
      const Part& part = sim.parts()[part_[k]];
      if (time_ + 1e-12 < m.start) continue; // the stroke counts from `start`
      if (!p.have_d0) {
        p.d0 = part.pose.d;
        p.have_d0 = true;
      }
      p.t.push_back(time_);
      p.disp.push_back(dot(part.pose.d - p.d0, m.direction));
      p.force.push_back(-dot(part.force, m.direction)); // what the particles push back with
      last_[k] = p.force.back();
    }
  }
}

std::string Measurements::columns_header() const {
  std::string h;
  for (const auto& m : specs_) {
    if (m.type == "region_mass") h += fmt::format(",{}_kg", m.name);
    if (m.type == "piston") h += fmt::format(",{}_force_N", m.name);
  }
  return h;
}

std::vector<double> Measurements::columns() const {
  std::vector<double> v;
  for (std::size_t k = 0; k < specs_.size(); ++k)
    if (specs_[k].type == "region_mass" || specs_[k].type == "piston") v.push_back(last_[k]);
  return v;
}

nlohmann::json Measurements::summary(const Simulation& sim) const {
  using nlohmann::json;
  json out = json::object();
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    const MeasureSpec& m = specs_[k];
    json j = {{"type", m.type}};
    if (m.type == "region_mass") {
      const double mass = series_m_[k].empty() ? 0.0 : series_m_[k].back();
      j["mass_kg"] = mass;
      j["volume_m3"] = m.region.volume();
      j["bulk_density_kg_m3"] = mass / m.region.volume();
      const double t05 = first_crossing(series_t_[k], series_m_[k], 0.05 * mass);
      const double t50 = first_crossing(series_t_[k], series_m_[k], 0.5 * mass);
      const double t95 = first_crossing(series_t_[k], series_m_[k], 0.95 * mass);
      j["t05_s"] = mass > 0 ? num_or_null(t05) : json(nullptr);
      j["t50_s"] = mass > 0 ? num_or_null(t50) : json(nullptr);
      j["t95_s"] = mass > 0 ? num_or_null(t95) : json(nullptr);
      j["flow_time_s"] = mass > 0 ? num_or_null(t95 - t05) : json(nullptr);
    } else if (m.type == "piston") {
      const Piston& p = piston_[k];
      double peak = 0;
      for (double f : p.force) peak = std::max(peak, f);
      // least-squares slope of force on displacement over the range
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (std::size_t q = 0; q < p.disp.size(); ++q) {
        if (p.disp[q] < m.range_lo || p.disp[q] > m.range_hi) continue;
        n += 1;
        sx += p.disp[q];
        sy += p.force[q];
        sxx += p.disp[q] * p.disp[q];
        sxy += p.disp[q] * p.force[q];
      }
      const double den = n * sxx - sx * sx;
      j["stiffness_N_per_m"] = n >= 2 && den > 0 ? json((n * sxy - sx * sy) / den) : json(nullptr);
      j["samples_in_range"] = static_cast<int>(n);
      j["peak_force_N"] = peak;
      j["force_N"] = p.force.empty() ? 0.0 : p.force.back();
      j["displacement_m"] = p.disp.empty() ? 0.0 : p.disp.back();
      // the particles' force on every other part along the stroke (floor and walls)
      double others = 0;
      for (std::size_t q = 0; q < sim.parts().size(); ++q)
        if (q != part_[k]) others += dot(sim.parts()[q].force, m.direction);
      j["reaction_N"] = others;
    } else if (m.type == "rebound") {
      const Rebound& rb = rebound_[k];
      const double g = norm(gravity_);
      const Vec3 up = g > 0 ? (-1.0 / g) * gravity_ : Vec3{0, 0, 1};
      json per = json::array();
      double sum_h = 0, sum_e = 0;
      int n = 0;
      for (std::size_t s = 0; s < rb.id.size(); ++s) {
        const double fall = dot(rb.x0[s] - rb.xc[s], up), rise = dot(rb.xap[s] - rb.xlo[s], up);
        const bool done = rb.phase[s] == 3 && fall > 0 && rise >= 0 && g > 0;
        json e = {{"id", rb.id[s]}, {"fall_m", fall}};
        if (done) {
          const double e_h = std::sqrt(rise / fall);
          // the take-off velocity that puts the apex where it is, in a plain ballistic flight
          const double uz = std::sqrt(2 * g * rise);
          const Vec3 run = (rb.xap[s] - rb.xlo[s]) - rise * up;
          const Vec3 u = uz > 0 ? (g / uz) * run + uz * up : Vec3{0, 0, 0};
          const double vn = -dot(rb.vin[s], m.normal);
          const double e_ell = vn > 0 ? dot(u, m.normal) / vn : 0.0;
          e["rise_m"] = rise;
          e["apex_run_m"] = norm(run);
          e["restitution_from_heights"] = e_h;
          e["restitution_ellipse"] = e_ell;
          // the contact's own: normal speed at lift-off over normal speed at impact
          e["restitution_at_plate"] = vn > 0 ? dot(rb.vlo[s], m.normal) / vn : 0.0;
          sum_h += e_h;
          sum_e += e_ell;
          ++n;
        }
        per.push_back(e);
      }
      j["particles"] = per;
      j["rebounds"] = n;
      j["restitution_from_heights"] = n > 0 ? json(sum_h / n) : json(nullptr);
      j["restitution_ellipse"] = n > 0 ? json(sum_e / n) : json(nullptr);
    } else if (m.type == "onset") {
      const Onset& on = onset_[k];
      j["moved"] = on.found;
      j["time_s"] = on.found ? json(on.time) : json(nullptr);
      j["angle_deg"] = on.found ? json(on.angle * 180.0 / std::numbers::pi) : json(nullptr);
      j["rolling_to_sliding"] = on.found ? json(on.ratio) : json(nullptr);
      j["mode"] = on.found ? json(on.ratio > 0.5 ? "rolled" : "slid") : json(nullptr);
    } else if (m.type == "heap") {
      heap_summary(m, sim.particles(), j);
    }
    out[m.name] = j;
  }
  return out;
}

void Measurements::write_files(const std::string& dir) const {
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    if (specs_[k].type != "piston") continue;
    const Piston& p = piston_[k];
    std::string csv = "time_s,displacement_m,force_N\n";
    for (std::size_t q = 0; q < p.t.size(); ++q) csv += fmt::format("{:.9g},{:.9g},{:.9g}\n", p.t[q], p.disp[q], p.force[q]);
    write_file_atomic(dir + "/" + specs_[k].name + ".csv", csv);
  }
}

template <class Archive> void Measurements::serialize(Archive& ar) {
  ar(time_);
  ar.vec(last_);
  for (std::size_t k = 0; k < specs_.size(); ++k) {
    ar.vec(series_t_[k]);
    ar.vec(series_m_[k]);
    Rebound& rb = rebound_[k];
    ar.vec(rb.id);
    for (auto* v : {&rb.x0, &rb.xc, &rb.vin, &rb.xlo, &rb.xap, &rb.vlo}) ar.vec(*v);
    ar.vec(rb.phase);
    if constexpr (Archive::reading) rb.slot.clear();
    Onset& on = onset_[k];
    ar.template as<std::uint8_t>(on.started);
    ar.template as<std::uint8_t>(on.found);
    ar(on.time, on.angle, on.ratio);
    ar.vec(on.id);
    ar.vec(on.ref);
    if constexpr (Archive::reading) on.slot.clear();
    Piston& p = piston_[k];
    ar(p.d0);
    ar.template as<std::uint8_t>(p.have_d0);
    ar.vec(p.t);
    ar.vec(p.disp);
    ar.vec(p.force);
  }
}

template void Measurements::serialize(Writer&);
template void Measurements::serialize(Reader&);

} // namespace rubble
