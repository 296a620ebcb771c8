#include "rubble/study/scenario_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <zlib.h>

#include "rubble/analysis/size_distribution.hpp"
#include "rubble/analysis/stabilisation.hpp"
#include "rubble/contact/pair_params.hpp"
#include "rubble/core/error.hpp"
#include "rubble/core/threads.hpp"
#include "rubble/geometry/generator_table.hpp"
#include "rubble/geometry/obj.hpp"
#include "rubble/geometry/stl.hpp"
#include "rubble/io/atomic_file.hpp"
#include "rubble/io/archive.hpp"
#include "rubble/io/vtk_writer.hpp"
#include "rubble/io/xyz_reader.hpp"
#include "rubble/parallel/comm.hpp"
#include "rubble/study/machine.hpp"

namespace rubble {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'U', 'B', 'C', 'K', 'P', 'T', '1'};
constexpr std::uint32_t kFormat = 6; // 2: fines ledger as a size distribution, events by generation; 3: named fingerprint parts; 4: the energy replacements took (timeseries, simulation); 5: the list's levels of radii (updates without a build); 6: partial builds (their count, the particles renewed since the build)

std::string fmt_eta(double s) {
  const auto v = static_cast<long>(std::max(0.0, s) + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", v / 3600, (v / 60) % 60, v % 60);
}

// shortest text that reads back as the same double, so sums can be checked from the CSV
std::uint32_t crc_of(const char* data, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

std::string csv_num(double v) { return fmt::format("{}", v); }

} // namespace

ScenarioRun::ScenarioRun(Scenario sc, RunOptions opt) : sc_(std::move(sc)), opt_(std::move(opt)) {
  if (opt_.out_dir.empty()) opt_.out_dir = (fs::path("rubble-out") / sc_.name).string();
  build();
}

ScenarioRun::~ScenarioRun() = default;

std::string ScenarioRun::path(const std::string& name) const { return (fs::path(opt_.out_dir) / name).string(); }

void ScenarioRun::build() {
  // read the initial particle files first: the smallest particle (initial or fed) sets the
  // default skin and the time-step check
  std::vector<XyzFile> files;
  double rmin = 0;
  auto smallest = [&](double r) { rmin = rmin == 0 ? r : std::min(rmin, r); };
  for (const auto& p : sc_.particles) {
    files.push_back(read_xyz(p.file));
    for (const auto& q : files.back().particles) {
      if (q.material.empty() && p.material.empty())
        throw InputError(fmt::format("{}:{}: particle {} has no material column and the scenario gives no "
                                     "'material' for this file", p.file, q.line, q.id));
      smallest(q.radius);
    }
  }
  for (const auto& f : sc_.feed)
    for (const auto& c : f.size_classes)
      for (const auto& [mat, frac] : f.lithology)
        if (!fed_as_fines(sc_, c, mat)) smallest(0.5 * c.size);
  // the time step must also suit particles that only arrive later through a feed
  if (!sc_.force_dt)
    for (const auto& f : sc_.feed)
      for (const auto& [mat, frac] : f.lithology)
        for (const auto& c : f.size_classes) {
          if (fed_as_fines(sc_, c, mat)) continue; // never a particle
          const double tr = rayleigh_time(0.5 * c.size, sc_.materials[sc_.materials.id(mat)]);
          if (sc_.dt > kMaxRayleighFraction * tr)
            throw InputError(fmt::format("{}: time step {:.4g} s exceeds {:.0f} % of the Rayleigh time {:.4g} s of {} "
                                         "at d = {:.4g} m fed by '{}'; the largest allowed step is {:.4g} s "
                                         "(or set time.force_step: true)",
                                         sc_.file, sc_.dt, 100 * kMaxRayleighFraction, tr, mat, c.size, f.name,
                                         kMaxRayleighFraction * tr));
        }
  SimConfig cfg;
  cfg.dt = sc_.dt;
  cfg.gravity = sc_.gravity;
  cfg.rolling = sc_.rolling;
  cfg.limit_damping = sc_.limit_damping;
  cfg.force_dt = sc_.force_dt;
  cfg.skin = sc_.skin; // 0: set below from the machine's speeds (scenario_skin)
  cfg.list_updates = sc_.list_updates;
  cfg.partial_builds = sc_.partial_builds;
  if (opt_.distributed) {
    // exact sums make the results independent of the rank count; the scenario (and so the
    // checkpoint's fingerprint) says so, as a one-process run with them would
    sc_.exact_sums = true;
  }
  cfg.exact_sums = sc_.exact_sums;
  sim_ = std::make_unique<Simulation>(sc_.materials, cfg);
  if (opt_.distributed) sim_->distribute(Comm::world(), sc_.domain_min, sc_.domain_max);
  build_machine(*sim_, sc_);
  if (!(sc_.skin > 0)) {
    double r_resolved = rmin;
    if (sc_.breakage.enabled)
      for (const auto& [name, p] : sc_.breakage.materials) {
        const double d = smallest_fragment(p);
        if (d > 0) r_resolved = r_resolved > 0 ? std::min(r_resolved, 0.5 * d) : 0.5 * d;
      }
    sim_->set_skin(scenario_skin(rmin, r_resolved, fastest_speed(), sc_.dt));
  }
  sim_->enable_energy_audit();
  for (std::size_t k = 0; k < files.size(); ++k) load_xyz(*sim_, files[k], sc_.particles[k].file, sc_.particles[k].material);
  if (sc_.breakage.enabled) {
    BreakageSettings bs;
    bs.per_material.resize(sc_.materials.size());
    for (const auto& [name, p] : sc_.breakage.materials) bs.per_material[sc_.materials.id(name)] = p;
    bs.min_fragment = sc_.breakage.min_fragment;
    bs.seed = sc_.seed;
    bs.log_events = sc_.breakage.log;
    bs.fines_anchor = sc_.analysis.sieve_anchor;
    bs.rebreak_after = sc_.breakage.rebreak_after;
    breakage_ = std::make_unique<TavaresBreakage>(bs, *sim_);
    sim_->set_step_hook(breakage_.get());
    check_fragment_time_step();
  }
  const ParticleStore& ps = sim_->particles();
  for (std::size_t i = 0; i < ps.size(); ++i) initial_mass_ += ps.mass()[i];
  for (std::size_t k = 0; k < sc_.feed.size(); ++k) {
    feeders_.emplace_back(sc_.feed[k], k, sc_.seed, sc_.materials);
    // with breakage, feed below the resolved size of its lithology is fines from the start:
    // it goes to the fines ledger at its class size (docs/breakage.md, "Fines")
    if (!breakage_) continue;
    Feeder& f = feeders_.back();
    const std::size_t nl = f.spec().lithology.size();
    std::vector<char> fines(f.spec().size_classes.size() * nl, 0);
    for (std::size_t c = 0; c < f.spec().size_classes.size(); ++c)
      for (std::size_t l = 0; l < nl; ++l)
        fines[c * nl + l] = fed_as_fines(sc_, f.spec().size_classes[c], f.spec().lithology[l].first) ? 1 : 0;
    f.set_fines_classes(std::move(fines));
  }
  sink_mass_.assign(sc_.sinks.size(), 0.0);
  if (!sc_.measure.empty()) measure_ = std::make_unique<Measurements>(sc_.measure, *sim_, sc_.gravity);
}

double ScenarioRun::smallest_fragment(const breakage::TavaresParams& p) const {
  return sc_.breakage.min_fragment > 0 ? sc_.breakage.min_fragment : p.d_min;
}

double ScenarioRun::fastest_speed() const {
  const double height = sc_.domain_max.z - sc_.domain_min.z;
  double vfeed = 0;
  for (const auto& f : sc_.feed) vfeed = std::max(vfeed, norm(f.velocity));
  return max_wall_speed(*sim_) + vfeed + std::sqrt(2 * norm(sc_.gravity) * std::max(height, 0.0));
}

void ScenarioRun::check_fragment_time_step() {
  // Fragments are smaller than anything fed: the step must suit the smallest resolved
  // fragment (Rayleigh), and resolve its impact at the fastest speed in the machine. A Hertz
  // impact of a sphere on a wall at speed v lasts t_c = 2.868 (m^2 / (R E*^2 v))^(1/5)
  // (Johnson, Contact Mechanics, 11.4); with fewer than ~10 steps in it the integration
  // creates energy (measured: 4 steps per contact multiplied the kinetic energy 4.5x).
  const double vmax = fastest_speed();
  for (const auto& [name, p] : sc_.breakage.materials) {
    const Material& m = sc_.materials[sc_.materials.id(name)];
    const double d = smallest_fragment(p);
    if (!(d > 0)) continue;
    const double tr = rayleigh_time(0.5 * d, m);
    if (sc_.dt > kMaxRayleighFraction * tr && !sc_.force_dt)
      throw InputError(fmt::format("{}: time step {:.4g} s exceeds {:.0f} % of the Rayleigh time {:.4g} s of {} fragments "
                                   "of d = {:.4g} m (breakage.min_fragment, or d_min); the largest allowed step is "
                                   "{:.4g} s (or set time.force_step: true)",
                                   sc_.file, sc_.dt, 100 * kMaxRayleighFraction, tr, name, d, kMaxRayleighFraction * tr));
    if (!(vmax > 0)) continue;
    // the stiffest partner a fragment meets: the stiffest wall or particle material
    double estar = 0;
    for (MaterialId b = 0; b < sc_.materials.size(); ++b) {
      const Material& o = sc_.materials[b];
      estar = std::max(estar, effective_modulus(m.youngs_modulus, m.poisson_ratio, o.youngs_modulus, o.poisson_ratio));
    }
    const double r = 0.5 * d, mass = m.density * 4.0 / 3.0 * M_PI * r * r * r;
    const double tc = 2.868 * std::pow(mass * mass / (r * estar * estar * vmax), 0.2);
    const double steps = tc / sc_.dt;
    impact_checks_.push_back({name, d, vmax, tc, steps});
    if (steps < 8 && !sc_.force_dt)
      throw InputError(fmt::format("{}: a {} fragment of d = {:.4g} m hitting at {:.3g} m/s (fastest machine point + "
                                   "feed + free fall) is in contact {:.3g} s, only {:.1f} time steps; at least 8 are "
                                   "needed (20 recommended): lower the step to {:.3g} s, raise min_fragment, or set "
                                   "time.force_step: true",
                                   sc_.file, name, d, vmax, tc, steps, tc / 20));
    if (steps < 20 && !opt_.quiet)
      fmt::print(stderr, "warning: {}: a {} fragment of d = {:.4g} m hitting at {:.3g} m/s is in contact {:.3g} s, "
                         "{:.1f} time steps (20 recommended: step {:.3g} s)\n",
                 sc_.file, name, d, vmax, tc, steps, tc / 20);
  }
}

double ScenarioRun::mass_in_system() const { return sim_->live_mass(); }

const ParticleStore& ScenarioRun::measured_particles(std::optional<ParticleStore>& keep) const {
  // exact sums (every distributed run): every rank's particles in id order, on every rank
  if (!sim_->config().exact_sums) return sim_->particles();
  keep = sim_->gathered_particles(true);
  return *keep;
}

void ScenarioRun::apply_sinks() {
  const ParticleStore& ps = sim_->particles();
  const Vec3 lo = sc_.domain_min, hi = sc_.domain_max;
  const double t = sim_->time();
  std::vector<ProductRecord> out;
  const std::size_t ns = sc_.sinks.size();
  // whether a centre is outside the domain or in sink k: tests without branches (`&` and `|`
  // of the comparisons), so that the scan over every particle at every step, which nearly
  // always finds nothing, mispredicts nothing (a crusher run spent 5 % of its time here)
  auto outside = [&](Vec3 x) -> bool {
    return (x.x < lo.x) | (x.x > hi.x) | (x.y < lo.y) | (x.y > hi.y) | (x.z < lo.z) | (x.z > hi.z);
  };
  auto in_sink = [&](std::size_t k, Vec3 x) -> bool {
    const SinkSpec& s = sc_.sinks[k];
    if (s.plane) return dot(x - s.point, s.normal) > 0;
    return (x.x >= s.min.x) & (x.x <= s.max.x) & (x.y >= s.min.y) & (x.y <= s.max.y) & (x.z >= s.min.z) &
           (x.z <= s.max.z);
  };
  const Vec3* xs = ps.x();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3 x = xs[i];
    bool any = outside(x);
    for (std::size_t k = 0; k < ns; ++k) any |= in_sink(k, x);
    if (!any) continue;
    const auto ii = static_cast<Index>(i);
    if (!sim_->is_live(i)) continue; // MPI: on the owner
    // the domain first, then the first sink that holds it
    std::int32_t hit = outside(x) ? -1 : -2;
    for (std::size_t k = 0; k < ns && hit == -2; ++k)
      if (in_sink(k, x)) hit = static_cast<std::int32_t>(k);
    out.push_back({ps.id()[i], 2.0 * ps.radius()[i], ps.mass()[i], t, ps.material()[i], hit});
    sim_->remove_particle(ii);
  }
  // the step's product in id order (every rank's, when distributed): the record and the sink
  // masses' sums then depend on the particles alone, not on their numbering or ranks
  // (one reduction in a step without any, the gather only when some rank removed one)
  std::vector<ProductRecord> all = !sim_->distributed()           ? std::move(out)
                                   : sim_->any_rank(!out.empty()) ? sim_->gather_all(std::span<const ProductRecord>(out))
                                                                  : std::vector<ProductRecord>{};
  std::sort(all.begin(), all.end(), [](const ProductRecord& a, const ProductRecord& b) { return a.id < b.id; });
  for (const ProductRecord& r : all) {
    product_.push_back(r);
    if (r.sink >= 0) sink_mass_[static_cast<std::size_t>(r.sink)] += r.mass;
    else lost_mass_ += r.mass;
  }
}

