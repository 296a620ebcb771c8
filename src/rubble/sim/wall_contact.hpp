#pragma once
/// \file
/// Which particle-triangle contacts count. A sphere near an edge or a vertex of a mesh is
/// closest to that feature on every triangle that shares it, or it is closer to the face of
/// a neighbour. Rule (each feature is counted once, and only where it is the closest point
/// of the whole surface):
///   - a face contact always counts;
///   - an edge contact counts if the edge is a boundary, or if the neighbour across it is
///     also closest at the same point and not at its face, and then only for the triangle of
///     lower index (one contact at a convex edge; none at a flat or concave edge, where the
///     neighbour's face contact takes over);
///   - a vertex contact counts if every triangle around the vertex is closest at that point,
///     none at its face, and then only for the triangle of lowest index.
/// So a sphere rolling over the shared edge of two coplanar triangles feels one contact and
/// no bump; across a convex edge the force follows the distance to the edge, continuously.
#include "rubble/core/types.hpp"
#include "rubble/geometry/motion.hpp"
#include "rubble/geometry/wall.hpp"

namespace rubble {

/// Element `rest` at a part's pose: its points and normal moved into w (the other fields are
/// the rest element's already). Simulation::place_walls and WallPoses below both place with it,
/// so an element placed either way has the same bits.
RUBBLE_HD void place_element(const WallElement& rest, const RigidState& pose, WallElement& w) {
  w.point = pose.rot * rest.point + pose.d;
  w.b = pose.rot * rest.b + pose.d;
  w.c = pose.rot * rest.c + pose.d;
  w.normal = pose.rot * rest.normal;
}

/// A step that searches no list places only the moving elements that the wall lists hold
/// (Simulation::place_walls). The feature rule below also reads the neighbours of a listed
/// element, across an edge and around a vertex, which may then stand at an older pose: with
/// `rest` set, an element of a moving part is placed here from its rest pose when the rule
/// reads it. That happens only at an edge or vertex contact; placing every neighbour at every
/// step (about five a listed element on a rotor's meshes) had been a tenth of a crusher run.
/// Without `rest`, `wall` is read as it is (every element placed).
struct WallPoses {
  const WallElement* rest = nullptr;
  const RigidState* pose = nullptr;      ///< each part's
  const unsigned char* moving = nullptr; ///< each part's: whether it moves
  /// Element o as the rule must see it.
  RUBBLE_HD WallElement at(const WallElement* wall, Index o) const {
    WallElement w = wall[o];
    if (rest && moving[rest[o].part]) place_element(rest[o], pose[rest[o].part], w);
    return w;
  }
};

/// Two touching contacts of one surface whose closest points lie within this distance (times
/// the sphere radius) are one contact, and only the first counts. It must exceed the
/// tolerance of the feature rule (1e-8 r, `tol2` below) by a margin: within ~1.4 x that
/// tolerance of a vertex, an edge contact can pass the rule (its neighbour across the edge is
/// closest within tolerance) while a third triangle around the vertex holds the face contact
/// ~1e-8 r away, which a dedup at the same tolerance misses -- a doubled force. Distinct
/// contacts of one surface 1e-6 r apart have normals within 1e-6 rad: merging them is harmless.
inline constexpr double kSameContactTol = 1e-6;

/// Whether the closest point on `other` to x is (within sqrt(tol2)) cp, not on its face.
RUBBLE_HD bool closest_at(const WallElement& other, Vec3 x, Vec3 cp, double tol2) {
  Feature f;
  const Vec3 q = closest_point_on_triangle(x, other.point, other.b, other.c, f);
  return f != Feature::Face && norm2(q - cp) <= tol2;
}

/// The rule above for a touching edge or vertex contact of triangle e (closest point cp).
/// `vb`/`vi` are the vertex table (CSR of triangles around each welded vertex).
RUBBLE_HD bool feature_counts(const WallElement* wall, Index e, Feature feat, int which, Vec3 x, Vec3 cp, double tol2,
                              const Index* vb, const Index* vi, const WallPoses& poses = {}) {
  const WallElement& w = wall[e];
  if (feat == Feature::Face) return true;
  if (feat == Feature::Edge) {
    const std::uint32_t o = w.nbr[which];
    if (o == kNoElement) return true;
    return closest_at(poses.at(wall, o), x, cp, tol2) && e < o;
  }
  const std::uint32_t v = w.vtx[which];
  if (v == kNoElement) return true;
  for (Index s = vb[v]; s < vb[v + 1]; ++s) {
    const Index o = vi[s];
    if (o == e) continue;
    if (!closest_at(poses.at(wall, o), x, cp, tol2) || o < e) return false;
  }
  return true;
}

/// The contacts of one particle with the walls in its list, decided one after another as the
/// force loop and the diagnostics both need them: touching, the feature rule above, and one
/// contact per point of a surface (kSameContactTol). Keeps the points already counted.
class WallContactFilter {
public:
  RUBBLE_HD explicit WallContactFilter(double radius)
      : r_(radius), tol2_(1e-16 * radius * radius), same2_(kSameContactTol * kSameContactTol * radius * radius) {}

  /// Whether the contact of the sphere at x with element e counts; sets its closest point and
  /// gap. `vb`/`vi` are the vertex table; `poses`: where the neighbours stand (WallPoses).
  RUBBLE_HD bool counts(const WallElement* wall, Index e, Vec3 x, Vec3& cp, double& gap, const Index* vb,
                        const Index* vi, const WallPoses& poses = {}) {
    const WallElement& we = wall[e];
    // a triangle whose plane lies beyond r is no contact, without the closest point (whose
    // branches a curved mesh's neighbouring facets mispredict): half of the drum's wall
    // entries end here
    if (beyond_triangle_plane(we, x, r_)) {
      gap = r_; // (the gap exceeds r: not a contact)
      cp = x;
      return false;
    }
    Feature feat;
    int which;
    gap = wall_distance(we, x, cp, feat, which);
    bool on = wall_touching(we, gap, r_);
    if (on && we.kind == WallKind::Triangle) {
      if (feat != Feature::Face) on = feature_counts(wall, e, feat, which, x, cp, tol2_, vb, vi, poses);
      for (int q = 0; q < nseen_ && on; ++q)
        if (seen_group_[q] == we.group && norm2(seen_point_[q] - cp) <= same2_) on = false;
      if (on && nseen_ < kSeen) {
        seen_point_[nseen_] = cp;
        seen_group_[nseen_++] = we.group;
      }
    }
    return on;
  }

private:
  static constexpr int kSeen = 8;
  double r_, tol2_, same2_;
  // the points counted so far, [0, nseen_) (uninitialized beyond: the filter is built for
  // every particle with wall entries)
  Uninit<Vec3, kSeen> seen_point_;
  std::uint32_t seen_group_[kSeen];
  int nseen_ = 0;
};

/// The unit normal of a counted wall contact, from the centre x toward the surface: a plane's
/// inward normal reversed (so a centre behind the plane still gets it), else toward the
/// closest point cp at distance gap.
RUBBLE_HD Vec3 wall_contact_normal(const WallElement& we, Vec3 x, Vec3 cp, double gap) {
  return we.kind == WallKind::Plane ? -we.normal : (1.0 / gap) * (cp - x);
}

} // namespace rubble
