/// \file
/// Simulation: machine parts (prescribed motion, hinged bodies), their forces, power and wear.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/archive.hpp"
#include "rubble/sim/simulation.hpp"
#include "rubble/sim/wall_contact.hpp"

namespace rubble {

namespace {

Mat3 outer_inertia(const Mat3& rot, const Mat3& ic) { return rot * ic * transpose(rot); }

/// Inertia about a point at offset r from the centre of mass (parallel axis theorem).
Mat3 shifted(const Mat3& ic, double m, Vec3 r) {
  Mat3 i = ic;
  const double rr = norm2(r);
  const double rv[3] = {r.x, r.y, r.z};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) i(a, b) += m * ((a == b ? rr : 0.0) - rv[a] * rv[b]);
  return i;
}

double frobenius(const Mat3& a, const Mat3& b) {
  double s = 0;
  for (int k = 0; k < 9; ++k) s += (a.a[k] - b.a[k]) * (a.a[k] - b.a[k]);
  return std::sqrt(s);
}

} // namespace

std::uint32_t Simulation::add_part(const std::string& name, std::vector<MotionLaw> motion) {
  for (const auto& m : motion) {
    if (m.kind == MotionKind::Rotation || m.kind == MotionKind::Swing || m.kind == MotionKind::Oscillation) {
      const double l = norm(m.axis);
      if (!(std::fabs(l - 1) < 1e-9)) throw InputError(fmt::format("part '{}': motion axis must be a unit vector", name));
    }
    if (m.kind == MotionKind::Rotation && !(m.ramp >= 0))
      throw InputError(fmt::format("part '{}': ramp = {} s, must be >= 0", name, m.ramp));
    if (!(m.stop >= m.start)) throw InputError(fmt::format("part '{}': motion stops before it starts", name));
  }
  Part p;
  p.name = name;
  p.moving = !is_static(motion);
  p.motion = std::move(motion);
  p.pose = p.at_build = evaluate(p.motion, time_);
  parts_.push_back(std::move(p));
  any_moving_ = any_moving_ || parts_.back().moving;
  wall_index_dirty_ = true;
  part_acc_.clear();
  xpart_acc_.clear();
  return static_cast<std::uint32_t>(parts_.size() - 1);
}

std::uint32_t Simulation::add_hinged_part(const std::string& name, HingeSpec h) {
  if (h.carrier >= parts_.size())
    throw InputError(fmt::format("hinged part '{}': carrier part {} does not exist (add it first)", name, h.carrier));
  if (parts_[h.carrier].hinged) throw InputError(fmt::format("hinged part '{}': its carrier is itself hinged", name));
  const double l = norm(h.axis);
  if (!(l > 0) || !std::isfinite(l)) throw InputError(fmt::format("hinged part '{}': pin axis must be non-zero", name));
  h.axis = (1.0 / l) * h.axis;
  if (!(h.mass > 0)) throw InputError(fmt::format("hinged part '{}': mass = {} kg, must be > 0", name, h.mass));
  const Vec3 r = h.centroid - h.pin;
  const Mat3 ip = shifted(h.inertia, h.mass, r);
  if (!(dot(h.axis, ip * h.axis) > 0))
    throw InputError(fmt::format("hinged part '{}': moment of inertia about the pin must be > 0", name));
  if (!(h.damping >= 0)) throw InputError(fmt::format("hinged part '{}': damping must be >= 0", name));
  if (!(h.angle_min <= h.angle0 && h.angle0 <= h.angle_max))
    throw InputError(fmt::format("hinged part '{}': initial angle outside its stops", name));
  Part p;
  p.name = name;
  p.hinged = true;
  p.moving = true;
  p.hinge = h;
  p.theta = h.angle0;
  p.theta_dot = h.rate0;
  parts_.push_back(std::move(p));
  any_moving_ = true;
  wall_index_dirty_ = true;
  part_acc_.clear();
  xpart_acc_.clear();
  return static_cast<std::uint32_t>(parts_.size() - 1);
}

void Simulation::enable_wear(double archard) {
  if (!(archard >= 0)) throw InputError(fmt::format("wear coefficient = {} 1/Pa, must be >= 0", archard));
  wear_on_ = true;
  archard_ = archard;
  wear_.assign(walls_.size(), TriangleWear{});
}