void ScenarioRun::record_row() {
  TimeseriesRow row;
  row.time = sim_->time();
  row.particles = sim_->live_particles();
  row.mass_system = mass_in_system();
  for (const auto& f : feeders_) {
    row.mass_fed += f.fed_mass();
    row.feed_short += f.state().short_events;
  }
  row.mass_sinks = std::accumulate(sink_mass_.begin(), sink_mass_.end(), 0.0);
  row.mass_lost = lost_mass_;
  const auto d = sim_->diagnostics();
  row.kinetic = d.kinetic;
  row.elastic = d.elastic;
  row.dissipated = sim_->dissipated();
  row.replaced = sim_->replaced();
  for (std::size_t k = 1; k < sim_->parts().size(); ++k) row.drive += sim_->parts()[k].energy;
  row.contacts = d.contacts;
  row.wall_contacts = d.wall_contacts;
  row.builds = sim_->neighbors().stats().builds;
  const auto parts = sample_parts(*sim_);
  part_rows_.insert(part_rows_.end(), parts.begin(), parts.end());
  if (measure_) {
    std::optional<ParticleStore> keep;
    measure_->sample(*sim_, measured_particles(keep));
    const auto cols = measure_->columns();
    measure_rows_.insert(measure_rows_.end(), cols.begin(), cols.end());
  }
  if (breakage_) {
    const BreakageTotals& b = breakage_->totals();
    row.breakage_events = b.breakage_events;
    row.damage_events = b.damage_events;
    row.fines_mass = b.fines_mass;
    row.breakage_energy = b.breakage_energy;
  }
  check_mass_balance(row);
  rows_.push_back(row);
}

