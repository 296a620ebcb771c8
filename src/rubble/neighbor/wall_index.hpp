#pragma once
/// \file
/// Spatial search for wall elements. Planes (few) are tested one by one. Triangles go into
/// one grid per machine part, built once in the part's rest frame: a part that rotates or
/// swings carries its grid along, so the grid is never rebuilt as the machine moves. A query
/// maps the sphere centre into each part's rest frame (x_rest = R^T (x - d)) and visits the
/// cells the sphere overlaps. Cells are stored sorted by key, so memory follows the number of
/// occupied cells, not the part's bounding box; a part with few cells in its box also gets a
/// dense table of them (PartGrid::dense), which a query reads a row at a time.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "rubble/core/types.hpp"
#include "rubble/geometry/motion.hpp"
#include "rubble/geometry/wall.hpp"

namespace rubble {

class WallIndex {
public:
  /// Indexes `rest` (elements at their rest pose; `part` of each in [0, nparts)) with cells
  /// of edge `cell`. A triangle is put in every cell whose centre lies within half a cell
  /// diagonal of it.
  void build(std::span<const WallElement> rest, std::size_t nparts, double cell);
  /// Current pose of a part (part 0 is the fixed world and keeps the identity). Ignored for a
  /// part the index does not know yet (before the first build, or for a part added since):
  /// build() is followed by set_pose() of every part.
  void set_pose(std::size_t part, const RigidState& s) {
    if (part >= pose_.size()) return;
    pose_[part] = s;
    world_centre_[part] = s.rot * grids_[part].centre + s.d;
  }
  [[nodiscard]] double cell() const { return cell_; }
  /// Rest-frame bounding sphere of a part's triangles (centre of their box, half its
  /// diagonal); radius 0 for a part without triangles.
  [[nodiscard]] Vec3 centre(std::size_t part) const { return grids_[part].centre; }
  [[nodiscard]] double radius(std::size_t part) const { return std::max(grids_[part].radius, 0.0); }
  [[nodiscard]] bool empty() const { return n_elems_ == 0; }
  /// Whether a part's cells are also in a dense table (PartGrid::dense), which queries read.
  [[nodiscard]] bool dense(std::size_t part) const { return !grids_[part].dense.empty(); }
  [[nodiscard]] std::size_t num_elements() const { return n_elems_; }

  /// Appends to `out` every element that may lie within `reach` of x (planes: all of them).
  /// The caller tests the candidates with wall_distance(). The list may hold an element
  /// twice; it is sorted and made unique before returning. `parts` (when given, one flag per
  /// part): only the elements of the parts flagged.
  void candidates(Vec3 x, double reach, std::vector<Index>& out, const std::vector<char>* parts = nullptr) const;

private:
  struct PartGrid {
    Vec3 centre;       ///< rest-frame bounding sphere of the part's triangles
    double radius = -1;
    Vec3 lo;           ///< grid origin (rest frame)
    std::vector<std::uint64_t> keys; ///< occupied cells, sorted
    std::vector<Index> start;        ///< items of keys[k]: items[start[k] .. start[k+1])
    std::vector<Index> items;        ///< in key order, i.e. by (k, j, i): a row of cells is contiguous
    /// A part whose box holds few enough cells (kDenseCells) also gets a dense table: the first
    /// item of every cell i + nx (j + ny k), so that a query reads a row of cells with two
    /// loads instead of a binary search a cell (the drum of bench/: 20 % of a list build).
    std::int64_t nx = 0, ny = 0, nz = 0;
    std::vector<Index> dense; ///< nx ny nz + 1 offsets into items; empty: keys only
  };
  /// The most cells a dense table may have (4 bytes each), and the most per indexed item.
  static constexpr std::int64_t kDenseCells = std::int64_t{1} << 22, kDensePerItem = 64;
  double cell_ = 0;
  std::size_t n_elems_ = 0;
  std::vector<Index> planes_;
  std::vector<PartIndex> plane_part_; ///< the part of each of planes_
  std::vector<PartGrid> grids_;
  std::vector<RigidState> pose_;
  std::vector<Vec3> world_centre_; ///< each part's bounding-sphere centre at its pose (a query's first cull)
};

} // namespace rubble