std::uint32_t Simulation::add_mesh(const std::vector<std::array<Vec3, 3>>& triangles, const std::string& material,
                                   std::uint32_t part) {
  if (part >= parts_.size()) throw InputError(fmt::format("mesh: part {} does not exist", part));
  const std::uint32_t g = next_group_++;
  const std::size_t first = walls_.size();
  // weld vertices on a grid of 1e-9 of the mesh size
  double ext = 0;
  for (const auto& t : triangles)
    for (const Vec3& v : t) ext = std::max({ext, std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  const double q = std::max(ext, 1e-30) * 1e-9;
  std::map<std::tuple<long long, long long, long long>, std::uint32_t> weld;
  std::vector<std::array<std::uint32_t, 3>> tv(triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const Vec3 v = triangles[k][c];
      const auto key = std::make_tuple(std::llround(v.x / q), std::llround(v.y / q), std::llround(v.z / q));
      tv[k][c] = weld.emplace(key, static_cast<std::uint32_t>(weld.size())).first->second;
    }
  }
  for (const auto& t : triangles) add_triangle(t[0], t[1], t[2], material, g);
  // edges: (low vertex, high vertex) -> triangles; an edge of two triangles links them
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, int>>> edges;
  for (std::size_t k = 0; k < tv.size(); ++k)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tv[k][e], b = tv[k][(e + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({static_cast<std::uint32_t>(k), e});
    }
  for (const auto& [key, list] : edges) {
    if (list.size() != 2) continue; // boundary or non-manifold: its contacts always count
    walls_[first + list[0].first].nbr[list[0].second] = static_cast<std::uint32_t>(first + list[1].first);
    walls_[first + list[1].first].nbr[list[1].second] = static_cast<std::uint32_t>(first + list[0].first);
  }
  // vertices: global CSR of incident triangles
  const std::size_t base = vtx_begin_.empty() ? 0 : vtx_begin_.size() - 1;
  if (vtx_begin_.empty()) vtx_begin_.push_back(0);
  std::vector<std::vector<std::uint32_t>> inc(weld.size());
  for (std::size_t k = 0; k < tv.size(); ++k)
    for (int c = 0; c < 3; ++c) inc[tv[k][c]].push_back(static_cast<std::uint32_t>(first + k));
  for (const auto& l : inc) {
    vtx_items_.insert(vtx_items_.end(), l.begin(), l.end());
    vtx_begin_.push_back(static_cast<Index>(vtx_items_.size()));
  }
  for (std::size_t k = 0; k < tv.size(); ++k)
    for (int c = 0; c < 3; ++c) walls_[first + k].vtx[c] = static_cast<std::uint32_t>(base + tv[k][c]);
  // the part and the rest pose (its bounding sphere comes with the wall index)
  for (std::size_t e = first; e < walls_.size(); ++e) {
    walls_[e].part = part;
    rest_[e] = walls_[e];
  }
  wall_index_dirty_ = true;
  return g;
}

void Simulation::ensure_wall_index() {
  // no particles, nothing to search for (and no radius to size the cells: 1e-6 m cells would
  // take hours to fill); the index is built with the first particles
  if (ps_.size() == 0) return;
  double rmax = 0;
  for (std::size_t i = 0; i < ps_.size(); ++i) rmax = std::max(rmax, ps_.radius()[i]);
  const double want = std::max(2.0 * (rmax + cfg_.skin), 1e-6);
  // the grid is kept while its cell stays within a factor 2 of what the particles need
  if (!wall_index_dirty_ && wall_index_.cell() >= 0.5 * want && wall_index_.cell() <= 2 * want) return;
  wall_index_.build(rest_, parts_.size(), want);
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    wall_index_.set_pose(p, parts_[p].pose);
    parts_[p].centre = wall_index_.centre(p);
    parts_[p].radius = wall_index_.radius(p);
  }
  wall_index_dirty_ = false;
}

void Simulation::hinge_drift() {
  const double dt = cfg_.dt;
  for (Part& p : parts_) {
    if (!p.hinged) continue;
    p.theta_dot += 0.5 * dt * p.theta_ddot;
    p.theta += dt * p.theta_dot;
    const HingeSpec& h = p.hinge;
    // a stop takes the rate (keeping -restitution of it); the kinetic energy of the swing it
    // absorbs, I_pin (rate^2 - rate'^2) / 2, is dissipated in the carrier, whose drive pays it
    const double before = p.theta_dot;
    if (p.theta > h.angle_max) {
      p.theta = h.angle_max;
      if (p.theta_dot > 0) p.theta_dot *= -h.stop_restitution;
    } else if (p.theta < h.angle_min) {
      p.theta = h.angle_min;
      if (p.theta_dot < 0) p.theta_dot *= -h.stop_restitution;
    }
    p.energy += 0.5 * p.pin_inertia * (before * before - p.theta_dot * p.theta_dot);
  }
}

void Simulation::move_parts(double t) {
  pose_parts(t);
  place_walls(true);
}

void Simulation::pose_parts(double t) {
  if (!any_moving_) return;
  for (std::size_t k = 1; k < parts_.size(); ++k) {
    Part& p = parts_[k];
    if (!p.moving) continue;
    if (p.hinged) {
      const HingeSpec& h = p.hinge;
      p.pose = compose(parts_[h.carrier].pose, rotation_about(h.pin, h.axis, p.theta, p.theta_dot, p.theta_ddot));
    } else {
      p.pose = evaluate(p.motion, t);
    }
    wall_index_.set_pose(k, p.pose);
  }
}

void Simulation::place_walls(bool all) const {
  if (!any_moving_) return;
  const Part* parts = parts_.data();
  auto place = [&](std::size_t e) {
    const WallElement& r = rest_[e];
    const Part& p = parts[r.part];
    if (!p.moving) return;
    place_element(r, p.pose, walls_[e]);
  };
  if (all) {
    const std::size_t nw = walls_.size();
#pragma omp parallel for schedule(static) if (nw > 4096)
    for (std::size_t e = 0; e < nw; ++e) place(e);
    walls_partial_ = false;
    return;
  }
  // only the moving elements that the wall lists hold; the neighbours that the contact filter
  // reads beside them (across an edge, around a vertex) it places itself when it reads them
  // (WallPoses, wall_contact.hpp), and the rest are placed when something reads them
  // (sync_walls)
  if (live_walls_version_ != nl_.wall_list_version()) {
    live_walls_version_ = nl_.wall_list_version();
    std::vector<unsigned char> mark(walls_.size(), 0);
    const Index* we = nl_.wall_element();
    for (std::size_t k = 0; k < nl_.num_wall_pairs(); ++k)
      if (parts_[rest_[we[k]].part].moving) mark[we[k]] = 1;
    live_walls_.clear();
    for (std::size_t e = 0; e < mark.size(); ++e)
      if (mark[e]) live_walls_.push_back(static_cast<WallSlot>(e));
  }
  for (const WallSlot e : live_walls_) place(e);
  walls_partial_ = true;
}

void Simulation::copy_part_states(std::vector<RigidState>& pose, std::vector<unsigned char>& moving) const {
  pose.resize(parts_.size());
  moving.resize(parts_.size());
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    pose[p] = parts_[p].pose;
    moving[p] = parts_[p].moving ? 1 : 0;
  }
}