void ScenarioRun::check_mass_balance(const TimeseriesRow& row) const {
  const double in = initial_mass_ + row.mass_fed;
  const double out = row.mass_system + row.mass_sinks + row.mass_lost + row.fines_mass;
  // the sums are of the same masses in different orders: round-off only, ~1e-16 per term
  if (std::fabs(in - out) > 1e-9 * std::max(in, 1e-12))
    throw std::runtime_error(fmt::format("mass balance broken at t = {} s: initial {} + fed {} = {} kg, but system {} "
                                         "+ sinks {} + left the domain {} + fines {} = {} kg",
                                         row.time, initial_mass_, row.mass_fed, in, row.mass_system, row.mass_sinks,
                                         row.mass_lost, row.fines_mass, out));
}

void ScenarioRun::write_frame() {
  if (!sc_.output.vtk) return;
  const std::string name = fmt::format("particles_{:06d}.vtu", frame_);
  std::vector<VtkArray> extra;
  std::optional<ParticleStore> keep;
  const ParticleStore& ps = sim_->output_particles(keep);
  frame_times_.push_back(sim_->time());
  if (!sim_->root()) {
    ++frame_;
    return;
  }
  for (const auto& f : sc_.output.fields) {
    if (f == "force") extra.push_back(VtkArray::vectors("force", {ps.f(), ps.size()}));
    if (f == "torque") extra.push_back(VtkArray::vectors("torque", {ps.t(), ps.size()}));
  }
  write_particles_vtu(path(name), ps, extra);
  PvdSeries pvd(path("particles.pvd"));
  for (std::size_t k = 0; k < frame_times_.size(); ++k)
    pvd.add(frame_times_[k], fmt::format("particles_{:06d}.vtu", k));
  if (sc_.output.stl) {
    std::error_code ec;
    fs::create_directories(path("stl"), ec);
    write_part_stls(path("stl"), *sim_, frame_);
  }
  if (walls_per_frame_)
    write_walls_vtu(path(fmt::format("walls_{:06d}.vtu", frame_)), *sim_, sc_.domain_min, sc_.domain_max);
  PvdSeries wp(path("walls.pvd"));
  for (std::size_t k = 0; k < frame_times_.size(); ++k)
    wp.add(frame_times_[k], walls_per_frame_ ? fmt::format("walls_{:06d}.vtu", k) : std::string("walls.vtu"));
  ++frame_;
}

void ScenarioRun::write_tables() const {
  if (!sim_->root()) return; // MPI: every rank holds the same tables; rank 0 writes them
  std::string ts = "time_s,particles,mass_system_kg,mass_fed_kg,mass_sinks_kg,mass_lost_kg,kinetic_J,contacts,"
                   "wall_contacts,list_builds,feed_short_events,breakage_events,damage_events,fines_mass_kg,"
                   "breakage_energy_J,elastic_J,dissipated_J,drive_work_J,replaced_J" +
                   part_columns_header(*sim_) + (measure_ ? measure_->columns_header() : std::string()) + "\n";
  const std::size_t pc = rows_.empty() ? 0 : part_rows_.size() / rows_.size();
  for (std::size_t q = 0; q < rows_.size(); ++q) {
    const TimeseriesRow& r = rows_[q];
    ts += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", csv_num(r.time), r.particles,
                      csv_num(r.mass_system), csv_num(r.mass_fed), csv_num(r.mass_sinks), csv_num(r.mass_lost),
                      csv_num(r.kinetic), r.contacts, r.wall_contacts, r.builds, r.feed_short, r.breakage_events,
                      r.damage_events, csv_num(r.fines_mass), csv_num(r.breakage_energy));
    ts += fmt::format(",{},{},{},{}", csv_num(r.elastic), csv_num(r.dissipated), csv_num(r.drive), csv_num(r.replaced));
    // append(), not "," + s: GCC 12 warns falsely (-Wrestrict) on a literal plus a temporary
    for (std::size_t c = 0; c < pc; ++c) ts.append(",").append(csv_num(part_rows_[q * pc + c]));
    const std::size_t mc = rows_.empty() ? 0 : measure_rows_.size() / rows_.size();
    for (std::size_t c = 0; c < mc; ++c) ts.append(",").append(csv_num(measure_rows_[q * mc + c]));
    ts += "\n";
  }
  write_file_atomic(path("timeseries.csv"), ts);
  if (measure_) measure_->write_files(opt_.out_dir);
  std::string pr = "id,diameter_m,mass_kg,material,time_s,sink\n";
  for (const auto& r : product_)
    pr += fmt::format("{},{},{},{},{},{}\n", r.id, csv_num(r.diameter), csv_num(r.mass),
                      sc_.materials[r.material].name, csv_num(r.time),
                      r.sink >= 0 ? sc_.sinks[static_cast<std::size_t>(r.sink)].name : std::string("domain"));
  write_file_atomic(path("product.csv"), pr);
  if (breakage_ && sc_.breakage.log) {
    std::string bc = "time_s,mother_id,material,generation,mother_diameter_m,collision_energy_J,specific_energy_J_per_kg,t10,"
                     "progeny,fines_mass_kg\n";
    for (const auto& e : breakage_->events())
      bc += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", csv_num(e.time), e.mother, sc_.materials[e.material].name, e.generation,
                        csv_num(e.diameter), csv_num(e.energy), csv_num(e.specific_energy), csv_num(e.t10), e.progeny,
                        csv_num(e.fines_mass));
    write_file_atomic(path("breakage.csv"), bc);
  }
}

