#include "rubble/geometry/generators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace rubble {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr long long kMaxCells = 10'000'000; // a generator makes at most ~2e7 triangles

// ---- argument checks: the message names the generator, the parameter and its value

void positive(const char* gen, const char* name, double v) {
  if (!(std::isfinite(v) && v > 0)) throw ParameterError(name, fmt::format("{}: {} = {} m must be > 0", gen, name, v));
}

void non_negative(const char* gen, const char* name, double v) {
  if (!(std::isfinite(v) && v >= 0)) throw ParameterError(name, fmt::format("{}: {} = {} m must be >= 0", gen, name, v));
}

void at_least(const char* gen, const char* name, long long v, long long lo) {
  if (v < lo) throw ParameterError(name, fmt::format("{}: {} = {} must be >= {}", gen, name, v, lo));
  if (v > kMaxCells) throw ParameterError(name, fmt::format("{}: {} = {} is more than {}", gen, name, v, kMaxCells));
}

void positive_size(const char* gen, const char* name, Vec3 s) {
  if (!(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z) && s.x > 0 && s.y > 0 && s.z > 0))
    throw ParameterError(name, fmt::format("{}: {} = [{}, {}, {}] m must be > 0 on every axis", gen, name, s.x, s.y, s.z));
}

// ---- building blocks

/// Two triangles (a, b, c), (a, c, d): a to d run counter-clockwise seen from the normal.
void quad(TriangleMesh& m, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

void flip(TriangleMesh& m, std::size_t from = 0) {
  for (std::size_t k = from; k < m.triangles.size(); ++k) std::swap(m.triangles[k][1], m.triangles[k][2]);
}

void append(TriangleMesh& to, const TriangleMesh& part, Vec3 shift = {}) {
  for (auto t : part.triangles) {
    for (Vec3& v : t) v += shift;
    to.triangles.push_back(t);
  }
}

enum Face : unsigned { XMin = 1, XMax = 2, YMin = 4, YMax = 8, ZMin = 16, ZMax = 32 };

/// Faces of the cuboid [lo, hi] not in `open`, normals outward.
void cuboid(TriangleMesh& m, Vec3 lo, Vec3 hi, unsigned open = 0) {
  const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  if (!(open & XMin)) quad(m, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0});
  if (!(open & XMax)) quad(m, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1});
  if (!(open & YMin)) quad(m, {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1});
  if (!(open & YMax)) quad(m, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0});
  if (!(open & ZMin)) quad(m, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0});
  if (!(open & ZMax)) quad(m, {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1});
}

/// The rectangles [xs[i], xs[i+1]] x [ys[j], ys[j+1]] in the plane z, except those with
/// skip(i, j) and those of zero width; normals +z, or -z with `down`.
template <class Skip>
void grid_surface(TriangleMesh& m, const std::vector<double>& xs, const std::vector<double>& ys, double z, bool down,
                  Skip skip) {
  for (std::size_t j = 0; j + 1 < ys.size(); ++j)
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
      if (skip(i, j) || !(xs[i + 1] > xs[i]) || !(ys[j + 1] > ys[j])) continue;
      const Vec3 a{xs[i], ys[j], z}, b{xs[i + 1], ys[j], z}, c{xs[i + 1], ys[j + 1], z}, d{xs[i], ys[j + 1], z};
      if (down) quad(m, a, d, c, b);
      else quad(m, a, b, c, d);
    }
}