double Simulation::part_moved(const Part& p) {
  if (!p.moving) return 0;
  const Vec3 dc = (p.pose.rot * p.centre + p.pose.d) - (p.at_build.rot * p.centre + p.at_build.d);
  // a point within `radius` of the centre moves by at most 2 sin(phi / 2) radius relative to
  // it (phi: the angle between the two poses), and |R - R0|_F = 2 sqrt(2) sin(phi / 2)
  return norm(dc) + frobenius(p.pose.rot, p.at_build.rot) * M_SQRT1_2 * p.radius;
}

double Simulation::part_displacement() const {
  double m = 0;
  for (const Part& p : parts_) m = std::max(m, part_moved(p));
  return m;
}

void Simulation::mark_parts_built() {
  for (Part& p : parts_) p.at_build = p.pose;
}

void Simulation::rebuild_moved_part_walls() {
  // Only the parts that moved since their last search: a crusher's grate, liners and housing
  // keep their entries while the rotor and hammers are searched again. One part moved half the
  // skin (the caller's test); every part that moved a quarter of it goes too, so that parts
  // moving together (a rotor and its hammers) stay together instead of each ordering searches
  // of its own at its own time. Each part's own pose at its search is the criterion's
  // reference (Part::at_build, checkpointed).
  std::vector<char> moved(parts_.size(), 0);
  for (std::size_t k = 0; k < parts_.size(); ++k) moved[k] = 4 * part_moved(parts_[k]) > nl_.config().skin ? 1 : 0;
  nl_.rebuild_walls(ps_, walls_, wall_index_, moved);
  for (std::size_t k = 0; k < parts_.size(); ++k)
    if (moved[k]) parts_[k].at_build = parts_[k].pose;
}

