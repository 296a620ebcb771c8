#include "rubble/geometry/generator_table.hpp"

#include <climits>
#include <functional>

#include <fmt/format.h>

#include "rubble/core/error.hpp"

namespace rubble {

namespace {

using K = ParamKind;
const std::optional<ParamValue> kRequired = std::nullopt;
const std::vector<std::string> kFaces{"xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "top", "bottom"};

ParamDef P(std::string name, K kind, std::optional<ParamValue> def, std::string doc, std::vector<std::string> choices = {}) {
  return {std::move(name), kind, std::move(def), std::move(doc), std::move(choices)};
}

/// The arguments with the defaults filled in, read by name and kind.
class Resolved {
public:
  Resolved(const GeneratorDef& def, const GeneratorArgs& args) : def_(def) {
    for (const auto& [name, v] : args.values) {
      const ParamDef* pd = find(name);
      if (!pd) {
        std::string list;
        for (const auto& q : def.params) list += (list.empty() ? "" : ", ") + q.name;
        throw ParameterError(name, fmt::format("{}: unknown parameter '{}' (parameters of {}: {})", def.name, name, def.name, list));
      }
      if (!holds_kind(pd->kind, v))
        throw ParameterError(name, fmt::format("{}: parameter '{}' must be a {}", def.name, name, param_kind_name(pd->kind)));
      auto check_choice = [&](const std::string& word) {
        if (pd->choices.empty()) return;
        for (const auto& c : pd->choices)
          if (c == word) return;
        std::string list;
        for (const auto& c : pd->choices) list += (list.empty() ? "" : " ") + c;
        throw ParameterError(name, fmt::format("{}: {} = '{}' is not one of: {}", def.name, name, word, list));
      };
      if (pd->kind == K::String) check_choice(std::get<std::string>(v));
      if (pd->kind == K::StringList)
        for (const auto& w : std::get<std::vector<std::string>>(v)) check_choice(w);
      values_[name] = v;
    }
    for (const auto& q : def.params) {
      if (values_.count(q.name)) continue;
      if (!q.default_value)
        throw ParameterError(q.name, fmt::format("{}: missing required parameter '{}' ({}: {})", def.name, q.name,
                                                 param_kind_name(q.kind), q.doc));
      values_[q.name] = *q.default_value;
    }
  }
  [[nodiscard]] double num(const std::string& n) const { return std::get<double>(values_.at(n)); }
  [[nodiscard]] int count(const std::string& n) const {
    const long long v = std::get<long long>(values_.at(n));
    if (v < INT_MIN || v > INT_MAX) throw ParameterError(n, fmt::format("{}: {} = {} is out of range", def_.name, n, v));
    return static_cast<int>(v);
  }
  [[nodiscard]] bool flag(const std::string& n) const { return std::get<bool>(values_.at(n)); }
  [[nodiscard]] const std::string& word(const std::string& n) const { return std::get<std::string>(values_.at(n)); }
  [[nodiscard]] const std::vector<std::string>& words(const std::string& n) const {
    return std::get<std::vector<std::string>>(values_.at(n));
  }
  [[nodiscard]] Vec3 vec(const std::string& n) const { return std::get<Vec3>(values_.at(n)); }

private:
  const ParamDef* find(const std::string& name) const {
    for (const auto& q : def_.params)
      if (q.name == name) return &q;
    return nullptr;
  }
  const GeneratorDef& def_;
  std::map<std::string, ParamValue> values_;
};

struct Entry {
  GeneratorDef def;
  std::function<TriangleMesh(const Resolved&)> make;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {{"box", "Axis-aligned closed box centred on the origin, two triangles a face, normals outward.",
        {P("size", K::Vec3Length, kRequired, "edge lengths along x, y, z"),
         P("open", K::StringList, std::vector<std::string>{}, "faces left out", kFaces)}},
       [](const Resolved& a) { return box(a.vec("size"), a.words("open")); }},
      {{"plate", "Rectangle in z = 0 centred on the origin, normal +z, in nx x ny cells of two triangles.",
        {P("size_x", K::Length, kRequired, "extent along x"), P("size_y", K::Length, kRequired, "extent along y"),
         P("nx", K::Count, 1LL, "cells along x"), P("ny", K::Count, 1LL, "cells along y")}},
       [](const Resolved& a) { return plate(a.num("size_x"), a.num("size_y"), a.count("nx"), a.count("ny")); }},
      {{"cylinder", "Prism over a regular polygon, axis along z, origin at the middle of the axis; closed with both caps.",
        {P("radius", K::Length, kRequired, "radius of the polygon's vertices"),
         P("length", K::Length, kRequired, "along the axis, z from -length/2 to length/2"),
         P("segments", K::Count, 32LL, "polygon sides, >= 3"),
         P("bottom_cap", K::Boolean, true, "disc at z = -length/2"), P("top_cap", K::Boolean, true, "disc at z = +length/2"),
         P("inward", K::Boolean, false, "normals towards the axis (inside of a drum shell)")}},
       [](const Resolved& a) {
         return cylinder({a.num("radius"), a.num("length"), a.count("segments"), a.flag("bottom_cap"), a.flag("top_cap"),
                          a.flag("inward")});
       }},
      {{"pouring_stand", "The paper's two-box stand (open tops): origin at the centre of the lower box's floor, z up; "
                         "the upper box's floor at drop_height has the opening.",
        {P("upper_size", K::Vec3Length, kRequired, "inner x, y, z of the upper box"),
         P("lower_size", K::Vec3Length, kRequired, "inner x, y, z of the lower box"),
         P("drop_height", K::Length, kRequired, "upper floor above the lower floor, >= lower_size z"),
         P("opening_x", K::Length, kRequired, "opening in the upper floor, along x"),
         P("opening_y", K::Length, kRequired, "opening in the upper floor, along y"),
         P("opening_offset_x", K::Length, 0.0, "x of the opening's centre")}},
       [](const Resolved& a) {
         return pouring_stand({a.vec("upper_size"), a.vec("lower_size"), a.num("drop_height"), a.num("opening_x"),
                               a.num("opening_y"), a.num("opening_offset_x")});
       }},
      {{"gate", "The plate closing the pouring stand's opening, in the stand's frame (same parameters), normal -z.",
        {P("opening_x", K::Length, kRequired, "as pouring_stand"), P("opening_y", K::Length, kRequired, "as pouring_stand"),
         P("drop_height", K::Length, kRequired, "as pouring_stand: the gate lies in z = drop_height"),
         P("opening_offset_x", K::Length, 0.0, "as pouring_stand"),
         P("overlap", K::Length, 0.0, "the gate exceeds the opening by this on every side")}},
       [](const Resolved& a) {
         return gate({a.num("opening_x"), a.num("opening_y"), a.num("drop_height"), a.num("opening_offset_x"),
                      a.num("overlap")});
       }},
      {{"grate", "Parallel closed cuboid bars along y, side by side along x, centred in x and y, tops in z = 0.",
        {P("bar_width", K::Length, kRequired, "across the bars (x)"), P("bar_height", K::Length, kRequired, "(z)"),
         P("length", K::Length, kRequired, "along the bars (y)"), P("gap", K::Length, kRequired, "clear gap between bars"),
         P("count", K::Count, 0LL, "number of bars (0: as many as fit in width)"),
         P("width", K::Length, 0.0, "total width to fill (with count 0)")}},
       [](const Resolved& a) {
         return grate({a.num("bar_width"), a.num("bar_height"), a.num("length"), a.num("gap"), a.count("count"),
                       a.num("width")});
       }},
      {{"slotted_plate", "Plate in z = 0 centred on the origin, normal +z, minus a centred array of rectangular slots.",
        {P("size_x", K::Length, kRequired, "plate along x"), P("size_y", K::Length, kRequired, "plate along y"),
         P("slot_x", K::Length, kRequired, "one slot along x"), P("slot_y", K::Length, kRequired, "one slot along y"),
         P("slots_x", K::Count, 1LL, "slots along x"), P("slots_y", K::Count, 1LL, "slots along y"),
         P("pitch_x", K::Length, 0.0, "slot centre to centre along x (0: size_x / slots_x)"),
         P("pitch_y", K::Length, 0.0, "slot centre to centre along y (0: size_y / slots_y)")}},
       [](const Resolved& a) {
         return slotted_plate({a.num("size_x"), a.num("size_y"), a.num("slot_x"), a.num("slot_y"), a.count("slots_x"),
                               a.count("slots_y"), a.num("pitch_x"), a.num("pitch_y")});
       }},
      {{"rotor", "Hammer crusher rotor: closed discs along the z axis (origin at the middle) with closed pins in the "
                 "gaps between them.",
        {P("disc_radius", K::Length, kRequired, "radius of a disc"), P("disc_thickness", K::Length, kRequired, "of a disc"),
         P("disc_count", K::Count, kRequired, "number of discs, >= 2"),
         P("disc_spacing", K::Length, kRequired, "disc centre to centre, > disc_thickness"),
         P("pin_circle_radius", K::Length, kRequired, "distance of the pin axes from the rotor axis"),
         P("pin_radius", K::Length, kRequired, "radius of a pin"),
         P("pins_per_disc", K::Count, kRequired, "pins around the axis in each gap"),
         P("pin_phase", K::Angle, 0.0, "angle of the first pin from +x"),
         P("segments", K::Count, 48LL, "polygon sides of a disc"), P("pin_segments", K::Count, 16LL, "polygon sides of a pin")}},
       [](const Resolved& a) {
         return rotor({a.num("disc_radius"), a.num("disc_thickness"), a.count("disc_count"), a.num("disc_spacing"),
                       a.num("pin_circle_radius"), a.num("pin_radius"), a.count("pins_per_disc"), a.num("pin_phase"),
                       a.count("segments"), a.count("pin_segments")});
       }},
      {{"hammer", "Closed cuboid hammer blade: origin at the pin centre, pin axis along z, blade along +x.",
        {P("length", K::Length, kRequired, "along x"), P("width", K::Length, kRequired, "along y"),
         P("thickness", K::Length, kRequired, "along z (the pin axis)"),
         P("pin_offset", K::Length, kRequired, "distance of the pin centre from the blade's end, in (0, length)")}},
       [](const Resolved& a) { return hammer(a.num("length"), a.num("width"), a.num("thickness"), a.num("pin_offset")); }},
      {{"single_sided_hammer",
        "Single-sided hammer (paper section 3.3): the hammer outline, full width near the pin and along the striking "
        "face, the trailing side of the outer part cut away to keep a given fraction of the volume.",
        {P("length", K::Length, kRequired, "along x"), P("width", K::Length, kRequired, "along y"),
         P("thickness", K::Length, kRequired, "along z (the pin axis)"),
         P("pin_offset", K::Length, kRequired, "distance of the pin centre from the blade's end, in (0, length)"),
         P("keep", K::Number, 0.6, "volume (mass) kept, of the full cuboid, in (0, 1)"),
         P("neck", K::Length, kRequired, "length from the blade's end kept at full width (the mounting ring)"),
         P("face", K::String, std::string("-y"), "the striking face, which leads in the rotor's turn", {"+y", "-y"})}},
       [](const Resolved& a) {
         return single_sided_hammer(a.num("length"), a.num("width"), a.num("thickness"), a.num("pin_offset"),
                                    a.num("keep"), a.num("neck"), a.word("face") == "+y" ? 1 : -1);
       }},
      {{"jaw_plate", "Working face of one jaw: origin at the middle of the outlet, z up, y along the width; fixed jaw "
                     "on -x, moving jaw on +x, normals into the chamber.",
        {P("height", K::Length, kRequired, "vertical extent of the face"), P("width", K::Length, kRequired, "along y"),
         P("angle", K::Angle, kRequired, "of the face from the vertical, [0, 90) deg"),
         P("gap", K::Length, kRequired, "outlet gap (closed-side setting) between the two faces at z = 0"),
         P("side", K::String, kRequired, "which jaw", {"fixed", "moving"}),
         P("teeth", K::Count, 0LL, "triangular teeth across the width (0: flat)"),
         P("tooth_depth", K::Length, 0.0, "depth of the teeth, normal to the face")}},
       [](const Resolved& a) {
         return jaw_plate({a.num("height"), a.num("width"), a.num("angle"), a.num("gap"),
                           a.word("side") == "moving" ? JawSide::Moving : JawSide::Fixed, a.count("teeth"),
                           a.num("tooth_depth")});
       }},
  };
  return table;
}

} // namespace

const std::vector<GeneratorDef>& generator_table() {
  static const std::vector<GeneratorDef> defs = [] {
    std::vector<GeneratorDef> d;
    for (const auto& e : entries()) d.push_back(e.def);
    return d;
  }();
  return defs;
}

const GeneratorDef* find_generator(const std::string& name) {
  for (const auto& d : generator_table())
    if (d.name == name) return &d;
  return nullptr;
}

std::string generator_names() {
  std::string out;
  for (const auto& d : generator_table()) out += (out.empty() ? "" : ", ") + d.name;
  return out;
}

const char* param_kind_name(ParamKind k) {
  switch (k) {
  case K::Length: return "length";
  case K::Angle: return "angle";
  case K::Number: return "number";
  case K::Count: return "count";
  case K::Boolean: return "boolean";
  case K::String: return "string";
  case K::StringList: return "list of strings";
  case K::Vec3Length: return "[x, y, z] length";
  }
  return "?";
}

bool holds_kind(ParamKind k, const ParamValue& v) {
  switch (k) {
  case K::Length:
  case K::Number:
  case K::Angle: return std::holds_alternative<double>(v);
  case K::Count: return std::holds_alternative<long long>(v);
  case K::Boolean: return std::holds_alternative<bool>(v);
  case K::String: return std::holds_alternative<std::string>(v);
  case K::StringList: return std::holds_alternative<std::vector<std::string>>(v);
  case K::Vec3Length: return std::holds_alternative<Vec3>(v);
  }
  return false;
}

std::string format_param_value(ParamKind k, const ParamValue& v) {
  if (!holds_kind(k, v)) return "?";
  switch (k) {
  case K::Length: return fmt::format("{} m", std::get<double>(v));
  case K::Angle: return fmt::format("{} rad", std::get<double>(v));
  case K::Number: return fmt::format("{}", std::get<double>(v));
  case K::Count: return fmt::format("{}", std::get<long long>(v));
  case K::Boolean: return std::get<bool>(v) ? "true" : "false";
  case K::String: return std::get<std::string>(v);
  case K::StringList: {
    std::string out;
    for (const auto& w : std::get<std::vector<std::string>>(v)) out += (out.empty() ? "" : ", ") + w;
    return "[" + out + "]";
  }
  case K::Vec3Length: {
    const Vec3 p = std::get<Vec3>(v);
    return fmt::format("[{}, {}, {}] m", p.x, p.y, p.z);
  }
  }
  return "?";
}

TriangleMesh generate(const std::string& type, const GeneratorArgs& args) {
  for (const auto& e : entries())
    if (e.def.name == type) return e.make(Resolved(e.def, args));
  throw InputError(fmt::format("unknown generator '{}' ({})", type, generator_names()));
}

std::string generators_markdown() {
  std::string out;
  for (const auto& d : generator_table()) {
    out += fmt::format("### `{}`\n{}\n\n| parameter | kind | default | meaning |\n| --- | --- | --- | --- |\n", d.name, d.doc);
    for (const auto& q : d.params) {
      std::string doc = q.doc;
      if (!q.choices.empty()) {
        std::string c;
        for (const auto& w : q.choices) c += (c.empty() ? "" : ", ") + w;
        doc += fmt::format(" ({}: {})", q.kind == K::String ? "one of" : "any of", c);
      }
      out += fmt::format("| `{}` | {} | {} | {} |\n", q.name, param_kind_name(q.kind),
                         q.default_value ? fmt::format("`{}`", format_param_value(q.kind, *q.default_value))
                                         : std::string("required"), doc);
    }
    out += "\n";
  }
  return out;
}

} // namespace rubble