std::vector<FingerprintPart> ScenarioRun::fingerprint_parts() const {
  std::vector<FingerprintPart> parts;
  BinaryWriter w;
  // closes the part written since the last call under `name`
  auto part = [&](std::string name) {
    const auto& b = w.bytes();
    parts.push_back({std::move(name), crc_of(b.data(), b.size())});
    w = BinaryWriter{};
  };
  for (const auto& m : sc_.materials.materials()) {
    w.put_str(m.name);
    w.put(m.youngs_modulus);
    w.put(m.poisson_ratio);
    w.put(m.density);
  }
  for (MaterialId a = 0; a < sc_.materials.size(); ++a)
    for (MaterialId b = a; b < sc_.materials.size(); ++b)
      if (sc_.materials.has_pair(a, b)) w.put(sc_.materials.pair(a, b));
  part("materials and interactions");
  w.put(sc_.seed);
  part("seed");
  w.put(sc_.dt);
  part("time.step");
  w.put(sc_.gravity);
  part("gravity");
  w.put(sc_.rolling);
  w.put(sc_.skin);
  part("contact (rolling, skin)");
  w.put(static_cast<std::uint8_t>(sc_.limit_damping));
  part("contact.limit_damping");
  w.put(static_cast<std::uint8_t>(sc_.list_updates));
  part("contact.list_updates");
  w.put(static_cast<std::uint8_t>(sc_.partial_builds));
  part("contact.partial_builds");
  if (sc_.exact_sums) { // only when on, so that checkpoints written before the key stay valid
    w.put(static_cast<std::uint8_t>(1));
    part("contact.exact_sums");
  }
  w.put(sc_.domain_min);
  w.put(sc_.domain_max);
  part("domain");
  for (std::size_t gi = 0; gi < sc_.geometry.size(); ++gi) {
    const auto& g = sc_.geometry[gi];
    w.put_str(g.type + g.material);
    w.put(g.min);
    w.put(g.max);
    w.put(g.point);
    w.put(g.normal);
    for (const auto& o : g.open) w.put_str(o);
    for (const auto& c : g.corners) w.put(c);
    w.put_str(g.file);
    w.put(g.scale);
    w.put(g.rotate);
    w.put(g.translate);
    for (const auto& m : g.motion) {
      w.put(static_cast<std::uint8_t>(m.kind));
      for (double v : {m.rate, m.ramp, m.amplitude, m.frequency, m.phase, m.angle_min, m.angle_max, m.start, m.stop}) w.put(v);
      w.put(m.axis);
      w.put(m.point);
      w.put(m.velocity);
    }
    w.put_str(g.attach);
    const HingeInput& h = g.hinge;
    w.put(static_cast<std::uint8_t>(h.enabled));
    w.put_str(h.carrier);
    for (double v : {h.density, h.mass, h.angle_min, h.angle_max, h.stop_restitution, h.damping, h.angle0, h.rate0}) w.put(v);
    for (double v : h.inertia) w.put(v);
    w.put(h.pin);
    w.put(h.axis);
    w.put(h.centroid);
    w.put(g.copies.count);
    w.put(g.copies.axis);
    w.put(g.copies.point);
    part(fmt::format("geometry[{}] ('{}')", gi, g.name));
  }
  // the geometry itself at rest (mesh file contents, generator parameters, copies), and the
  // hinged bodies' mass properties
  for (const auto& e : sim_->rest_walls()) {
    w.put(e.part);
    w.put(e.point);
    w.put(e.b);
    w.put(e.c);
  }
  for (const auto& p : sim_->parts())
    if (p.hinged) {
      w.put(p.hinge.mass);
      w.put(p.hinge.centroid);
      for (double v : p.hinge.inertia.a) w.put(v);
    }
  part("geometry at rest (mesh contents, generated walls, hinged mass properties)");
  for (std::size_t fi = 0; fi < sc_.feed.size(); ++fi) {
    const auto& f = sc_.feed[fi];
    w.put(f.region_min);
    w.put(f.region_max);
    w.put(f.rate);
    w.put(f.total_mass);
    w.put(f.start);
    w.put(f.stop);
    w.put(f.insert_every);
    w.put(f.velocity);
    w.put(f.max_attempts);
    for (const auto& [m, x] : f.lithology) {
      w.put_str(m);
      w.put(x);
    }
    for (const auto& c : f.size_classes) w.put(c);
    part(fmt::format("feed[{}] ('{}')", fi, f.name));
  }
  // breakage decides the trajectory too (what breaks, when fragments may break again)
  w.put(static_cast<std::uint8_t>(sc_.breakage.enabled));
  w.put(sc_.breakage.min_fragment);
  w.put(sc_.breakage.rebreak_after);
  part("breakage (enabled, min_fragment, rebreak_after)");
  for (const auto& [name, p] : sc_.breakage.materials) { // field by field: no padding bytes
    w.put_str(name);
    for (double v : {p.gamma, p.e_inf, p.d0, p.phi, p.sigma, p.A, p.b, p.d_min, p.e_min, p.c_t, p.truncation_ratio,
                     p.kp_kst, p.global_damping_time, p.global_damping_strength, p.local_damping_strength})
      w.put(v);
    w.put(static_cast<std::int32_t>(p.t10_form));
    w.put(static_cast<std::int32_t>(p.t_family));
    w.put(static_cast<std::int32_t>(p.max_progeny));
    w.put(p.tn_alpha);
    w.put(p.tn_beta);
    part("breakage.materials." + name);
  }
  for (std::size_t si = 0; si < sc_.sinks.size(); ++si) {
    const auto& s = sc_.sinks[si];
    w.put_str(s.plane ? "plane" : "box"); // the fingerprint of the type as written
    w.put(s.point);
    w.put(s.normal);
    w.put(s.min);
    w.put(s.max);
  }
  part("sinks");
  for (const auto& p : sc_.particles) w.put_str(p.file + "|" + p.material);
  part("particles");
  return parts;
}