void check_rotor(const RotorParams& p) {
  const char* g = "rotor";
  positive(g, "disc_radius", p.disc_radius);
  positive(g, "disc_thickness", p.disc_thickness);
  at_least(g, "disc_count", p.disc_count, 2);
  positive(g, "disc_spacing", p.disc_spacing);
  if (!(p.disc_spacing > p.disc_thickness))
    throw ParameterError("disc_spacing", fmt::format("rotor: disc_spacing = {} m must exceed disc_thickness = {} m (the "
                                                     "pins and hammers sit in the gaps)", p.disc_spacing, p.disc_thickness));
  non_negative(g, "pin_circle_radius", p.pin_circle_radius);
  positive(g, "pin_radius", p.pin_radius);
  at_least(g, "pins_per_disc", p.pins_per_disc, 1);
  if (!std::isfinite(p.pin_phase)) throw ParameterError("pin_phase", fmt::format("rotor: pin_phase = {} rad", p.pin_phase));
  at_least(g, "segments", p.segments, 3);
  at_least(g, "pin_segments", p.pin_segments, 3);
  const double apothem = p.disc_radius * std::cos(kPi / p.segments); // the polygon's inscribed circle
  if (p.pin_circle_radius + p.pin_radius > apothem)
    throw ParameterError("pin_circle_radius",
                         fmt::format("rotor: pin_circle_radius = {} m plus pin_radius = {} m reach beyond the discs (their "
                                     "{}-gon has an inscribed radius of {} m)", p.pin_circle_radius, p.pin_radius,
                                     p.segments, apothem));
  if (p.pins_per_disc >= 2 && !(p.pin_circle_radius * std::sin(kPi / p.pins_per_disc) > p.pin_radius))
    throw ParameterError("pin_radius", fmt::format("rotor: {} pins of pin_radius = {} m at pin_circle_radius = {} m overlap",
                                                   p.pins_per_disc, p.pin_radius, p.pin_circle_radius));
  if (static_cast<long long>(p.disc_count) * p.pins_per_disc > kMaxCells)
    throw ParameterError("pins_per_disc", fmt::format("rotor: {} discs x {} pins are too many", p.disc_count, p.pins_per_disc));
}

void check_jaw(const JawPlateParams& p) {
  const char* g = "jaw_plate";
  positive(g, "height", p.height);
  positive(g, "width", p.width);
  positive(g, "gap", p.gap);
  if (!(p.angle >= 0 && p.angle < kPi / 2))
    throw ParameterError("angle", fmt::format("jaw_plate: angle = {} rad ({} deg) must lie in [0, 90) deg from the vertical",
                                              p.angle, p.angle * 180 / kPi));
  at_least(g, "teeth", p.teeth, 0);
  if (p.teeth > 0) positive(g, "tooth_depth", p.tooth_depth);
  else if (p.tooth_depth != 0)
    throw ParameterError("tooth_depth", fmt::format("jaw_plate: tooth_depth = {} m needs teeth >= 1 (teeth = 0: a flat face)",
                                                    p.tooth_depth));
}

} // namespace

TriangleMesh box(Vec3 size, const std::vector<std::string>& open) {
  positive_size("box", "size", size);
  unsigned mask = 0;
  for (const auto& o : open) {
    if (o == "xmin") mask |= XMin;
    else if (o == "xmax") mask |= XMax;
    else if (o == "ymin") mask |= YMin;
    else if (o == "ymax") mask |= YMax;
    else if (o == "zmin" || o == "bottom") mask |= ZMin;
    else if (o == "zmax" || o == "top") mask |= ZMax;
    else throw ParameterError("open", fmt::format("box: unknown face '{}' in open (xmin xmax ymin ymax zmin zmax top bottom)", o));
  }
  TriangleMesh m;
  cuboid(m, -0.5 * size, 0.5 * size, mask);
  if (m.triangles.empty()) throw ParameterError("open", "box: open leaves no face");
  return m;
}

TriangleMesh plate(double size_x, double size_y, int nx, int ny) {
  positive("plate", "size_x", size_x);
  positive("plate", "size_y", size_y);
  at_least("plate", "nx", nx, 1);
  at_least("plate", "ny", ny, 1);
  if (static_cast<long long>(nx) * ny > kMaxCells)
    throw ParameterError("nx", fmt::format("plate: nx x ny = {} x {} cells are more than {}", nx, ny, kMaxCells));
  std::vector<double> xs(nx + 1), ys(ny + 1);
  for (int i = 0; i <= nx; ++i) xs[i] = size_x * (static_cast<double>(i) / nx - 0.5);
  for (int j = 0; j <= ny; ++j) ys[j] = size_y * (static_cast<double>(j) / ny - 0.5);
  TriangleMesh m;
  m.triangles.reserve(2 * static_cast<std::size_t>(nx) * ny);
  grid_surface(m, xs, ys, 0.0, false, [](std::size_t, std::size_t) { return false; });
  return m;
}

TriangleMesh cylinder(const CylinderParams& p) {
  positive("cylinder", "radius", p.radius);
  positive("cylinder", "length", p.length);
  at_least("cylinder", "segments", p.segments, 3);
  const int n = p.segments;
  std::vector<Vec3> ring(n);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPi * k / n;
    ring[k] = {p.radius * std::cos(a), p.radius * std::sin(a), 0};
  }
  const Vec3 lo{0, 0, -0.5 * p.length}, hi{0, 0, 0.5 * p.length};
  TriangleMesh m;
  for (int k = 0; k < n; ++k) {
    const Vec3 a = ring[k], b = ring[(k + 1) % n];
    quad(m, a + lo, b + lo, b + hi, a + hi);
    if (p.bottom_cap) m.triangles.push_back({lo, b + lo, a + lo});
    if (p.top_cap) m.triangles.push_back({hi, a + hi, b + hi});
  }
  if (p.inward) flip(m);
  return m;
}

