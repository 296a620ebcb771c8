#include "rubble/study/machine.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/geometry/generator_table.hpp"
#include "rubble/geometry/mass_properties.hpp"
#include "rubble/geometry/obj.hpp"
#include "rubble/geometry/stl.hpp"
#include "rubble/io/vtk_writer.hpp"

namespace rubble {

namespace {

/// Polygon where a plane cuts the domain box, as triangles (for drawing an infinite plane).
void plane_in_box(Vec3 p, Vec3 n, Vec3 lo, Vec3 hi, std::vector<Vec3>& verts,
                  std::vector<std::array<std::uint32_t, 3>>& tris) {
  const Vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
                     {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}};
  const int e[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  std::vector<Vec3> pts;
  for (const auto& ed : e) {
    const double da = dot(c[ed[0]] - p, n), db = dot(c[ed[1]] - p, n);
    if ((da < 0) == (db < 0) || da == db) continue;
    const double s = da / (da - db);
    pts.push_back(c[ed[0]] + s * (c[ed[1]] - c[ed[0]]));
  }
  if (pts.size() < 3) return;
  Vec3 m{};
  for (const auto& q : pts) m += q;
  m = (1.0 / static_cast<double>(pts.size())) * m;
  const Vec3 u = (1.0 / norm(pts[0] - m)) * (pts[0] - m);
  const Vec3 v = cross(n, u);
  std::sort(pts.begin(), pts.end(), [&](Vec3 a, Vec3 b) {
    return std::atan2(dot(a - m, v), dot(a - m, u)) < std::atan2(dot(b - m, v), dot(b - m, u));
  });
  const auto base = static_cast<std::uint32_t>(verts.size());
  verts.insert(verts.end(), pts.begin(), pts.end());
  for (std::uint32_t k = 1; k + 1 < pts.size(); ++k) tris.push_back({base, base + k, base + k + 1});
}

using Triangles = std::vector<std::array<Vec3, 3>>;

Triangles entry_triangles(const GeometrySpec& g) {
  if (g.type == "plate") return {{g.corners[0], g.corners[1], g.corners[2]}, {g.corners[0], g.corners[2], g.corners[3]}};
  if (g.type == "triangle") return {{g.corners[0], g.corners[1], g.corners[2]}};
  if (g.type == "mesh") {
    try {
      return read_mesh(g.file, {g.scale, g.rotate, g.translate}).triangles;
    } catch (const InputError& e) { // the mesh's own message, with the entry that reads it
      throw InputError(fmt::format("{} ('{}'): {}", g.where, g.name, e.what()));
    }
  }
  if (g.type == "generator")
    return place_mesh(generate(g.generator, g.parameters), {g.scale, g.rotate, g.translate}).triangles;
  throw InputError(fmt::format("geometry '{}': type '{}' cannot be a machine part", g.name, g.type));
}

/// Copy k of an entry: turned by 2 pi k / count about the copies' axis.
struct Turn {
  Mat3 rot;
  Vec3 point;
  Vec3 operator()(Vec3 p) const { return rot * (p - point) + point; }
  Vec3 dir(Vec3 v) const { return rot * v; }
};

MotionLaw turned(MotionLaw m, const Turn& t) {
  m.axis = t.dir(m.axis);
  m.point = t(m.point);
  m.velocity = t.dir(m.velocity);
  return m;
}

/// Where the torque columns of a part are taken: its reference point and, when it has one,
/// its axis (world coordinates, now).
struct PartFrame {
  Vec3 point;
  bool has_axis = false;
  Vec3 axis;
};

PartFrame part_frame(const Part& p) {
  if (p.hinged) {
    const HingeSpec& h = p.hinge;
    // the carrier's pose is not kept here: the pin in world coordinates follows from the part
    // pose, which maps the rest pin to its current place (the hinge turns about it)
    return {p.pose.rot * h.pin + p.pose.d, true, p.pose.rot * h.axis};
  }
  for (const auto& m : p.motion)
    if (m.kind == MotionKind::Rotation || m.kind == MotionKind::Swing) return {m.point, true, m.axis};
  return {p.pose.rot * p.centre + p.pose.d, false, {}};
}

/// Columns of part p in a sample_parts() row.
std::size_t part_columns(const Part& p) { return part_frame(p).has_axis ? 10 : 9; }

} // namespace

void build_machine(Simulation& sim, const Scenario& sc) {
  std::map<std::string, std::vector<std::uint32_t>> part_of;
  for (const auto& g : sc.geometry) {
    if (g.type == "box") {
      sim.add_box(g.min, g.max, g.material, g.open);
      continue;
    }
    if (g.type == "plane") {
      sim.add_plane(g.point, g.normal, g.material);
      continue;
    }
    const Triangles base = entry_triangles(g);
    const int n = g.copies.count;
    for (int k = 0; k < n; ++k) {
      const Turn t{rotation_matrix(g.copies.axis, 2 * M_PI * k / n), g.copies.point};
      Triangles tris = base;
      if (k > 0)
        for (auto& tr : tris)
          for (auto& v : tr) v = t(v);
      const std::string name = n > 1 ? fmt::format("{}.{}", g.name, k + 1) : g.name;
      auto pick = [&](const std::string& other) {
        const auto& v = part_of.at(other);
        return v.size() == static_cast<std::size_t>(n) ? v[static_cast<std::size_t>(k)] : v.front();
      };
      std::uint32_t part = 0;
      if (g.hinge.enabled) {
        const HingeInput& hi = g.hinge;
        HingeSpec h;
        h.carrier = hi.carrier.empty() ? 0 : pick(hi.carrier);
        h.pin = t(hi.pin);
        h.axis = t.dir(hi.axis);
        if (hi.density > 0) {
          try {
            const MassProperties mp = mass_properties(TriangleMesh{tris}, hi.density);
            h.mass = mp.mass;
            h.centroid = mp.centroid;
            h.inertia.a = mp.inertia;
          } catch (const InputError& e) {
            throw InputError(fmt::format("hinge of '{}': {}", name, e.what()));
          }
        } else {
          h.mass = hi.mass;
          h.centroid = t(hi.centroid);
          const auto& I = hi.inertia;
          Mat3 ib;
          ib.a = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
          h.inertia = t.rot * ib * transpose(t.rot);
        }
        h.angle_min = hi.angle_min;
        h.angle_max = hi.angle_max;
        h.stop_restitution = hi.stop_restitution;
        h.damping = hi.damping;
        h.angle0 = hi.angle0;
        h.rate0 = hi.rate0;
        part = sim.add_hinged_part(name, h);
      } else if (!g.attach.empty()) {
        part = pick(g.attach);
      } else {
        std::vector<MotionLaw> laws;
        for (const auto& m : g.motion) laws.push_back(k > 0 ? turned(m, t) : m);
        part = sim.add_part(name, laws);
      }
      sim.add_mesh(tris, g.material, part);
      part_of[g.name].push_back(part);
    }
  }
  if (sc.output.wear_coefficient >= 0) sim.enable_wear(sc.output.wear_coefficient);
}

double part_max_speed(const Simulation& sim, std::size_t k) {
  const auto& parts = sim.parts();
  const auto& walls = sim.walls();
  // largest distance of each part's rest vertices from a point / an axis
  auto reach = [&](std::size_t part, const MotionLaw& m) {
    double r = 0;
    for (const auto& w : walls) {
      if (w.part != part || w.kind != WallKind::Triangle) continue;
      for (Vec3 v : {w.point, w.b, w.c}) {
        const Vec3 d = v - m.point;
        r = std::max(r, norm(d - dot(d, m.axis) * m.axis));
      }
    }
    return r;
  };
  const Part& p = parts[k];
  const auto& laws = p.hinged ? parts[p.hinge.carrier].motion : p.motion;
  double v = 0; // a sum over the laws bounds their composition
    for (const auto& m : laws) {
      switch (m.kind) {
      case MotionKind::Rotation: v += std::fabs(m.rate) * reach(k, m); break;
      case MotionKind::Translation: v += norm(m.velocity); break;
      case MotionKind::Oscillation: v += std::fabs(m.amplitude) * 2 * M_PI * m.frequency; break;
      case MotionKind::Swing: v += 0.5 * std::fabs(m.angle_max - m.angle_min) * 2 * M_PI * m.frequency * reach(k, m); break;
      }
    }
  return v;
}

double max_wall_speed(const Simulation& sim) {
  double vmax = 0;
  for (std::size_t k = 1; k < sim.parts().size(); ++k) vmax = std::max(vmax, part_max_speed(sim, k));
  return vmax;
}

double scenario_skin(double r_min, double r_resolved, double v_max, double dt) {
  const double by_speed = 2 * kSkinBuildSteps * v_max * dt;
  return std::max(default_skin(r_min), std::min(by_speed, kSkinMaxRadii * r_resolved));
}

std::vector<double> sample_parts(const Simulation& sim) {
  std::vector<double> out;
  const auto& parts = sim.parts();
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const Part& p = parts[k];
    const PartFrame f = part_frame(p);
    const Vec3 tau = p.torque - cross(f.point, p.force); // about the reference point
    out.insert(out.end(), {p.force.x, p.force.y, p.force.z, tau.x, tau.y, tau.z});
    if (f.has_axis) out.push_back(dot(tau, f.axis));
    out.insert(out.end(), {p.power, p.energy, p.hinged ? p.theta : 0.0});
  }
  return out;
}