namespace {
/// The whole fingerprint: one checksum over the parts' checksums.
std::uint32_t combined(const std::vector<FingerprintPart>& parts) {
  BinaryWriter w;
  for (const auto& p : parts) w.put(p.crc);
  const auto& b = w.bytes();
  return crc_of(b.data(), b.size());
}
} // namespace

std::uint32_t ScenarioRun::fingerprint() const { return combined(fingerprint_parts()); }

template <class Archive> void ScenarioRun::serialize_fingerprint(Archive& ar, const std::string& file) const {
  const auto now = fingerprint_parts();
  std::uint32_t fp = combined(now);
  ar(fp);
  std::vector<FingerprintPart> saved;
  const std::uint64_t n = ar.count(now.size());
  for (std::uint64_t k = 0; k < n; ++k) {
    FingerprintPart p;
    if constexpr (!Archive::reading) p = now[k];
    ar.str(p.name);
    ar(p.crc);
    if constexpr (Archive::reading) saved.push_back(std::move(p));
  }
  if constexpr (Archive::reading) {
    if (fp == combined(now)) return;
    // name what differs: the parts whose checksums changed, and those only one side has
    std::vector<std::string> diff;
    for (const auto& p : now) {
      const auto it = std::find_if(saved.begin(), saved.end(), [&](const auto& q) { return q.name == p.name; });
      if (it == saved.end()) diff.push_back(p.name + " (not in the checkpoint)");
      else if (it->crc != p.crc) diff.push_back(p.name);
    }
    for (const auto& q : saved)
      if (std::none_of(now.begin(), now.end(), [&](const auto& p) { return p.name == q.name; }))
        diff.push_back(q.name + " (only in the checkpoint)");
    // exact sums differ most often between a run under mpirun (which has them) and one without
    std::string hint;
    for (const auto& d : diff) {
      if (d == "contact.exact_sums (not in the checkpoint)")
        hint = "; the checkpoint was written without exact sums, so it continues on one process (no mpirun) without "
               "contact.exact_sums";
      if (d == "contact.exact_sums (only in the checkpoint)")
        hint = "; the checkpoint was written with exact sums, which every run under mpirun has: continue it under "
               "mpirun (any rank count), or set contact.exact_sums: true";
    }
    throw InputError(fmt::format("{}: checkpoint was written by a different scenario: {} differ{} (what determines the "
                                 "trajectory must be the same to restart; the end time and outputs may change){}",
                                 file, fmt::join(diff, ", "), diff.size() == 1 ? "s" : "", hint));
  }
}

template <class Archive> void ScenarioRun::serialize_checkpoint(Archive& ar, const std::string& file) {
  serialize_fingerprint(ar, file);
  sim_->serialize_state(ar);
  if (ar.count(feeders_.size()) != feeders_.size()) ar.fail("feed count differs");
  for (auto& f : feeders_) serialize(ar, f.state());
  // raw structs: no padding may reach the file
  static_assert(kNoPadding<ProductRecord, ParticleId, double, double, double, MaterialId, std::int32_t>);
  static_assert(sizeof(TimeseriesRow) == 19 * 8); // 19 fields of 8 bytes
  ar.vec(product_);
  ar.vec(rows_);
  ar.vec(part_rows_);
  if constexpr (Archive::reading)
    if (part_rows_.size() != rows_.size() * part_row_length(*sim_))
      ar.fail("the time series' machine-part columns do not match this rubble's (a checkpoint of an older version?)");
  ar.vec(sink_mass_);
  ar.vec(frame_times_);
  ar(initial_mass_, lost_mass_, next_output_, next_checkpoint_, frame_, warned_short_);
  if (breakage_) breakage_->serialize(ar);
  if (measure_) {
    ar.vec(measure_rows_);
    measure_->serialize(ar);
  }
  if constexpr (Archive::reading)
    if (!ar.at_end()) ar.fail("unexpected trailing data");
}

void ScenarioRun::write_checkpoint() const {
  BinaryWriter w;
  Writer ar(w);
  // MPI: every rank takes part (the particles and histories are gathered); rank 0 writes
  const_cast<ScenarioRun*>(this)->serialize_checkpoint(ar, path("checkpoint.rbk")); // a Writer only reads
  if (!sim_->root()) return;
  const auto& b = w.bytes();
  const std::uint32_t crc = crc_of(b.data(), b.size());
  AtomicFile f(path("checkpoint.rbk"));
  f.write(kMagic, sizeof kMagic);
  f.write(&kFormat, sizeof kFormat);
  const std::uint64_t n = b.size();
  f.write(&n, sizeof n);
  f.write(b.data(), b.size());
  f.write(&crc, sizeof crc);
  f.commit();
}

void ScenarioRun::read_checkpoint(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the checkpoint", file));
  std::vector<char> all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t head = sizeof kMagic + sizeof kFormat + sizeof(std::uint64_t);
  if (all.size() < head + 4 || !std::equal(kMagic, kMagic + 8, all.data()))
    throw InputError(fmt::format("{}: not a rubble checkpoint", file));
  std::uint32_t format = 0;
  std::memcpy(&format, all.data() + 8, 4);
  if (format != kFormat)
    throw InputError(fmt::format("{}: checkpoint format {} is not supported by this rubble (format {})", file, format, kFormat));
  std::uint64_t n = 0;
  std::memcpy(&n, all.data() + 12, 8);
  if (all.size() != head + n + 4) throw InputError(fmt::format("{}: checkpoint is truncated or has trailing bytes", file));
  std::uint32_t crc = 0;
  std::memcpy(&crc, all.data() + head + n, 4);
  if (crc != crc_of(all.data() + head, n))
    throw InputError(fmt::format("{}: checkpoint is corrupt (checksum mismatch)", file));
  BinaryReader r(all.data() + head, n, file);
  Reader ar(r);
  serialize_checkpoint(ar, file);
}

