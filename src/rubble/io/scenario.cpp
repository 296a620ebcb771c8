#include "rubble/io/scenario.hpp"

#include <algorithm>
#include <numbers>
#include <cmath>
#include <filesystem>
#include <set>
#include <string_view>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/scenario_machine.hpp"
#include "rubble/geometry/generator_table.hpp"
#include "rubble/geometry/obj.hpp"
#include "rubble/geometry/wall.hpp"
#include "rubble/io/yaml_node.hpp"

namespace rubble {

namespace fs = std::filesystem;

namespace {

std::string resolve(const YNode& at, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute()) return rel;
  return (fs::path(at.file()).parent_path() / p).lexically_normal().string();
}

void read_material(const YNode& m, MaterialTable& t) {
  m.allow_keys({"name", "youngs_modulus", "poisson_ratio", "density"});
  Material mat{m.at("name").str(), m.at("youngs_modulus").quantity(Dimension::Pressure),
               m.at("poisson_ratio").number(), m.at("density").quantity(Dimension::Density)};
  try {
    t.add(mat);
  } catch (const InputError& e) {
    m.fail(e.what());
  }
}

void read_interaction(const YNode& it, MaterialTable& t) {
  it.allow_keys({"materials", "restitution", "sliding_friction", "rolling_friction"});
  const auto names = it.at("materials").items();
  if (names.size() != 2) it.at("materials").fail("expected two material names [a, b]");
  for (const auto& n : names)
    if (!t.find(n.str())) n.fail(fmt::format("unknown material '{}'", n.str()));
  PairCoefficients c{it.at("restitution").number(), it.at("sliding_friction").number(),
                     it.quantity("rolling_friction", Dimension::Dimensionless, 0.0)};
  try {
    t.set_pair(names[0].str(), names[1].str(), c);
  } catch (const InputError& e) {
    it.fail(e.what());
  }
}

void merge_library(const MaterialTable& lib, MaterialTable& t, const YNode& at) {
  for (const auto& m : lib.materials()) {
    if (t.find(m.name)) at.fail(fmt::format("material '{}' is defined twice", m.name));
    t.add(m);
  }
  for (MaterialId a = 0; a < lib.size(); ++a)
    for (MaterialId b = a; b < lib.size(); ++b)
      if (lib.has_pair(a, b)) t.set_pair(lib[a].name, lib[b].name, lib.pair(a, b));
}

void include_library(const YNode& inc, MaterialTable& t) {
  for (const auto& f : inc.items(true)) {
    const std::string name = f.str();
    if (name == "builtin:kghm-copper-ore") {
      merge_library(paper_material_library(), t, f);
      continue;
    }
    const std::string path = resolve(f, name);
    if (!fs::exists(path)) f.fail(fmt::format("included file '{}' does not exist", path));
    MaterialTable lib;
    load_material_library(path, lib);
    merge_library(lib, t, f);
  }
}

void read_materials(const YNode& root, MaterialTable& t) {
  const YNode mats = root.at("materials");
  if (mats.is_seq()) {
    for (const auto& m : mats.items()) read_material(m, t);
  } else {
    mats.allow_keys({"include", "define"});
    if (auto inc = mats.get("include")) include_library(*inc, t);
    if (auto def = mats.get("define"))
      for (const auto& m : def->items()) read_material(m, t);
  }
  if (auto inter = root.get("interactions"))
    for (const auto& it : inter->items()) read_interaction(it, t);
  if (t.size() == 0) mats.fail("no materials defined");
}

void require_material(const Scenario& s, const YNode& at, const std::string& name) {
  if (!s.materials.find(name)) {
    std::string known;
    for (const auto& m : s.materials.materials()) known += (known.empty() ? "" : ", ") + m.name;
    at.fail(fmt::format("unknown material '{}' (defined: {})", name, known));
  }
}

void require_box(const YNode& at, Vec3 lo, Vec3 hi) {
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    at.fail(fmt::format("min [{}, {}, {}] must be below max [{}, {}, {}] on every axis", lo.x, lo.y, lo.z, hi.x, hi.y,
                        hi.z));
}

void require_positive(const YNode& at, double v, const char* what) {
  if (!(v > 0)) at.fail(fmt::format("{} must be > 0, got {}", what, v));
}

/// One generator parameter from YAML, converted to SI by its kind in the table.
ParamValue read_parameter(const YNode& v, const ParamDef& d) {
  switch (d.kind) {
  case ParamKind::Length: return v.quantity(Dimension::Length);
  case ParamKind::Angle: return v.quantity(Dimension::Angle);
  case ParamKind::Number: return v.quantity(Dimension::Dimensionless);
  case ParamKind::Count: return v.integer();
  case ParamKind::Boolean: return v.boolean();
  case ParamKind::String: return v.str();
  case ParamKind::StringList: {
    std::vector<std::string> words;
    for (const auto& w : v.items(true)) words.push_back(w.str());
    return words;
  }
  case ParamKind::Vec3Length: return v.vec3(Dimension::Length);
  }
  v.fail("unknown parameter kind");
}

/// `generator: <name>` and `parameters: {...}`: every parameter is checked against the
/// table (name, kind, unit) and the mesh is generated once here, so a value out of range is
/// reported at its line.
void read_generator(const YNode& g, GeometrySpec& out) {
  const YNode name = g.at("generator");
  out.generator = name.str();
  const GeneratorDef* def = find_generator(out.generator);
  if (!def) name.fail(fmt::format("unknown generator '{}' ({})", out.generator, generator_names()));
  const std::optional<YNode> params = g.get("parameters");
  std::vector<std::string> keys;
  if (params) keys = params->keys(); // fails unless a map
  for (const auto& k : keys) {
    const auto it = std::find_if(def->params.begin(), def->params.end(), [&](const ParamDef& d) { return d.name == k; });
    if (it == def->params.end()) {
      std::string list;
      for (const auto& d : def->params) list += (list.empty() ? "" : ", ") + d.name;
      const auto v = params->get(k);
      (v ? *v : *params).fail(fmt::format("unknown parameter '{}' of generator '{}' (allowed: {})", k, out.generator, list));
    }
    out.parameters.set(k, read_parameter(params->at(k), *it));
  }
  for (const auto& d : def->params)
    if (!d.default_value && !out.parameters.values.count(d.name))
      (params ? *params : g).fail(fmt::format("missing required parameter '{}' of generator '{}' ({}: {})", d.name,
                                              out.generator, param_kind_name(d.kind), d.doc));
  try {
    (void)generate(out.generator, out.parameters);
  } catch (const ParameterError& e) {
    if (params && params->has(e.parameter())) params->at(e.parameter()).fail(e.what());
    g.fail(e.what());
  } catch (const InputError& e) {
    g.fail(e.what());
  }
}

GeometrySpec read_geometry(const YNode& g, const Scenario& s) {
  GeometrySpec out;
  out.where = g.where();
  out.type = g.at("type").str();
  if (out.type == "box") {
    g.allow_keys({"name", "type", "material", "min", "max", "open"});
    out.min = g.at("min").vec3(Dimension::Length);
    out.max = g.at("max").vec3(Dimension::Length);
    require_box(g, out.min, out.max);
    if (auto o = g.get("open"))
      for (const auto& f : o->items(true)) {
        static const std::set<std::string> faces{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "top", "bottom"};
        if (!faces.count(f.str())) f.fail(fmt::format("unknown face '{}' (xmin xmax ymin ymax zmin zmax top bottom)", f.str()));
        out.open.push_back(f.str());
      }
  } else if (out.type == "plane") {
    g.allow_keys({"name", "type", "material", "point", "normal"});
    out.point = g.at("point").vec3(Dimension::Length);
    out.normal = g.at("normal").vec3(Dimension::Dimensionless);
    if (!(norm(out.normal) > 0)) g.at("normal").fail("the normal must not be zero");
  } else if (out.type == "plate" || out.type == "triangle") {
    g.allow_keys({"name", "type", "material", "corners", "motion", "attach", "hinge", "copies"});
    const std::size_t need = out.type == "plate" ? 4 : 3;
    const auto cs = g.at("corners").items();
    if (cs.size() != need) g.at("corners").fail(fmt::format("a {} needs {} corners, got {}", out.type, need, cs.size()));
    for (const auto& c : cs) out.corners.push_back(c.vec3(Dimension::Length));
    if (!(triangle_area(out.corners[0], out.corners[1], out.corners[2]) > 0) ||
        (need == 4 && !(triangle_area(out.corners[0], out.corners[2], out.corners[3]) > 0)))
      g.at("corners").fail("the corners are collinear: the element has no area");
    if (need == 4) {
      const Vec3 n = cross(out.corners[1] - out.corners[0], out.corners[2] - out.corners[0]);
      const double off = std::fabs(dot(out.corners[3] - out.corners[0], n)) / norm(n);
      const double size = norm(out.corners[2] - out.corners[0]);
      if (off > 1e-9 * size) g.at("corners").fail(fmt::format("the four corners are not in one plane ({} m off)", off));
    }
  } else if (out.type == "mesh" || out.type == "generator") {
    if (out.type == "mesh") {
      g.allow_keys({"name", "type", "material", "file", "scale", "rotate", "translate", "motion", "attach", "hinge", "copies"});
      out.file = resolve(g.at("file"), g.at("file").str());
      if (mesh_file_format(out.file).empty())
        g.at("file").fail(fmt::format("mesh file '{}' is neither STL (.stl) nor OBJ (.obj)", out.file));
      if (!fs::exists(out.file)) g.at("file").fail(fmt::format("mesh file '{}' does not exist", out.file));
    } else {
      g.allow_keys({"name", "type", "material", "generator", "parameters", "scale", "rotate", "translate", "motion", "attach",
                    "hinge", "copies"});
      read_generator(g, out);
    }
    out.scale = g.quantity("scale", Dimension::Dimensionless, 1.0);
    if (!(out.scale > 0)) g.at("scale").fail(fmt::format("scale must be > 0, got {}", out.scale));
    if (auto r = g.get("rotate")) out.rotate = r->vec3(Dimension::Angle);
    if (auto t = g.get("translate")) out.translate = t->vec3(Dimension::Length);
  } else {
    g.at("type").fail(fmt::format("unknown geometry type '{}' (box, plane, plate, triangle, mesh, generator)", out.type));
  }
  out.name = g.str("name", fmt::format("{}{}", out.type, s.geometry.size() + 1));
  if (out.type != "box" && out.type != "plane") read_machine_keys(g, s, out);
  out.material = g.at("material").str();
  require_material(s, g.at("material"), out.material);
  return out;
}

FeedSpec read_feed(const YNode& f, const Scenario& s) {
  f.allow_keys({"name", "region", "rate", "total_mass", "start", "stop", "insert_every", "velocity", "lithology",
                "size_classes", "max_attempts"});
  FeedSpec out;
  out.name = f.str("name", fmt::format("feed{}", s.feed.size() + 1));
  const YNode reg = f.at("region");
  reg.allow_keys({"type", "min", "max"});
  if (reg.str("type", "box") != "box") reg.at("type").fail("only box regions are supported");
  out.region_min = reg.at("min").vec3(Dimension::Length);
  out.region_max = reg.at("max").vec3(Dimension::Length);
  require_box(reg, out.region_min, out.region_max);
  out.rate = f.quantity("rate", Dimension::MassRate, 0.0);
  out.total_mass = f.quantity("total_mass", Dimension::Mass, 0.0);
  if (out.rate < 0) f.at("rate").fail(fmt::format("rate must be >= 0, got {} kg/s", out.rate));
  if (out.total_mass < 0) f.at("total_mass").fail(fmt::format("total_mass must be >= 0, got {} kg", out.total_mass));
  if (out.rate == 0 && out.total_mass == 0) f.fail("give a mass rate (rate: 250 t/h) or a total mass (total_mass: 10 kg)");
  out.start = f.quantity("start", Dimension::Time, 0.0);
  if (auto st = f.get("stop")) out.stop = st->quantity(Dimension::Time);
  if (!(out.stop > out.start)) f.fail(fmt::format("stop ({} s) must be after start ({} s)", out.stop, out.start));
  out.insert_every = f.quantity("insert_every", Dimension::Time, 0.01);
  require_positive(f, out.insert_every, "insert_every");
  if (auto v = f.get("velocity")) out.velocity = v->vec3(Dimension::Velocity);
  if (auto a = f.get("max_attempts")) {
    out.max_attempts = static_cast<int>(a->integer());
    if (out.max_attempts < 1) a->fail("max_attempts must be >= 1");
  }
  // lithology: material -> mass fraction, summing to 1
  const YNode lith = f.at("lithology");
  double sum = 0;
  if (lith.is_scalar()) {
    require_material(s, lith, lith.str());
    out.lithology.emplace_back(lith.str(), 1.0);
    sum = 1;
  } else {
    for (const auto& k : lith.keys()) {
      const YNode v = lith.at(k);
      require_material(s, v, k);
      const double fr = v.number();
      if (!(fr >= 0 && fr <= 1)) v.fail(fmt::format("mass fraction must lie in [0, 1], got {}", fr));
      out.lithology.emplace_back(k, fr);
      sum += fr;
    }
  }
  if (std::fabs(sum - 1.0) > 1e-3) lith.fail(fmt::format("mass fractions sum to {}, not 1", sum));
  for (auto& l : out.lithology) l.second /= sum;
  // size classes
  const YNode classes = f.at("size_classes");
  sum = 0;
  for (const auto& c : classes.items()) {
    c.allow_keys({"range", "fraction", "size"});
    const auto r = c.at("range").quantities(Dimension::Length);
    if (r.size() != 2) c.at("range").fail("expected [lower, upper]");
    SizeClass sc{r[0], r[1], c.at("fraction").number(), 0.5 * (r[0] + r[1])};
    if (!(sc.lower >= 0 && sc.upper > sc.lower))
      c.at("range").fail(fmt::format("need 0 <= lower < upper, got [{}, {}] m", sc.lower, sc.upper));
    if (auto sz = c.get("size")) {
      sc.size = sz->quantity(Dimension::Length);
      if (!(sc.size > 0)) sz->fail(fmt::format("size must be > 0, got {} m", sc.size));
    }
    if (!(sc.fraction >= 0 && sc.fraction <= 1)) c.at("fraction").fail(fmt::format("fraction must lie in [0, 1], got {}", sc.fraction));
    const Vec3 ext = out.region_max - out.region_min;
    if (sc.size > std::min({ext.x, ext.y, ext.z}))
      c.fail(fmt::format("a {} m particle does not fit in the feed region", sc.size));
    sum += sc.fraction;
    out.size_classes.push_back(sc);
  }
  if (out.size_classes.empty()) classes.fail("at least one size class is needed");
  if (std::fabs(sum - 1.0) > 1e-3) classes.fail(fmt::format("fractions sum to {}, not 1", sum));
  for (auto& sc : out.size_classes) sc.fraction /= sum;
  return out;
}

/// A direction given as a vector of any non-zero length, returned as a unit vector.
Vec3 read_unit(const YNode& n, const char* what) {
  const Vec3 v = n.vec3(Dimension::Dimensionless);
  const double l = norm(v);
  if (!(l > 0)) n.fail(fmt::format("the {} must not be zero", what));
  return (1.0 / l) * v;
}

SinkSpec read_sink(const YNode& k, const Scenario& s) {
  SinkSpec out;
  const std::string type = k.at("type").str();
  out.plane = type == "plane";
  if (out.plane) {
    k.allow_keys({"name", "type", "point", "normal"});
    out.point = k.at("point").vec3(Dimension::Length);
    out.normal = read_unit(k.at("normal"), "normal");
  } else if (type == "box") {
    k.allow_keys({"name", "type", "min", "max"});
    out.min = k.at("min").vec3(Dimension::Length);
    out.max = k.at("max").vec3(Dimension::Length);
    require_box(k, out.min, out.max);
  } else {
    k.at("type").fail(fmt::format("unknown sink type '{}' (plane, box)", type));
  }
  out.name = k.str("name", fmt::format("sink{}", s.sinks.size() + 1));
  return out;
}

RegionSpec read_region(const YNode& r) {
  RegionSpec out;
  out.type = r.at("type").str();
  if (out.type == "box") {
    r.allow_keys({"type", "min", "max"});
    out.min = r.at("min").vec3(Dimension::Length);
    out.max = r.at("max").vec3(Dimension::Length);
    require_box(r, out.min, out.max);
  } else if (out.type == "cylinder") {
    r.allow_keys({"type", "base", "axis", "radius", "height"});
    out.base = r.at("base").vec3(Dimension::Length);
    if (auto a = r.get("axis")) {
      out.axis = a->vec3(Dimension::Dimensionless);
      const double l = norm(out.axis);
      if (!(l > 0)) a->fail("the axis must not be zero");
      out.axis = (1.0 / l) * out.axis;
    }
    out.radius = r.at("radius").quantity(Dimension::Length);
    if (!(out.radius > 0)) r.at("radius").fail(fmt::format("radius must be > 0, got {}", out.radius));
    out.height = r.at("height").quantity(Dimension::Length);
    if (!(out.height > 0)) r.at("height").fail(fmt::format("height must be > 0, got {}", out.height));
  } else {
    r.at("type").fail(fmt::format("unknown region type '{}' (box, cylinder)", out.type));
  }
  return out;
}

/// A measurement's `range: [from, to]` of lengths, 0 <= from < to.
void read_range(const YNode& n, const char* what, MeasureSpec& out) {
  const std::vector<double> r = n.quantities(Dimension::Length);
  if (r.size() != 2 || !(r[0] >= 0) || !(r[1] > r[0])) n.fail(fmt::format("expected [from, to] {} with 0 <= from < to", what));
  out.range_lo = r[0];
  out.range_hi = r[1];
}

MeasureSpec read_measure(const YNode& m, const Scenario& s) {
  MeasureSpec out;
  out.name = m.at("name").str();
  out.type = m.at("type").str();
  auto require_part = [&](const YNode& node) {
    const std::string p = node.str();
    const bool known = std::any_of(s.geometry.begin(), s.geometry.end(), [&](const GeometrySpec& g) { return g.name == p; });
    if (!known) node.fail(fmt::format("'{}' is not a geometry entry of this scenario", p));
    return p;
  };
  if (out.type == "region_mass") {
    m.allow_keys({"name", "type", "region"});
    out.region = read_region(m.at("region"));
  } else if (out.type == "piston") {
    m.allow_keys({"name", "type", "part", "direction", "range", "start"});
    out.start = m.quantity("start", Dimension::Time, 0.0);
    if (out.start < 0) m.at("start").fail("start must be >= 0");
    out.part = require_part(m.at("part"));
    if (auto d = m.get("direction")) out.direction = read_unit(*d, "direction");
    read_range(m.at("range"), "displacements", out);
  } else if (out.type == "rebound") {
    m.allow_keys({"name", "type", "point", "normal"});
    out.point = m.at("point").vec3(Dimension::Length);
    if (auto n = m.get("normal")) out.normal = read_unit(*n, "normal");
  } else if (out.type == "onset") {
    m.allow_keys({"name", "type", "part", "threshold", "start", "end_run"});
    out.part = require_part(m.at("part"));
    if (auto e = m.get("end_run")) out.end_run = e->boolean();
    out.threshold = m.quantity("threshold", Dimension::Length, 1e-3);
    if (!(out.threshold > 0)) m.at("threshold").fail("threshold must be > 0");
    out.start = m.quantity("start", Dimension::Time, 0.0);
    if (out.start < 0) m.at("start").fail("start must be >= 0");
  } else if (out.type == "heap") {
    m.allow_keys({"name", "type", "region", "point", "normal", "range", "bin", "still"});
    out.region = read_region(m.at("region"));
    out.point = m.at("point").vec3(Dimension::Length);
    if (auto n = m.get("normal")) out.normal = read_unit(*n, "normal");
    read_range(m.at("range"), "radial distances from the heap's axis", out);
    out.bin = m.quantity("bin", Dimension::Length, 0.0);
    if (out.bin < 0 || (m.get("bin") && !(out.bin > 0))) m.at("bin").fail("bin must be > 0");
    out.still = m.quantity("still", Dimension::Velocity, 0.05);
    if (!(out.still > 0)) m.at("still").fail("still must be > 0");
  } else {
    m.at("type").fail(fmt::format("unknown measurement type '{}' (region_mass, piston, rebound, onset, heap)", out.type));
  }
  return out;
}

BreakageSpec read_breakage(const YNode& b, const Scenario& s) {
  b.allow_keys({"model", "materials", "min_fragment", "log", "rebreak_after"});
  BreakageSpec out;
  out.enabled = true;
  if (auto m = b.get("model"); m && m->str() != "tavares") m->fail(fmt::format("unknown breakage model '{}' (tavares)", m->str()));
  out.min_fragment = b.quantity("min_fragment", Dimension::Length, 0.0);
  if (out.min_fragment < 0) b.at("min_fragment").fail("min_fragment must be >= 0");
  if (auto l = b.get("log")) out.log = l->boolean();
  if (auto rb = b.get("rebreak_after")) {
    if (rb->is_scalar() && rb->str() == "damping_time") {
      out.rebreak_after = -1;
    } else {
      out.rebreak_after = b.quantity("rebreak_after", Dimension::Time, -1.0);
      if (!(out.rebreak_after >= 0)) rb->fail("rebreak_after must be a time >= 0, or 'damping_time'");
    }
  }
  const YNode mats = b.at("materials");
  for (const auto& name : mats.keys()) {
    const YNode e = mats.at(name);
    require_material(s, e, name);
    e.allow_keys({"preset", "gamma", "e_inf", "d0", "phi", "sigma", "A", "b", "d_min", "e_min", "c_t",
                  "truncation_ratio", "kp_kst", "global_damping_time", "global_damping_strength",
                  "local_damping_strength", "max_progeny", "t10_form", "t_family", "tn_alpha", "tn_beta"});
    breakage::TavaresParams p;
    const std::string preset = e.str("preset", name);
    try {
      p = breakage::TavaresParams::paper(preset);
    } catch (const InputError&) {
      if (e.has("preset")) e.at("preset").fail(fmt::format("unknown preset '{}' (sandstone, shale, dolomite of Table 6)", preset));
      e.fail(fmt::format("material '{}' has no Table 6 preset: give preset: sandstone|shale|dolomite and the values to change", name));
    }
    p.gamma = e.quantity("gamma", Dimension::Dimensionless, p.gamma);
    p.e_inf = e.quantity("e_inf", Dimension::SpecificEnergy, p.e_inf);
    p.d0 = e.quantity("d0", Dimension::Length, p.d0);
    p.phi = e.quantity("phi", Dimension::Dimensionless, p.phi);
    p.sigma = e.quantity("sigma", Dimension::Dimensionless, p.sigma);
    p.A = e.quantity("A", Dimension::Dimensionless, p.A); // a fraction; "33.9 %" works
    p.b = e.quantity("b", Dimension::Dimensionless, p.b);
    p.d_min = e.quantity("d_min", Dimension::Length, p.d_min);
    p.e_min = e.quantity("e_min", Dimension::Energy, p.e_min);
    p.c_t = e.quantity("c_t", Dimension::Dimensionless, p.c_t);
    p.truncation_ratio = e.quantity("truncation_ratio", Dimension::Dimensionless, p.truncation_ratio);
    p.kp_kst = e.quantity("kp_kst", Dimension::Dimensionless, p.kp_kst);
    p.global_damping_time = e.quantity("global_damping_time", Dimension::Time, p.global_damping_time);
    p.global_damping_strength = e.quantity("global_damping_strength", Dimension::Dimensionless, p.global_damping_strength);
    p.local_damping_strength = e.quantity("local_damping_strength", Dimension::Dimensionless, p.local_damping_strength);
    if (auto mp = e.get("max_progeny")) p.max_progeny = static_cast<int>(mp->integer());
    if (auto tf = e.get("t10_form")) {
      const std::string f = tf->str();
      if (f == "specific") p.t10_form = breakage::T10Form::Specific;
      else if (f == "relative") p.t10_form = breakage::T10Form::Relative;
      else if (f == "relative_e50") p.t10_form = breakage::T10Form::RelativeE50;
      else tf->fail(fmt::format("unknown t10_form '{}' (relative_e50, specific, relative)", f));
    }
    if (auto tf = e.get("t_family")) {
      const std::string f = tf->str();
      if (f == "incomplete_beta") p.t_family = breakage::TFamily::IncompleteBeta;
      else if (f == "closed_form") p.t_family = breakage::TFamily::ClosedForm;
      else tf->fail(fmt::format("unknown t_family '{}' (incomplete_beta, closed_form)", f));
    }
    // alpha_n, beta_n of t_n = I_t10(alpha_n, beta_n), one per n = 2, 4, 25, 50, 75
    for (const char* key : {"tn_alpha", "tn_beta"}) {
      const auto node = e.get(key);
      if (!node) continue;
      const std::vector<double> v = node->quantities(Dimension::Dimensionless);
      if (v.size() != breakage::kTnFitSizes.size())
        node->fail(fmt::format("expected {} values, one for each n = 2, 4, 25, 50, 75 (t_10 is t10 itself); got {}",
                               breakage::kTnFitSizes.size(), v.size()));
      auto& dst = std::string_view(key) == "tn_alpha" ? p.tn_alpha : p.tn_beta;
      std::copy(v.begin(), v.end(), dst.begin());
    }
    try {
      breakage::validate(p);
    } catch (const InputError& err) {
      e.fail(err.what());
    }
    // the fragments' damping acts on contacts between materials, so it is one setting of the
    // run (Simulation::set_fragment_damping): every material must give the same values
    if (!out.materials.empty()) {
      const auto& [first, q] = out.materials.front();
      if (q.global_damping_time != p.global_damping_time || q.global_damping_strength != p.global_damping_strength ||
          q.local_damping_strength != p.local_damping_strength)
        e.fail(fmt::format("fragment damping differs from '{}' (global_damping_time {} s, global_damping_strength {}, "
                           "local_damping_strength {}; here {} s, {}, {}): it is one setting for the whole run, "
                           "give every material the same values",
                           first, q.global_damping_time, q.global_damping_strength, q.local_damping_strength,
                           p.global_damping_time, p.global_damping_strength, p.local_damping_strength));
    }
    out.materials.emplace_back(name, p);
  }
  return out;
}

} // namespace