std::size_t part_row_length(const Simulation& sim) {
  std::size_t n = 0;
  for (std::size_t k = 1; k < sim.parts().size(); ++k) n += part_columns(sim.parts()[k]);
  return n;
}

std::string part_columns_header(const Simulation& sim) {
  std::string h;
  const auto& parts = sim.parts();
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const std::string& n = parts[k].name;
    h += fmt::format(",{0}_fx_N,{0}_fy_N,{0}_fz_N,{0}_tx_Nm,{0}_ty_Nm,{0}_tz_Nm", n);
    if (part_frame(parts[k]).has_axis) h += fmt::format(",{}_axial_torque_Nm", n);
    h += fmt::format(",{0}_power_W,{0}_energy_J,{0}_angle_rad", n);
  }
  return h;
}

nlohmann::json parts_summary(const Simulation& sim, const std::vector<std::vector<double>>& samples) {
  nlohmann::json out = nlohmann::json::array();
  const auto& parts = sim.parts();
  const auto& wear = sim.wear();
  const auto& walls = sim.walls();
  std::size_t c = 0; // the part's first column in a row
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const Part& p = parts[k];
    const std::size_t nc = part_columns(p);
    const bool axial = nc == 10;
    const std::size_t pw = axial ? c + 7 : c + 6; // power column
    double peak_f = 0, peak_t = 0, peak_a = 0, peak_p = 0, sum_a = 0;
    for (const auto& s : samples) {
      if (s.size() < c + nc) continue;
      peak_f = std::max(peak_f, std::sqrt(s[c] * s[c] + s[c + 1] * s[c + 1] + s[c + 2] * s[c + 2]));
      peak_t = std::max(peak_t, std::sqrt(s[c + 3] * s[c + 3] + s[c + 4] * s[c + 4] + s[c + 5] * s[c + 5]));
      if (axial) {
        peak_a = std::max(peak_a, std::fabs(s[c + 6]));
        sum_a += s[c + 6];
      }
      peak_p = std::max(peak_p, s[pw]);
    }
    c += nc;
    const double t = sim.time();
    nlohmann::json j = {{"name", p.name},
                        {"kind", p.hinged ? "hinged" : (p.moving ? "moving" : "fixed")},
                        {"drive_energy_J", p.energy},
                        {"mean_power_W", t > 0 ? p.energy / t : 0.0},
                        {"peak_power_W", peak_p},
                        {"peak_torque_Nm", peak_t},
                        {"peak_force_N", peak_f}};
    if (axial) {
      j["mean_axial_torque_Nm"] = samples.empty() ? 0.0 : sum_a / static_cast<double>(samples.size());
      j["peak_axial_torque_Nm"] = peak_a;
    }
    if (p.hinged) j["angle_rad"] = p.theta;
    if (sim.wear_enabled()) {
      double vol = 0, depth = 0, en = 0, et = 0;
      for (std::size_t e = 0; e < walls.size(); ++e) {
        if (walls[e].part != k || walls[e].kind != WallKind::Triangle) continue;
        vol += wear[e].volume;
        en += wear[e].normal_energy;
        et += wear[e].shear_energy;
        const double area = element_area(walls[e]);
        depth = std::max(depth, wear[e].volume / area);
      }
      j["wear_volume_m3"] = vol;
      j["max_wear_depth_m"] = depth;
      j["normal_contact_energy_J"] = en;
      j["shear_contact_energy_J"] = et;
    }
    out.push_back(j);
  }
  return out;
}