void ScenarioRun::check_setup() {
  if (!opt_.restart.empty()) read_checkpoint(opt_.restart);
  else sim_->setup();
}

RunResult ScenarioRun::run() {
  const double dt = sc_.dt;
  const auto total_steps = static_cast<std::uint64_t>(std::llround(sc_.end / dt));
  const auto out_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc_.output.every / dt)));
  const auto ckpt_every = sc_.output.checkpoint_every > 0
                              ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(sc_.output.checkpoint_every / dt)))
                              : 0;
  if (!opt_.restart.empty()) {
    read_checkpoint(opt_.restart);
  } else {
    sim_->setup();
    next_output_ = 0;
    next_checkpoint_ = static_cast<double>(ckpt_every);
  }
  // the folder only once everything has been read and set up: a refused input leaves nothing
  std::error_code ec;
  const bool root = sim_->root(); // MPI: rank 0 writes and reports
  if (root) fs::create_directories(opt_.out_dir, ec);
  if (sim_->any_rank(static_cast<bool>(ec)))
    throw InputError(fmt::format("{}: cannot create the output folder: {}", opt_.out_dir, ec.message()));
  // geometry: one file when nothing moves and no wear is recorded, else one per frame
  walls_per_frame_ = sc_.output.vtk && (sim_->wear_enabled() || std::any_of(sim_->parts().begin(), sim_->parts().end(),
                                                                             [](const Part& p) { return p.moving; }));
  if (sc_.output.vtk && !walls_per_frame_ && root) write_walls_vtu(path("walls.vtu"), *sim_, sc_.domain_min, sc_.domain_max);
  if (opt_.restart.empty()) {
    record_row();
    write_frame();
    next_output_ = static_cast<double>(out_every);
  }

  const bool tty = isatty(STDOUT_FILENO) != 0;
  const bool quiet = opt_.quiet || !root;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  const std::uint64_t step0 = sim_->steps();
  double ps_sum = 0; // particle-steps
  bool stopped = false;
  governor_ = ThreadGovernor(opt_.adapt_threads ? opt_.threads : 1);
  int threads_now = governor_.threads();
  (void)governor_.after_step(0, 0.0);
  while (sim_->steps() < total_steps) {
    const double t = sim_->time();
    for (auto& f : feeders_) {
      const FeedEventReport rep = f.update(*sim_, t);
      for (const FeedFines& ff : rep.fines) breakage_->add_feed_fines(ff.diameter, ff.mass);
      if (rep.owed_mass > 0 && f.state().short_events > warned_short_ && !quiet) {
        // one warning per 100 short events keeps a long run's log readable
        if (warned_short_ == 0 || f.state().short_events >= warned_short_ + 100) {
          fmt::print(stderr, "{}warning: feed '{}' at t = {:.3f} s: the region is too full to take the requested "
                             "rate; {:.3g} kg still owed (carried to the next insertion)\n",
                     tty ? "\n" : "", f.spec().name, t, rep.owed_mass);
          warned_short_ = f.state().short_events;
        }
      }
    }
    apply_sinks();
    ps_sum += static_cast<double>(sim_->owned()); // MPI: summed over ranks at the end
    sim_->step();
    // one clock reading after the step, for the governor, the breakage timing and the progress line
    const auto now = std::chrono::steady_clock::now();
    if (governor_.max_threads() > 1) {
      const int t = governor_.after_step(static_cast<double>(sim_->particles().size()),
                                         std::chrono::duration<double>(now - t0).count());
      if (t != threads_now) threads::set_team_size(threads_now = t);
    }
    // Simulation::step() ends with the hook and, when it replaced particles, one list
    // rebuild for all of them: the time from the hook's return to here is that rebuild
    if (breakage_ && breakage_->timing().replaced_last_step)
      rebuild_after_breakage_s_ += std::chrono::duration<double>(now - breakage_->timing().last_end).count();
    if (measure_) {
      std::optional<ParticleStore> keep;
      measure_->after_step(*sim_, measured_particles(keep));
    }
    // a stand whose measurement is complete (`end_run`, an incline's onset) ends here: the rest
    // of its time would measure nothing
    const bool measured = ended_by_measurement();
    const std::uint64_t s = sim_->steps();
    if (static_cast<double>(s) >= next_output_ || s == total_steps || measured) {
      record_row();
      write_frame();
      write_tables();
      next_output_ += static_cast<double>(out_every);
    }
    // MPI: a signal reaches the ranks at different steps; they stop at the same one
    const bool stop = sim_->any_rank(opt_.stop_flag && opt_.stop_flag->load());
    if ((ckpt_every > 0 && static_cast<double>(s) >= next_checkpoint_) || stop) {
      if (ckpt_every > 0 && static_cast<double>(s) >= next_checkpoint_) next_checkpoint_ += static_cast<double>(ckpt_every);
      write_tables();
      write_checkpoint();
    }
    if (stop) {
      stopped = true;
      break;
    }
    if (measured) break;
    const double since = std::chrono::duration<double>(now - last_print).count();
    if (!quiet && (since > (tty ? 0.25 : 10.0) || s == total_steps)) {
      last_print = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      const double frac = static_cast<double>(s - step0) / static_cast<double>(std::max<std::uint64_t>(1, total_steps - step0));
      const std::string line = fmt::format("t = {:.4f}/{:.4f} s ({:5.1f} %)  {} particles  {:.3g} particle-steps/s  ETA {}",
                                           sim_->time(), sc_.end, 100.0 * static_cast<double>(s) / static_cast<double>(total_steps),
                                           rows_.empty() ? 0 : rows_.back().particles,
                                           el > 0 ? ps_sum * sim_->ranks() / el : 0.0,
                                           fmt_eta(frac > 0 ? el * (1 - frac) / frac : 0));
      if (tty) fmt::print("\r{:<100}", line);
      else fmt::print("{}\n", line);
      std::fflush(stdout);
    }
  }
  if (tty && !quiet) fmt::print("\n");
  if (sim_->distributed()) ps_sum = static_cast<double>(sim_->sum_ranks(static_cast<std::uint64_t>(ps_sum)));
  if (threads_now != governor_.max_threads()) threads::set_team_size(governor_.max_threads());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_tables();
  if (stopped) {
    if (!quiet) fmt::print("stopped at t = {:.4f} s; checkpoint {}\n", sim_->time(), path("checkpoint.rbk"));
  } else {
    write_checkpoint();
  }
  if (sc_.output.final_particles && !stopped) write_final_particles();
  write_final(wall, !stopped, ps_sum);
  RunResult res;
  res.completed = !stopped;
  res.wall_s = wall;
  res.particle_steps = ps_sum;
  res.summary_json = path("summary.json");
  return res;
}