bool RegionSpec::contains(Vec3 x) const {
  if (type == "box") return x.x >= min.x && x.x <= max.x && x.y >= min.y && x.y <= max.y && x.z >= min.z && x.z <= max.z;
  const Vec3 r = x - base;
  const double h = dot(r, axis);
  if (h < 0 || h > height) return false;
  return norm2(r - h * axis) <= radius * radius;
}

double RegionSpec::volume() const {
  if (type == "box") return (max.x - min.x) * (max.y - min.y) * (max.z - min.z);
  return std::numbers::pi * radius * radius * height;
}

double resolved_size(const Scenario& sc, const std::string& material) {
  if (!sc.breakage.enabled) return 0;
  for (const auto& [name, p] : sc.breakage.materials)
    if (name == material) return sc.breakage.min_fragment > 0 ? sc.breakage.min_fragment : p.d_min;
  return 0;
}

bool fed_as_fines(const Scenario& sc, const SizeClass& c, const std::string& material) {
  return c.size < resolved_size(sc, material);
}

void load_material_library(const std::string& path, MaterialTable& table) {
  const YNode root = YNode::load_file(path);
  root.allow_keys({"materials", "interactions", "source"});
  read_materials(root, table);
}

namespace {
Scenario parse_scenario(YNode root, const std::string& path, const std::vector<std::string>& overrides);
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_scenario(YNode::load_file(path), path, overrides);
}