void write_part_stls(const std::string& dir, const Simulation& sim, std::uint64_t frame) {
  const auto& parts = sim.parts();
  std::vector<TriangleMesh> meshes(parts.size());
  for (const auto& w : sim.walls())
    if (w.kind == WallKind::Triangle) meshes[w.part].triangles.push_back({w.point, w.b, w.c});
  for (std::size_t k = 0; k < parts.size(); ++k)
    if (!meshes[k].triangles.empty())
      write_stl(fmt::format("{}/{}_{:06d}.stl", dir, parts[k].name, frame), meshes[k], true);
}

void write_walls_vtu(const std::string& path, const Simulation& sim, Vec3 lo, Vec3 hi) {
  std::vector<Vec3> verts;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::int64_t> wall_id;
  std::vector<std::int32_t> part;
  std::vector<double> vol, depth, en, et;
  const auto& walls = sim.walls();
  const bool wear = sim.wear_enabled();
  for (std::size_t e = 0; e < walls.size(); ++e) {
    const WallElement& w = walls[e];
    const std::size_t before = tris.size();
    double area = 0;
    if (w.kind == WallKind::Plane) {
      plane_in_box(w.point, w.normal, lo, hi, verts, tris);
    } else {
      const auto b = static_cast<std::uint32_t>(verts.size());
      verts.insert(verts.end(), {w.point, w.b, w.c});
      tris.push_back({b, b + 1, b + 2});
      area = element_area(w);
    }
    for (std::size_t k = before; k < tris.size(); ++k) {
      wall_id.push_back(static_cast<std::int64_t>(w.id));
      part.push_back(static_cast<std::int32_t>(w.part));
      if (wear) {
        const TriangleWear& tw = sim.wear()[e];
        vol.push_back(tw.volume);
        depth.push_back(area > 0 ? tw.volume / area : 0.0);
        en.push_back(tw.normal_energy);
        et.push_back(tw.shear_energy);
      }
    }
  }
  std::vector<VtkArray> cells{VtkArray::scalar("wall", std::move(wall_id)), VtkArray::scalar("part", std::move(part))};
  if (wear) {
    cells.push_back(VtkArray::scalar("wear_volume_m3", std::move(vol)));
    cells.push_back(VtkArray::scalar("wear_depth_m", std::move(depth)));
    cells.push_back(VtkArray::scalar("normal_energy_J", std::move(en)));
    cells.push_back(VtkArray::scalar("shear_energy_J", std::move(et)));
  }
  write_vtu_triangles(path, verts, tris, cells);
}

} // namespace rubble