void ScenarioRun::write_final_particles() const {
  // a particle file another scenario can start from (a settled bed): every particle in the
  // system at the end, with its material and velocity, positions to 1e-9 m
  std::optional<ParticleStore> keep;
  const ParticleStore& ps = sim_->output_particles(keep);
  if (!sim_->root()) return;
  std::string t = fmt::format("# {} at t = {} s: id x y z radius material vx vy vz\n", sc_.name, sim_->time());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.removed(static_cast<Index>(i))) continue;
    const Vec3 x = ps.x()[i], v = ps.v()[i];
    t += fmt::format("{} {:.9f} {:.9f} {:.9f} {:.9g} {} {:.6g} {:.6g} {:.6g}\n", ps.id()[i], x.x, x.y, x.z, ps.radius()[i],
                     sc_.materials[ps.material()[i]].name, v.x, v.y, v.z);
  }
  write_file_atomic(path("final.xyz"), t);
}

/// Diameters and masses of the feed, the product and what is in the system at the end.
struct ScenarioRun::FinalSizes {
  std::vector<double> fd, fm, pd, pm, sd, smass;
};

/// The sieves over every size of FinalSizes and the three mass PSDs on them (none where a
/// sample is empty or has no mass).
struct ScenarioRun::FinalPsds {
  std::vector<double> sieves;
  std::optional<analysis::Psd> feed, product, system;
};

ScenarioRun::FinalSizes ScenarioRun::final_sizes() const {
  FinalSizes z;
  auto& [fd, fm, pd, pm, sd, smass] = z;
  // feed PSD from what was fed (class size, fed mass) plus the initial particles
  for (const auto& f : feeders_) {
    const std::size_t nl = f.spec().lithology.size();
    for (std::size_t c = 0; c < f.spec().size_classes.size(); ++c)
      for (std::size_t l = 0; l < nl; ++l) {
        fd.push_back(f.spec().size_classes[c].size);
        fm.push_back(f.state().fed_mass[c * nl + l]);
      }
  }
  // initial particles count as feed too (their ids are the first ones)
  for (const auto& r : product_)
    if (r.sink >= 0) {
      pd.push_back(r.diameter);
      pm.push_back(r.mass);
    }
  // fines (below the resolved size) would pass any grate: they count in the product with the
  // size distribution of the fines ledger (progeny curves below the cut, feed fines at their size)
  if (breakage_)
    for (const auto& [d, m] : breakage_->fines().bins()) {
      pd.push_back(d);
      pm.push_back(m);
    }
  // what is in the system, in id order (every rank's when distributed): the PSD's sums then
  // do not depend on the numbering or the ranks
  struct Sized {
    ParticleId id;
    double d, m;
  };
  std::vector<Sized> mine;
  const ParticleStore& ps = sim_->particles();
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (sim_->is_live(i)) mine.push_back({ps.id()[i], 2 * ps.radius()[i], ps.mass()[i]});
  std::vector<Sized> all = sim_->gather_all(std::span<const Sized>(mine));
  std::sort(all.begin(), all.end(), [](const Sized& a, const Sized& b) { return a.id < b.id; });
  for (const Sized& q : all) {
    sd.push_back(q.d);
    smass.push_back(q.m);
  }
  if (fd.empty()) { // no feed: the initial particles are the feed
    fd = sd;
    fm = smass;
    for (const auto& r : product_) {
      fd.push_back(r.diameter);
      fm.push_back(r.mass);
    }
  }
  return z;
}

