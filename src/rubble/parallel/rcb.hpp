#pragma once
/// \file
/// Weighted recursive coordinate bisection (RCB), computed across ranks. The domain is cut
/// by axis-aligned planes into `parts` boxes of nearly equal weight (the weight of a point
/// is its measured cost). The cuts depend only on the global multiset of (point, weight):
/// not on the rank count, on which rank holds which point, nor on their order, so every rank
/// count builds the same decomposition, bit for bit. How (rcb.cpp):
///   * weights become 64-bit fixed point (scaled by a power of two from the global largest
///     weight) and every sum is an exact 128-bit integer sum (Comm::sum_in_place);
///   * a node's axis is the longest extent of its points' bounding box (exact min / max);
///   * the cut is found by histograms of 256 bins over the axis, summed over ranks, then the
///     bin holding the weighted median is refined again (until it holds one point or cannot
///     shrink; at most 8 rounds), all nodes of one tree level in the same reductions;
///   * a node of k parts puts k/2 below the cut (target weight fraction (k/2)/k) and k - k/2
///     above, and each side keeps at least as many points as it has parts.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "rubble/core/error.hpp"
#include "rubble/core/vec3.hpp"
#include "rubble/parallel/comm.hpp"

namespace rubble {

/// An axis-aligned box, half-open: it holds x when lo <= x < hi on every axis.
struct Box {
  Vec3 lo, hi;
  [[nodiscard]] bool contains(Vec3 x) const {
    return lo.x <= x.x && x.x < hi.x && lo.y <= x.y && x.y < hi.y && lo.z <= x.z && x.z < hi.z;
  }
};

/// Component `axis` (0 x, 1 y, 2 z) of v.
inline double coord(Vec3 v, int axis) { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; }

/// One cut of the tree: a point x goes below it when x[axis] < position, above otherwise
/// (points exactly on a cut are above).
struct RcbCut {
  int axis = 0;
  double position = 0;
  int lo_parts = 1; ///< parts below the cut: half (rounded down) of the node's parts
  friend bool operator==(const RcbCut&, const RcbCut&) = default;
};

/// The point set or the part count does not allow the split: more parts than points, or a
/// region whose points all coincide. Parts are ranks, so the program reports it as "more
/// ranks than the domain can be split into" (an InputError: exit 2).
class DecompositionError : public InputError {
public:
  using InputError::InputError;
};

class Decomposition {
public:
  /// One part holding all space.
  Decomposition() = default;

  /// The RCB of all ranks' points into `parts` parts; a collective of `comm` (every rank
  /// passes the same `parts`). `local_weights` are this rank's weights, one per point, finite
  /// and >= 0, or empty for weight 1 each. Weights are rounded to integers with the largest
  /// one in [2^40, 2^41), so those below 2^-42 of it count as zero.
  /// Throws DecompositionError (on every rank alike) when the points cannot be split into
  /// `parts` parts each holding at least one point, InputError for bad points or weights.
  static Decomposition build(std::span<const Vec3> local_points,
                             std::span<const double> local_weights, int parts, Comm& comm);

  [[nodiscard]] int parts() const { return parts_; }
  /// The part that owns x: the leaf reached from the root by the cut rule.
  [[nodiscard]] int owner(Vec3 x) const;
  /// The region of `part`: the box of points owner() gives to it, ±infinity at the outside.
  [[nodiscard]] Box region(int part) const;
  /// The cuts in preorder: a node at index i with lo_parts l has its lower child at i + 1
  /// (when l > 1) and its upper child at i + l (when it has more than one part).
  [[nodiscard]] std::span<const RcbCut> cuts() const { return cuts_; }

  /// Bytes that deserialize() turns back into this decomposition (this machine's byte order).
  [[nodiscard]] std::vector<std::byte> serialize() const;
  /// Throws InputError for bytes that are not a serialized decomposition.
  static Decomposition deserialize(std::span<const std::byte> bytes);

  friend bool operator==(const Decomposition&, const Decomposition&) = default;

private:
  int parts_ = 1;
  std::vector<RcbCut> cuts_; ///< parts_ - 1 cuts, preorder
};

} // namespace rubble