TriangleMesh pouring_stand(const PouringStandParams& p) {
  const char* g = "pouring_stand";
  positive_size(g, "upper_size", p.upper_size);
  positive_size(g, "lower_size", p.lower_size);
  positive(g, "drop_height", p.drop_height);
  if (p.drop_height < p.lower_size.z)
    throw ParameterError("drop_height", fmt::format("pouring_stand: drop_height = {} m must be >= the lower box's height "
                                                    "lower_size.z = {} m (the upper box stands above it)",
                                                    p.drop_height, p.lower_size.z));
  positive(g, "opening_x", p.opening_x);
  positive(g, "opening_y", p.opening_y);
  if (!std::isfinite(p.opening_offset_x))
    throw ParameterError("opening_offset_x", fmt::format("pouring_stand: opening_offset_x = {} m", p.opening_offset_x));
  const Vec3 u = p.upper_size, l = p.lower_size;
  if (p.opening_x > u.x)
    throw ParameterError("opening_x", fmt::format("pouring_stand: opening_x = {} m is wider than the upper box's floor "
                                                  "(upper_size.x = {} m)", p.opening_x, u.x));
  if (p.opening_y > u.y)
    throw ParameterError("opening_y", fmt::format("pouring_stand: opening_y = {} m is wider than the upper box's floor "
                                                  "(upper_size.y = {} m)", p.opening_y, u.y));
  const double ox0 = p.opening_offset_x - 0.5 * p.opening_x, ox1 = p.opening_offset_x + 0.5 * p.opening_x;
  if (ox0 < -0.5 * u.x || ox1 > 0.5 * u.x)
    throw ParameterError("opening_offset_x",
                         fmt::format("pouring_stand: opening_offset_x = {} m puts the opening (x from {} to {} m) outside "
                                     "the upper box's floor (x from {} to {} m)", p.opening_offset_x, ox0, ox1, -0.5 * u.x,
                                     0.5 * u.x));
  TriangleMesh m;
  cuboid(m, {-0.5 * l.x, -0.5 * l.y, 0}, {0.5 * l.x, 0.5 * l.y, l.z}, ZMax);
  const double h = p.drop_height;
  cuboid(m, {-0.5 * u.x, -0.5 * u.y, h}, {0.5 * u.x, 0.5 * u.y, h + u.z}, ZMin | ZMax);
  grid_surface(m, {-0.5 * u.x, ox0, ox1, 0.5 * u.x}, {-0.5 * u.y, -0.5 * p.opening_y, 0.5 * p.opening_y, 0.5 * u.y}, h,
               true, [](std::size_t i, std::size_t j) { return i == 1 && j == 1; });
  return m;
}

TriangleMesh gate(const GateParams& p) {
  positive("gate", "opening_x", p.opening_x);
  positive("gate", "opening_y", p.opening_y);
  positive("gate", "drop_height", p.drop_height);
  non_negative("gate", "overlap", p.overlap);
  if (!std::isfinite(p.opening_offset_x))
    throw ParameterError("opening_offset_x", fmt::format("gate: opening_offset_x = {} m", p.opening_offset_x));
  const double hx = 0.5 * p.opening_x + p.overlap, hy = 0.5 * p.opening_y + p.overlap, c = p.opening_offset_x;
  TriangleMesh m;
  grid_surface(m, {c - hx, c + hx}, {-hy, hy}, p.drop_height, true, [](std::size_t, std::size_t) { return false; });
  return m;
}