ScenarioRun::FinalPsds ScenarioRun::final_psds(const FinalSizes& z, double sieve_anchor) {
  double dmin = 0, dmax = 0;
  for (const auto* v : {&z.fd, &z.pd, &z.sd})
    for (double d : *v) {
      dmin = dmin == 0 ? d : std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
  FinalPsds out;
  if (dmax > 0) out.sieves = analysis::sqrt2_sieve_series(dmin, dmax, sieve_anchor);
  auto psd_of = [&](const std::vector<double>& d, const std::vector<double>& m) -> std::optional<analysis::Psd> {
    if (d.empty() || std::accumulate(m.begin(), m.end(), 0.0) <= 0) return std::nullopt;
    return analysis::mass_psd(d, m, out.sieves);
  };
  out.feed = psd_of(z.fd, z.fm);
  out.product = psd_of(z.pd, z.pm);
  out.system = psd_of(z.sd, z.smass);
  return out;
}

namespace {

/// d50 and d80 of a PSD (null without one).
nlohmann::json passing_sizes(const std::optional<analysis::Psd>& p) {
  if (!p) return nullptr;
  return {{"d50_m", analysis::passing_size(*p, 0.5)}, {"d80_m", analysis::passing_size(*p, 0.8)}};
}

} // namespace

nlohmann::json ScenarioRun::mass_balance_json() const {
  const double fed = std::accumulate(feeders_.begin(), feeders_.end(), 0.0,
                                     [](double a, const Feeder& f) { return a + f.fed_mass(); });
  const double sys = mass_in_system();
  nlohmann::json sinks = nlohmann::json::object();
  for (std::size_t k = 0; k < sc_.sinks.size(); ++k) sinks[sc_.sinks[k].name] = sink_mass_[k];
  const double sinks_total = std::accumulate(sink_mass_.begin(), sink_mass_.end(), 0.0);
  return {{"initial", initial_mass_},
          {"fed", fed},
          {"in_system", sys},
          {"through_sinks", sinks_total},
          {"sinks", sinks},
          {"left_domain", lost_mass_},
          {"fines", breakage_ ? breakage_->totals().fines_mass : 0.0},
          {"error", initial_mass_ + fed - (sys + sinks_total + lost_mass_ +
                                           (breakage_ ? breakage_->totals().fines_mass : 0.0))}};
}

nlohmann::json ScenarioRun::breakage_json(double wall_s) const {
  const BreakageTotals& b = breakage_->totals();
  nlohmann::json j = {{"breakage_events", b.breakage_events}, {"damage_events", b.damage_events},
                      {"progeny", b.progeny}, {"fines_mass_kg", b.fines_mass},
                      {"breakage_energy_J", b.breakage_energy}};
  // cost of the model in this process's loop (like wall_time_s, after a restart only the
  // continued part): the hook with its replacements, and the list rebuilds they cause
  const BreakageTiming& bt = breakage_->timing();
  j["hook_time_s"] = bt.hook_s;
  j["rebuild_after_breakage_s"] = rebuild_after_breakage_s_;
  j["share_of_step_time"] = wall_s > 0 ? (bt.hook_s + rebuild_after_breakage_s_) / wall_s : 0.0;
  j["steps_with_replacement"] = bt.steps_with_replacement;
  nlohmann::json gens = nlohmann::json::array();
  const auto& bg = breakage_->events_by_generation();
  for (std::size_t g = 0; g < bg.size(); ++g) gens.push_back({{"generation", g}, {"events", bg[g]}});
  j["by_generation"] = gens;
  j["rebreak_after_s"] = sc_.breakage.rebreak_after;
  return j;
}

void ScenarioRun::add_size_summary(nlohmann::json& summary, const FinalPsds& psd) const {
  summary["feed"] = passing_sizes(psd.feed);
  summary["product"] = passing_sizes(psd.product);
  summary["in_system"] = passing_sizes(psd.system);
  if (psd.feed && psd.product) {
    const auto fr = analysis::fragmentation(*psd.feed, *psd.product);
    summary["fragmentation_degree"] = {{"D50/d50", fr.degree50}, {"D80/d80", fr.degree80}};
  } else {
    summary["fragmentation_degree"] = nullptr;
  }
}

void ScenarioRun::add_stabilisation_summary(nlohmann::json& summary) const {
  std::vector<double> tt, mm;
  for (const auto& r : rows_) {
    tt.push_back(r.time);
    mm.push_back(r.mass_system);
  }
  std::optional<double> stab;
  if (tt.size() >= 2) stab = analysis::stabilisation_time(tt, mm, sc_.analysis.stabilisation_interval, sc_.analysis.stabilisation_count);
  summary["stabilisation_time_s"] = stab ? nlohmann::json(*stab) : nlohmann::json(nullptr);
  summary["stabilisation_criterion"] = fmt::format("first measurement (every {} s) followed by {} lower ones",
                                                   sc_.analysis.stabilisation_interval, sc_.analysis.stabilisation_count);
}

void ScenarioRun::add_performance_summary(nlohmann::json& summary, double wall_s, double particle_steps) const {
  summary["wall_time_s"] = wall_s;
  summary["particle_steps_per_s"] = wall_s > 0 ? particle_steps / wall_s : 0.0;
  summary["threads"] = opt_.threads;
  summary["ranks"] = sim_->ranks(); // MPI ranks (1: one process)
  const NeighborStats& ls = sim_->neighbors().stats();
  summary["lists"] = {{"builds", ls.builds}, {"updates", ls.updates}, {"partial_builds", ls.refreshes}, {"wall_builds", ls.wall_builds}};
  if (governor_.max_threads() > 1)
    summary["thread_governor"] = {{"decisions", governor_.decisions()}, {"rate_full_threads", governor_.rate_full()},
                                  {"rate_one_thread", governor_.rate_one()}, {"threads_at_end", governor_.threads()}};
  nlohmann::json ray = nlohmann::json::array();
  for (const auto& r : sim_->rayleigh()) ray.push_back({{"material", r.material}, {"r_min_m", r.r_min}, {"rayleigh_time_s", r.t_rayleigh}});
  summary["rayleigh"] = ray;
}

nlohmann::json ScenarioRun::energy_json() const {
  const TimeseriesRow& a = rows_.front();
  const TimeseriesRow& b = rows_.back();
  return {{"drive_work", b.drive - a.drive},
          {"dissipated_in_contacts", b.dissipated - a.dissipated},
          {"kinetic_end", b.kinetic},
          {"elastic_end", b.elastic},
          {"breakage", b.breakage_energy}};
}

nlohmann::json ScenarioRun::parts_json() const {
  std::vector<std::vector<double>> samples;
  const std::size_t pc = rows_.empty() ? 0 : part_rows_.size() / rows_.size();
  for (std::size_t q = 0; q < rows_.size(); ++q)
    samples.emplace_back(part_rows_.begin() + static_cast<std::ptrdiff_t>(q * pc),
                         part_rows_.begin() + static_cast<std::ptrdiff_t>((q + 1) * pc));
  return parts_summary(*sim_, samples);
}

nlohmann::json ScenarioRun::summary_json(double wall_s, bool completed, double particle_steps,
                                         const FinalPsds& psd) const {
  nlohmann::json summary;
  summary["scenario"] = sc_.name;
  summary["file"] = sc_.file;
  summary["completed"] = completed;
  summary["seed"] = sc_.seed;
  summary["time_s"] = sim_->time();
  summary["ended_by"] = !completed ? "signal" : ended_by_measurement() ? "measurement" : "end";
  summary["steps"] = sim_->steps();
  summary["time_step_s"] = sc_.dt;
  summary["skin_m"] = sim_->config().skin;
  summary["particles"] = sim_->live_particles();
  summary["mass_balance_kg"] = mass_balance_json();
  if (breakage_) summary["breakage"] = breakage_json(wall_s);
  add_size_summary(summary, psd);
  add_stabilisation_summary(summary);
  if (measure_) summary["measurements"] = measure_->summary(*sim_);
  add_performance_summary(summary, wall_s, particle_steps);
  if (!rows_.empty()) summary["energy_J"] = energy_json();
  summary["parts"] = parts_json();
  return summary;
}

void ScenarioRun::write_psd_csv(const FinalPsds& psd) const {
  std::string csv = "sieve_m,feed_passing,product_passing,system_passing\n";
  for (std::size_t k = 0; k < psd.sieves.size(); ++k)
    csv += fmt::format("{},{},{},{}\n", csv_num(psd.sieves[k]), psd.feed ? csv_num(psd.feed->passing[k]) : "",
                       psd.product ? csv_num(psd.product->passing[k]) : "",
                       psd.system ? csv_num(psd.system->passing[k]) : "");
  write_file_atomic(path("psd.csv"), csv);
}

void ScenarioRun::write_final(double wall_s, bool completed, double particle_steps) {
  const FinalPsds psd = final_psds(final_sizes(), sc_.analysis.sieve_anchor);
  const nlohmann::json summary = summary_json(wall_s, completed, particle_steps, psd);
  if (!sim_->root()) return;
  write_psd_csv(psd);
  write_file_atomic(path("summary.json"), summary.dump(2) + "\n");
}

} // namespace rubble