void Simulation::finish_parts_step(bool advance) {
  const std::size_t np = parts_.size();
  const std::size_t nc = nl_.num_chunks();
  const double dt = cfg_.dt;
  // exact sums: each part's force and torque over the chunks, then over the MPI ranks
  std::vector<Fixed> xs;
  if (cfg_.exact_sums) {
    xs.assign(6 * np, 0);
    for (std::size_t k = 0; k < np; ++k)
      for (std::size_t c = 0; c < nc; ++c) {
        const FixedVec3& a = xpart_acc_[c * part_stride_ + 2 * k];
        const FixedVec3& b = xpart_acc_[c * part_stride_ + 2 * k + 1];
        xs[6 * k] += a.x, xs[6 * k + 1] += a.y, xs[6 * k + 2] += a.z;
        xs[6 * k + 3] += b.x, xs[6 * k + 4] += b.y, xs[6 * k + 5] += b.z;
      }
    reduce_exact(xs);
  }
  for (std::size_t k = 0; k < np; ++k) {
    Vec3 f{}, t{};
    if (cfg_.exact_sums) {
      f = to_double(FixedVec3{xs[6 * k], xs[6 * k + 1], xs[6 * k + 2]});
      t = to_double(FixedVec3{xs[6 * k + 3], xs[6 * k + 4], xs[6 * k + 5]});
    } else {
      for (std::size_t c = 0; c < nc; ++c) {
        f += part_acc_[c * part_stride_ + 2 * k];
        t += part_acc_[c * part_stride_ + 2 * k + 1];
      }
    }
    parts_[k].force = f;
    parts_[k].torque = t;
  }
  const Vec3 g = cfg_.gravity;
  for (std::size_t k = 1; k < np; ++k) {
    Part& p = parts_[k];
    if (!p.moving) continue;
    if (p.hinged) {
      const HingeSpec& h = p.hinge;
      const RigidState& cs = parts_[h.carrier].pose;
      const Vec3 ax = cs.rot * h.axis;
      const Vec3 pin = cs.rot * h.pin + cs.d;
      const RigidState hs = compose(cs, rotation_about(h.pin, h.axis, p.theta, p.theta_dot, 0.0));
      const Vec3 c = hs.rot * h.centroid + hs.d;
      const Vec3 r = c - pin;
      const Mat3 ip = shifted(outer_inertia(hs.rot, h.inertia), h.mass, r);
      const Vec3 tau = (p.torque - cross(pin, p.force)) + cross(r, h.mass * g);
      const Vec3 w = hs.w;
      const Vec3 a_pin = point_acceleration(cs, pin);
      const double num = dot(ax, tau) - h.damping * p.theta_dot - dot(ax, ip * (cs.alpha + p.theta_dot * cross(cs.w, ax))) -
                         dot(ax, cross(w, ip * w)) - h.mass * dot(ax, cross(r, a_pin));
      p.pin_inertia = dot(ax, ip * ax);
      p.theta_ddot = num / p.pin_inertia;
      if (advance) p.theta_dot += 0.5 * dt * p.theta_ddot;
      p.pose = compose(cs, rotation_about(h.pin, h.axis, p.theta, p.theta_dot, p.theta_ddot));
      // mechanical energy of the body; the pin hands the carrier's work to it
      const Vec3 vc = point_velocity(p.pose, c);
      const Mat3 icw = outer_inertia(p.pose.rot, h.inertia);
      const double e = 0.5 * h.mass * norm2(vc) + 0.5 * dot(p.pose.w, icw * p.pose.w) - h.mass * dot(g, c);
      // the drive also pays what the pin friction dissipates
      if (advance) p.energy += e - p.mech_energy + h.damping * p.theta_dot * p.theta_dot * dt;
      p.mech_energy = e;
    }
    const Vec3 tau_d = p.torque - cross(p.pose.d, p.force);
    p.power = -(dot(p.force, p.pose.v) + dot(tau_d, p.pose.w));
    if (advance) p.energy += p.power * dt;
  }
  if (wear_on_ && advance) {
    if (wear_.size() != walls_.size()) wear_.resize(walls_.size());
    const Index* we = nl_.wall_element();
    if (cfg_.exact_sums) {
      // each element's step sum exact, then added to its total (time order: restarts stay exact)
      // and cleared; the table stays zero between steps
      if (xwear_.size() != walls_.size()) xwear_.assign(walls_.size(), {});
      for (std::size_t k = 0; k < nl_.num_wall_pairs(); ++k)
        for (int q = 0; q < 3; ++q) xwear_[we[k]][q] += to_fixed(wear_slot_[3 * k + q]);
      auto add_step = [&](std::size_t e) {
        auto& s = xwear_[e];
        if (s[0] == 0 && s[1] == 0 && s[2] == 0) return; // untouched, or added already
        wear_[e].normal_energy += to_double(s[0]);
        wear_[e].shear_energy += to_double(s[1]);
        wear_[e].volume += to_double(s[2]);
        s = {};
      };
      if (distributed()) {
        // other ranks' particles may have touched an element too: every rank's touched
        // elements (index and the three sums; few of a mesh's elements a step), added on every
        // rank in any order (exact sums), then each element's step sum added once
        std::vector<Fixed> mine;
        for (std::size_t k = 0; k < nl_.num_wall_pairs(); ++k) {
          auto& sum = xwear_[we[k]];
          if (sum[0] == 0 && sum[1] == 0 && sum[2] == 0) continue; // untouched, or taken already
          mine.insert(mine.end(), {static_cast<Fixed>(we[k]), sum[0], sum[1], sum[2]});
          sum = {};
        }
        const std::vector<Fixed> all = gather_all(std::span<const Fixed>(mine));
        for (std::size_t q = 0; q + 3 < all.size(); q += 4)
          for (int c = 0; c < 3; ++c) xwear_[static_cast<std::size_t>(all[q])][c] += all[q + 1 + c];
        for (std::size_t q = 0; q + 3 < all.size(); q += 4) add_step(static_cast<std::size_t>(all[q]));
      } else { // only the elements of this step's wall pairs
        for (std::size_t k = 0; k < nl_.num_wall_pairs(); ++k) add_step(we[k]);
      }
    } else {
      for (std::size_t k = 0; k < nl_.num_wall_pairs(); ++k) {
        TriangleWear& tw = wear_[we[k]];
        tw.normal_energy += wear_slot_[3 * k];
        tw.shear_energy += wear_slot_[3 * k + 1];
        tw.volume += wear_slot_[3 * k + 2];
      }
    }
  }
}

template <class Archive> void Simulation::serialize_parts(Archive& ar) {
  if (ar.count(parts_.size()) != parts_.size()) ar.fail("machine parts differ from the scenario's");
  for (Part& p : parts_) serialize(ar, p);
  // poses at the checkpoint's time; at_build keeps the rotation and offset only, which is all
  // the rebuild criterion reads
  if constexpr (Archive::reading) move_parts(time_);
  ar(contact_work_, replaced_work_);
  bool wear = wear_on_;
  ar.template as<std::uint8_t>(wear);
  if constexpr (Archive::reading)
    if (wear != wear_on_) ar.fail("wear output differs from the scenario's");
  if (wear) {
    const std::uint64_t n = ar.count(wear_.size());
    if constexpr (Archive::reading) {
      if (n != walls_.size()) ar.fail("wear table does not match the walls");
      wear_.resize(n);
    }
    for (auto& t : wear_) serialize(ar, t);
  }
}

template void Simulation::serialize_parts(Writer&);
template void Simulation::serialize_parts(Reader&);

} // namespace rubble
