#pragma once
/// \file
/// Wall elements: the non-particle side of a contact. A contact with a wall element is
/// detected as "closest point on the element to the sphere centre" and then goes through
/// the very same contact law as a particle pair. Element kinds:
///   Plane    : infinite, one-sided (particles live on the side the normal points to);
///   Triangle : finite, two-sided, for plates, hoppers and (next) STL meshes.
/// History is keyed by (particle id, element id). Triangles of one surface share a `group`
/// and know their neighbours across each edge and the triangles around each vertex, so
/// that a contact on an edge or a vertex is counted once, and only where it is the closest
/// feature of the whole surface (see edge_contact_valid in sim/wall_contact.hpp).
/// Elements belong to a machine `part` (0: fixed); a part's motion moves its elements.
#include <cmath>

#include "rubble/core/types.hpp"
#include "rubble/core/vec3.hpp"

namespace rubble {

enum class WallKind : unsigned char { Plane, Triangle };

/// Which part of a triangle is closest to a point.
enum class Feature : unsigned char { Face, Edge, Vertex };

inline constexpr std::uint32_t kNoElement = 0xffffffffu;

struct WallElement {
  WallKind kind = WallKind::Plane;
  MaterialId material = 0;
  WallElementId id = 0;
  SurfaceGroup group = 0; ///< surface the element belongs to (plate, mesh)
  PartIndex part = 0;     ///< machine part whose motion moves the element (0: fixed)
  /// triangle: element index of the neighbour across edge ab, bc, ca (kNoElement: a boundary
  /// or non-manifold edge); first incident-triangle slot of vertices a, b, c in the
  /// simulation's vertex table
  WallSlot nbr[3] = {kNoElement, kNoElement, kNoElement};
  VertexIndex vtx[3] = {kNoElement, kNoElement, kNoElement};
  Vec3 point;    ///< plane: a point on it; triangle: vertex a
  Vec3 normal;   ///< plane: unit normal to the particle side; triangle: unit face normal
  Vec3 b, c;     ///< triangle: vertices b and c
};

/// What a checkpoint keeps of a wall element (rubble/io/archive.hpp), field by field (the
/// struct has padding bytes, which must not reach the file); the part and the adjacency come
/// from the scenario.
template <class Archive> void serialize(Archive& ar, WallElement& e) {
  ar.template as<std::uint8_t>(e.kind);
  ar(e.material, e.id, e.group, e.point, e.normal, e.b, e.c);
}

/// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
/// `which` gives the vertex (0 a, 1 b, 2 c) or the edge (0 ab, 1 bc, 2 ca) for those features.
/// Area of the triangle (a, b, c) [m^2].
RUBBLE_HD double triangle_area(Vec3 a, Vec3 b, Vec3 c) { return 0.5 * norm(cross(b - a, c - a)); }
/// Area of a triangle wall element (0 for a plane) [m^2].
RUBBLE_HD double element_area(const WallElement& w) {
  return w.kind == WallKind::Triangle ? triangle_area(w.point, w.b, w.c) : 0.0;
}

RUBBLE_HD Vec3 closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c, Feature& f, int& which) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) {
    f = Feature::Vertex;
    which = 0;
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) {
    f = Feature::Vertex;
    which = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    f = Feature::Edge;
    which = 0;
    return a + (d1 / (d1 - d3)) * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) {
    f = Feature::Vertex;
    which = 2;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    f = Feature::Edge;
    which = 2;
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    f = Feature::Edge;
    which = 1;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  f = Feature::Face;
  which = 0;
  const double denom = 1.0 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}
RUBBLE_HD Vec3 closest_point_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c, Feature& f) {
  int which;
  return closest_point_on_triangle(p, a, b, c, f, which);
}

/// Gap from a sphere centre to the element's surface and the closest point on it.
/// Plane: signed distance (negative behind the plane). Triangle: unsigned distance.
RUBBLE_HD double wall_distance(const WallElement& w, Vec3 x, Vec3& closest, Feature& feature, int& which) {
  if (w.kind == WallKind::Plane) {
    const double d = dot(x - w.point, w.normal);
    closest = x - d * w.normal;
    feature = Feature::Face;
    which = 0;
    return d;
  }
  closest = closest_point_on_triangle(x, w.point, w.b, w.c, feature, which);
  return norm(closest - x);
}
RUBBLE_HD double wall_distance(const WallElement& w, Vec3 x, Vec3& closest, Feature& feature) {
  int which;
  return wall_distance(w, x, closest, feature, which);
}

/// Whether x lies further than `reach` from the plane of triangle w, by more than a margin
/// (1e-9 reach) far above the rounding of this distance and of wall_distance's: x is then
/// further than reach from the triangle, and its closest point need not be sought (false for
/// a plane). The force loop's contact filter and the lists' wall candidates both test it.
RUBBLE_HD bool beyond_triangle_plane(const WallElement& w, Vec3 x, double reach) {
  return w.kind == WallKind::Triangle && std::fabs(dot(x - w.point, w.normal)) > (1.0 + 1e-9) * reach;
}

/// Whether a sphere of radius r at gap `gap` (from wall_distance) touches the element: a
/// plane is one-sided (a centre further than r behind it has left), a triangle two-sided.
RUBBLE_HD bool wall_touching(const WallElement& w, double gap, double r) {
  return gap < r && (w.kind == WallKind::Triangle ? gap > 0 : gap > -r);
}

/// Whether an element is a contact candidate for a sphere of radius r with a given skin.
RUBBLE_HD bool wall_candidate(const WallElement& w, double gap, double r, double skin) {
  return gap < r + skin && (w.kind == WallKind::Triangle || gap > -r);
}

} // namespace rubble