TriangleMesh grate(const GrateParams& p) {
  const char* g = "grate";
  positive(g, "bar_width", p.bar_width);
  positive(g, "bar_height", p.bar_height);
  positive(g, "length", p.length);
  positive(g, "gap", p.gap);
  long long n = p.count;
  if (n != 0 && p.width != 0)
    throw ParameterError("width", fmt::format("grate: give count ({}) or width ({} m), not both", p.count, p.width));
  if (n == 0) {
    if (p.width == 0) throw ParameterError("count", "grate: give the number of bars (count) or the width to fill (width)");
    positive(g, "width", p.width);
    // the largest n with n w + (n - 1) g <= width; the relative slack keeps an exact fit
    n = static_cast<long long>(std::floor((p.width + p.gap) / (p.bar_width + p.gap) * (1 + 1e-12)));
    if (n < 1)
      throw ParameterError("width", fmt::format("grate: width = {} m is narrower than one bar (bar_width = {} m)", p.width,
                                                p.bar_width));
  }
  at_least(g, "count", n, 1);
  const double pitch = p.bar_width + p.gap, total = static_cast<double>(n) * p.bar_width + static_cast<double>(n - 1) * p.gap;
  TriangleMesh m;
  m.triangles.reserve(12 * static_cast<std::size_t>(n));
  for (long long k = 0; k < n; ++k) {
    const double x0 = -0.5 * total + static_cast<double>(k) * pitch;
    cuboid(m, {x0, -0.5 * p.length, -p.bar_height}, {x0 + p.bar_width, 0.5 * p.length, 0});
  }
  return m;
}

TriangleMesh slotted_plate(const SlottedPlateParams& p) {
  const char* g = "slotted_plate";
  positive(g, "size_x", p.size_x);
  positive(g, "size_y", p.size_y);
  positive(g, "slot_x", p.slot_x);
  positive(g, "slot_y", p.slot_y);
  at_least(g, "slots_x", p.slots_x, 1);
  at_least(g, "slots_y", p.slots_y, 1);
  if (static_cast<long long>(p.slots_x) * p.slots_y > kMaxCells / 4)
    throw ParameterError("slots_x", fmt::format("slotted_plate: {} x {} slots are too many", p.slots_x, p.slots_y));
  non_negative(g, "pitch_x", p.pitch_x);
  non_negative(g, "pitch_y", p.pitch_y);
  auto lines = [&](double size, double slot, int n, double pitch, const char* pitch_name, const char* slot_name) {
    if (pitch == 0) pitch = size / n;
    if (n > 1 && !(pitch > slot))
      throw ParameterError(pitch_name, fmt::format("slotted_plate: {} = {} m must exceed {} = {} m (slots apart)", pitch_name,
                                                   pitch, slot_name, slot));
    const double span = (n - 1) * pitch + slot;
    if (!(span < size))
      throw ParameterError(slot_name, fmt::format("slotted_plate: {} slots of {} = {} m at a pitch of {} m span {} m, not "
                                                  "inside the plate's {} m", n, slot_name, slot, pitch, span, size));
    std::vector<double> xs{-0.5 * size};
    for (int i = 0; i < n; ++i) {
      const double c = (i - 0.5 * (n - 1)) * pitch;
      xs.push_back(c - 0.5 * slot);
      xs.push_back(c + 0.5 * slot);
    }
    xs.push_back(0.5 * size);
    return xs;
  };
  const auto xs = lines(p.size_x, p.slot_x, p.slots_x, p.pitch_x, "pitch_x", "slot_x");
  const auto ys = lines(p.size_y, p.slot_y, p.slots_y, p.pitch_y, "pitch_y", "slot_y");
  TriangleMesh m;
  grid_surface(m, xs, ys, 0.0, false, [](std::size_t i, std::size_t j) { return i % 2 == 1 && j % 2 == 1; });
  return m;
}

TriangleMesh rotor(const RotorParams& p) {
  check_rotor(p);
  TriangleMesh m;
  const TriangleMesh disc = cylinder({p.disc_radius, p.disc_thickness, p.segments, true, true, false});
  for (int i = 0; i < p.disc_count; ++i) append(m, disc, {0, 0, (i - 0.5 * (p.disc_count - 1)) * p.disc_spacing});
  const TriangleMesh pin = cylinder({p.pin_radius, p.disc_spacing - p.disc_thickness, p.pin_segments, true, true, false});
  for (const Vec3& c : rotor_pin_positions(p)) append(m, pin, c);
  return m;
}

std::vector<Vec3> rotor_pin_positions(const RotorParams& p) {
  check_rotor(p);
  std::vector<Vec3> out;
  for (int i = 0; i + 1 < p.disc_count; ++i) {
    const double z = (i + 1 - 0.5 * p.disc_count) * p.disc_spacing; // halfway between discs i and i + 1
    for (int k = 0; k < p.pins_per_disc; ++k) {
      const double a = p.pin_phase + 2 * kPi * k / p.pins_per_disc;
      out.push_back({p.pin_circle_radius * std::cos(a), p.pin_circle_radius * std::sin(a), z});
    }
  }
  return out;
}