Scenario load_scenario_text(const std::string& text, const std::string& label, const std::vector<std::string>& overrides) {
  return parse_scenario(YNode::load_text(text, label), label, overrides);
}

namespace {

/// `--set` edits applied to the tree in place (yaml-cpp nodes are handles), so untouched values
/// keep their line and column for messages; a Clone would drop them.
YNode with_overrides(YNode root, const std::vector<std::string>& overrides) {
  if (overrides.empty()) return root;
  YAML::Node tree = root.raw();
  YNode::Overrides sets;
  for (const auto& o : overrides) sets.emplace_back(apply_override(tree, o), o);
  return root.with_overrides(std::move(sets));
}

void read_seed(const YNode& root, Scenario& s) {
  if (auto sd = root.get("seed")) {
    const long long v = sd->integer();
    if (v < 0) sd->fail("seed must be >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
}

void read_domain(const YNode& dom, Scenario& s) {
  dom.allow_keys({"min", "max"});
  s.domain_min = dom.at("min").vec3(Dimension::Length);
  s.domain_max = dom.at("max").vec3(Dimension::Length);
  require_box(dom, s.domain_min, s.domain_max);
}

void read_time(const YNode& time, Scenario& s) {
  time.allow_keys({"step", "end", "force_step"});
  s.dt = time.at("step").quantity(Dimension::Time);
  require_positive(time.at("step"), s.dt, "step");
  s.end = time.at("end").quantity(Dimension::Time);
  require_positive(time.at("end"), s.end, "end");
  if (auto f = time.get("force_step")) s.force_dt = f->boolean();
}

void read_contact(const YNode& c, Scenario& s) {
  c.allow_keys({"model", "rolling", "skin", "limit_damping", "list_updates", "partial_builds", "exact_sums"});
  if (auto m = c.get("model"); m && m->str() != "hertz_mindlin")
    m->fail(fmt::format("unknown contact model '{}' (hertz_mindlin)", m->str()));
  std::string why;
  if (auto r = c.get("rolling"); r && !parse_rolling_model(r->str(), s.rolling, &why)) r->fail(why);
  if (auto l = c.get("limit_damping")) s.limit_damping = l->boolean();
  if (auto u = c.get("list_updates")) s.list_updates = u->boolean();
  if (auto u = c.get("partial_builds")) s.partial_builds = u->boolean();
  if (auto e = c.get("exact_sums")) s.exact_sums = e->boolean();
  s.skin = c.quantity("skin", Dimension::Length, 0.0);
  if (s.skin < 0) c.at("skin").fail(fmt::format("skin must be >= 0, got {} m", s.skin));
}

/// Geometry entries, feeds, sinks and measurements share one name space.
class UniqueNames {
public:
  void add(const YNode& at, const std::string& n) {
    if (!names_.insert(n).second) at.fail(fmt::format("the name '{}' is used twice", n));
  }

private:
  std::set<std::string> names_;
};

/// The list under `key` (if any), each item read by `read(item, s)` and its name checked.
template <class Spec, class Read>
void read_named_list(const YNode& root, const char* key, std::vector<Spec>& out, Read read, const Scenario& s,
                     UniqueNames& names) {
  if (auto list = root.get(key))
    for (const auto& item : list->items()) {
      out.push_back(read(item, s));
      names.add(item, out.back().name);
    }
}

void read_initial_particles(const YNode& list, Scenario& s) {
  for (const auto& p : list.items()) {
    p.allow_keys({"file", "material"});
    InitialParticlesSpec ip{resolve(p.at("file"), p.at("file").str()), p.str("material", "")};
    if (!fs::exists(ip.file)) p.at("file").fail(fmt::format("particle file '{}' does not exist", ip.file));
    if (!ip.material.empty()) require_material(s, p.at("material"), ip.material);
    s.particles.push_back(ip);
  }
}

void read_output(const YNode& out, OutputSpec& o) {
  out.allow_keys({"every", "checkpoint_every", "vtk", "plots", "fields", "wear_coefficient", "stl", "final_particles"});
  o.every = out.quantity("every", Dimension::Time, o.every);
  require_positive(out, o.every, "output.every");
  o.checkpoint_every = out.quantity("checkpoint_every", Dimension::Time, 0.0);
  if (o.checkpoint_every < 0) out.at("checkpoint_every").fail("checkpoint_every must be >= 0");
  if (auto v = out.get("vtk")) o.vtk = v->boolean();
  if (auto p = out.get("plots")) o.plots = p->boolean();
  if (auto p = out.get("stl")) o.stl = p->boolean();
  if (auto p = out.get("final_particles")) o.final_particles = p->boolean();
  if (auto w = out.get("wear_coefficient")) {
    o.wear_coefficient = w->number();
    if (!(o.wear_coefficient >= 0)) w->fail("wear_coefficient (Archard k/H, 1/Pa) must be >= 0");
  }
  if (auto fl = out.get("fields"))
    for (const auto& f : fl->items(true)) {
      // radius, velocity, angular_velocity, material, id, mass and the model state are always
      // written; these add arrays
      static const std::set<std::string> known{"force", "torque"};
      if (!known.count(f.str())) f.fail(fmt::format("unknown field '{}' (extra particle fields: force, torque)", f.str()));
      o.fields.push_back(f.str());
    }
}

void read_analysis(const YNode& an, AnalysisSpec& a) {
  an.allow_keys({"stabilisation_interval", "stabilisation_count", "sieve_anchor", "reference_psd"});
  a.stabilisation_interval = an.quantity("stabilisation_interval", Dimension::Time, 0.5);
  require_positive(an, a.stabilisation_interval, "stabilisation_interval");
  if (auto c = an.get("stabilisation_count")) {
    a.stabilisation_count = static_cast<int>(c->integer());
    if (a.stabilisation_count < 1) c->fail("stabilisation_count must be >= 1");
  }
  a.sieve_anchor = an.quantity("sieve_anchor", Dimension::Length, 1e-3);
  require_positive(an, a.sieve_anchor, "sieve_anchor");
  if (auto r = an.get("reference_psd")) {
    a.reference_psd = resolve(*r, r->str());
    if (!fs::exists(a.reference_psd)) r->fail(fmt::format("file '{}' does not exist", a.reference_psd));
  }
}

/// Every pair of materials that can meet must have coefficients: checked here, before any
/// particle exists, so the message can point at the scenario.
void check_interactions(const YNode& root, const Scenario& s) {
  std::vector<std::pair<std::string, std::string>> movers; // material, where it comes from
  for (std::size_t i = 0; i < s.feed.size(); ++i)
    for (const auto& l : s.feed[i].lithology) movers.emplace_back(l.first, fmt::format("feed '{}'", s.feed[i].name));
  for (const auto& p : s.particles)
    if (!p.material.empty()) movers.emplace_back(p.material, fmt::format("particles from '{}'", p.file));
  std::vector<std::string> others;
  for (const auto& m : movers) others.push_back(m.first);
  for (const auto& g : s.geometry) others.push_back(g.material);
  for (const auto& [a, where] : movers)
    for (const auto& b : others) {
      const auto ia = *s.materials.find(a), ib = *s.materials.find(b);
      if (!s.materials.has_pair(ia, ib))
        root.fail(fmt::format("no interaction defined for the material pair '{}'-'{}' (needed by {}); add it under "
                              "interactions:", a, b, where));
    }
}

Scenario parse_scenario(YNode root, const std::string& path, const std::vector<std::string>& overrides) {
  root = with_overrides(std::move(root), overrides);
  root.allow_keys({"name", "seed", "materials", "interactions", "domain", "gravity", "time", "contact", "geometry",
                   "particles", "feed", "sinks", "output", "analysis", "breakage", "measure"});
  Scenario s;
  s.file = path;
  s.name = root.str("name", fs::path(path).stem().string());
  read_seed(root, s);
  read_materials(root, s.materials);
  read_domain(root.at("domain"), s);
  if (auto g = root.get("gravity")) s.gravity = g->vec3(Dimension::Acceleration);
  read_time(root.at("time"), s);
  if (auto c = root.get("contact")) read_contact(*c, s);
  UniqueNames names;
  read_named_list(root, "geometry", s.geometry, read_geometry, s, names);
  if (auto parts = root.get("particles")) read_initial_particles(*parts, s);
  read_named_list(root, "feed", s.feed, read_feed, s, names);
  read_named_list(root, "sinks", s.sinks, read_sink, s, names);
  read_named_list(root, "measure", s.measure, read_measure, s, names);
  if (auto out = root.get("output")) read_output(*out, s.output);
  if (auto an = root.get("analysis")) read_analysis(*an, s.analysis);
  if (auto b = root.get("breakage")) s.breakage = read_breakage(*b, s);
  check_interactions(root, s);
  return s;
}
} // namespace

} // namespace rubble