TriangleMesh hammer(double length, double width, double thickness, double pin_offset) {
  positive("hammer", "length", length);
  positive("hammer", "width", width);
  positive("hammer", "thickness", thickness);
  if (!(pin_offset > 0 && pin_offset < length))
    throw ParameterError("pin_offset", fmt::format("hammer: pin_offset = {} m must lie in (0, length = {} m): the pin is in "
                                                   "the blade", pin_offset, length));
  TriangleMesh m;
  cuboid(m, {-pin_offset, -0.5 * width, -0.5 * thickness}, {length - pin_offset, 0.5 * width, 0.5 * thickness});
  return m;
}

TriangleMesh single_sided_hammer(double length, double width, double thickness, double pin_offset, double keep,
                                 double neck, int face) {
  (void)hammer(length, width, thickness, pin_offset); // the same checks
  if (!(keep > 0 && keep < 1)) throw ParameterError("keep", fmt::format("single_sided_hammer: keep = {} must lie in (0, 1)", keep));
  if (!(neck > 0 && neck < length))
    throw ParameterError("neck", fmt::format("single_sided_hammer: neck = {} m must lie in (0, length = {} m)", neck, length));
  // band depth b over the outer length (length - neck): neck w + (length - neck) b = keep length w
  const double outer = length - neck;
  const double band = (keep * length - neck) * width / outer;
  if (!(band > 0 && band < width))
    throw ParameterError("keep", fmt::format("single_sided_hammer: keep = {} with neck = {} m needs a striking band of {} m, "
                                             "outside (0, width = {} m); shorten the neck or raise keep",
                                             keep, neck, band, width));
  const double x0 = -pin_offset, xk = neck - pin_offset, x1 = length - pin_offset, h = 0.5 * width;
  // counter-clockwise outline with the band on the -y face; mirrored in y for the +y face
  // (the mirror reverses the winding, so the faces are flipped back at the end)
  const double yc = -h + band; // trailing edge of the band
  const std::array<std::array<double, 2>, 6> P = {{{x0, -h}, {x1, -h}, {x1, yc}, {xk, yc}, {xk, h}, {x0, h}}};
  const double sy = face > 0 ? -1.0 : 1.0, zt = 0.5 * thickness;
  auto at = [&](int k, double z) { return Vec3{P[static_cast<std::size_t>(k)][0], sy * P[static_cast<std::size_t>(k)][1], z}; };
  TriangleMesh m;
  // top and bottom: a fan from the reflex vertex (3), which sees every other vertex
  for (int k = 4; k < 4 + 4; ++k) {
    const int a = k % 6, b = (k + 1) % 6;
    if (a == 3 || b == 3) continue;
    m.triangles.push_back({at(3, zt), at(a, zt), at(b, zt)});
    m.triangles.push_back({at(3, -zt), at(b, -zt), at(a, -zt)});
  }
  for (int k = 0; k < 6; ++k) quad(m, at(k, -zt), at((k + 1) % 6, -zt), at((k + 1) % 6, zt), at(k, zt));
  if (sy < 0) flip(m);
  return m;
}

TriangleMesh jaw_plate(const JawPlateParams& p) {
  check_jaw(p);
  const double s = p.side == JawSide::Fixed ? -1.0 : 1.0, t = std::tan(p.angle), back = p.tooth_depth / std::cos(p.angle);
  // profile across the width: valleys at even points, tips at odd ones (flat: two tips)
  const int np = p.teeth > 0 ? 2 * p.teeth + 1 : 2;
  auto point = [&](int j, double z) {
    const double y = p.width * (static_cast<double>(j) / (np - 1) - 0.5);
    const double depth = p.teeth > 0 && j % 2 == 0 ? back : 0.0;
    return Vec3{s * (0.5 * p.gap + z * t + depth), y, z};
  };
  TriangleMesh m;
  for (int j = 0; j + 1 < np; ++j) quad(m, point(j, 0), point(j + 1, 0), point(j + 1, p.height), point(j, p.height));
  if (p.side == JawSide::Moving) flip(m); // the mirror image: normals back into the chamber (-x)
  return m;
}

Vec3 jaw_pivot(const JawPlateParams& p) {
  check_jaw(p);
  const double s = p.side == JawSide::Fixed ? -1.0 : 1.0;
  return {s * (0.5 * p.gap + p.height * std::tan(p.angle)), 0, p.height};
}

} // namespace rubble
