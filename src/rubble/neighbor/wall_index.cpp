#include "rubble/neighbor/wall_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace rubble {

namespace {

constexpr std::int64_t kMaxCell = (1 << 21) - 1;

std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
  return static_cast<std::uint64_t>(i) | static_cast<std::uint64_t>(j) << 21 | static_cast<std::uint64_t>(k) << 42;
}
void unpack(std::uint64_t key, std::int64_t& i, std::int64_t& j, std::int64_t& k) {
  constexpr auto mask = static_cast<std::uint64_t>(kMaxCell);
  i = static_cast<std::int64_t>(key & mask);
  j = static_cast<std::int64_t>((key >> 21) & mask);
  k = static_cast<std::int64_t>(key >> 42);
}

} // namespace

void WallIndex::build(std::span<const WallElement> rest, std::size_t nparts, double cell) {
  if (!(cell > 0) || !std::isfinite(cell)) throw std::invalid_argument("WallIndex: cell must be > 0");
  cell_ = cell;
  n_elems_ = rest.size();
  planes_.clear();
  plane_part_.clear();
  grids_.assign(nparts, PartGrid{});
  pose_.assign(nparts, RigidState{});
  world_centre_.assign(nparts, Vec3{});
  // bounding boxes and spheres per part
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Vec3> lo(nparts, Vec3{inf, inf, inf}), hi(nparts, Vec3{-inf, -inf, -inf});
  for (std::size_t e = 0; e < rest.size(); ++e) {
    const WallElement& w = rest[e];
    if (w.kind == WallKind::Plane) {
      planes_.push_back(static_cast<Index>(e));
      plane_part_.push_back(w.part);
      continue;
    }
    if (w.part >= nparts) throw std::invalid_argument("WallIndex: element part out of range");
    for (Vec3 p : {w.point, w.b, w.c}) {
      Vec3& l = lo[w.part];
      Vec3& h = hi[w.part];
      l = {std::min(l.x, p.x), std::min(l.y, p.y), std::min(l.z, p.z)};
      h = {std::max(h.x, p.x), std::max(h.y, p.y), std::max(h.z, p.z)};
    }
  }
  std::vector<std::vector<std::pair<std::uint64_t, Index>>> entries(nparts);
  for (std::size_t p = 0; p < nparts; ++p) {
    if (!(lo[p].x <= hi[p].x)) continue;
    PartGrid& g = grids_[p];
    g.centre = 0.5 * (lo[p] + hi[p]);
    world_centre_[p] = g.centre; // at the identity pose, as pose_ until set_pose()
    g.radius = 0.5 * norm(hi[p] - lo[p]);
    g.lo = lo[p] - Vec3{cell, cell, cell};
    const Vec3 ext = hi[p] - g.lo;
    if (ext.x / cell > kMaxCell - 2 || ext.y / cell > kMaxCell - 2 || ext.z / cell > kMaxCell - 2)
      throw std::runtime_error(fmt::format("wall grid: a part of {:.3g} m spans more than 2^21 cells of {:.3g} m",
                                           norm(ext), cell));
  }
  const double half_diag = 0.5 * std::sqrt(3.0) * cell;
  for (std::size_t e = 0; e < rest.size(); ++e) {
    const WallElement& w = rest[e];
    if (w.kind == WallKind::Plane) continue;
    PartGrid& g = grids_[w.part];
    const Vec3 a{std::min({w.point.x, w.b.x, w.c.x}), std::min({w.point.y, w.b.y, w.c.y}),
                 std::min({w.point.z, w.b.z, w.c.z})};
    const Vec3 b{std::max({w.point.x, w.b.x, w.c.x}), std::max({w.point.y, w.b.y, w.c.y}),
                 std::max({w.point.z, w.b.z, w.c.z})};
    auto c0 = [&](double v, double o) { return static_cast<std::int64_t>(std::floor((v - o) / cell)); };
    for (std::int64_t k = c0(a.z, g.lo.z); k <= c0(b.z, g.lo.z); ++k)
      for (std::int64_t j = c0(a.y, g.lo.y); j <= c0(b.y, g.lo.y); ++j)
        for (std::int64_t i = c0(a.x, g.lo.x); i <= c0(b.x, g.lo.x); ++i) {
          const Vec3 centre = g.lo + Vec3{(i + 0.5) * cell, (j + 0.5) * cell, (k + 0.5) * cell};
          Feature f;
          const Vec3 q = closest_point_on_triangle(centre, w.point, w.b, w.c, f);
          if (norm(q - centre) <= half_diag * (1 + 1e-12)) entries[w.part].push_back({pack(i, j, k), static_cast<Index>(e)});
        }
  }
  for (std::size_t p = 0; p < nparts; ++p) {
    auto& en = entries[p];
    std::sort(en.begin(), en.end());
    PartGrid& g = grids_[p];
    g.items.resize(en.size());
    for (std::size_t q = 0; q < en.size(); ++q) {
      if (q == 0 || en[q].first != en[q - 1].first) {
        g.keys.push_back(en[q].first);
        g.start.push_back(static_cast<Index>(q));
      }
      g.items[q] = en[q].second;
    }
    g.start.push_back(static_cast<Index>(en.size()));
    // the dense table, where the box is small enough
    if (g.keys.empty()) continue;
    g.nx = static_cast<std::int64_t>(std::floor((hi[p].x - g.lo.x) / cell)) + 2;
    g.ny = static_cast<std::int64_t>(std::floor((hi[p].y - g.lo.y) / cell)) + 2;
    g.nz = static_cast<std::int64_t>(std::floor((hi[p].z - g.lo.z) / cell)) + 2;
    const std::int64_t cells = g.nx * g.ny * g.nz;
    if (cells > kDenseCells || cells > kDensePerItem * static_cast<std::int64_t>(en.size())) {
      g.nx = g.ny = g.nz = 0;
      continue;
    }
    g.dense.assign(static_cast<std::size_t>(cells) + 1, 0);
    for (std::size_t q = 0; q + 1 < g.start.size(); ++q) {
      std::int64_t i, j, k;
      unpack(g.keys[q], i, j, k);
      g.dense[static_cast<std::size_t>(i + g.nx * (j + g.ny * k)) + 1] = g.start[q + 1] - g.start[q];
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(cells); ++c) g.dense[c + 1] += g.dense[c];
  }
}

void WallIndex::candidates(Vec3 x, double reach, std::vector<Index>& out, const std::vector<char>* parts) const {
  const std::size_t first = out.size();
  auto wanted = [&](std::size_t p) { return !parts || (p < parts->size() && (*parts)[p]); };
  for (std::size_t k = 0; k < planes_.size(); ++k)
    if (wanted(plane_part_[k])) out.push_back(planes_[k]);
  for (std::size_t p = 0; p < grids_.size(); ++p) {
    const PartGrid& g = grids_[p];
    if (g.radius < 0 || !wanted(p)) continue;
    const RigidState& s = pose_[p];
    // far parts go before the point is mapped into their rest frame: the same sphere test in
    // the world frame, with a margin far above its round-off, so that it drops only parts the
    // test below drops too (the candidates do not change)
    const double far = (g.radius + reach) * (1 + 1e-9) + 1e-12;
    if (p != 0 && norm2(x - world_centre_[p]) > far * far) continue;
    const Vec3 xr = p == 0 ? x : transpose(s.rot) * (x - s.d);
    if (norm2(xr - g.centre) > (g.radius + reach) * (g.radius + reach)) continue;
    auto c0 = [&](double v, double o) {
      return std::clamp(static_cast<std::int64_t>(std::floor((v - o) / cell_)), std::int64_t{0}, kMaxCell);
    };
    const std::int64_t i0 = c0(xr.x - reach, g.lo.x), i1 = c0(xr.x + reach, g.lo.x);
    const std::int64_t j0 = c0(xr.y - reach, g.lo.y), j1 = c0(xr.y + reach, g.lo.y);
    const std::int64_t k0 = c0(xr.z - reach, g.lo.z), k1 = c0(xr.z + reach, g.lo.z);
    if (!g.dense.empty()) {
      // a row of cells i0..i1 is one run of items
      const std::int64_t ia = std::min(i0, g.nx - 1), ib = std::min(i1, g.nx - 1);
      for (std::int64_t k = k0; k <= std::min(k1, g.nz - 1); ++k)
        for (std::int64_t j = j0; j <= std::min(j1, g.ny - 1); ++j) {
          const std::int64_t row = g.nx * (j + g.ny * k);
          const Index a = g.dense[static_cast<std::size_t>(row + ia)], b = g.dense[static_cast<std::size_t>(row + ib + 1)];
          out.insert(out.end(), g.items.begin() + a, g.items.begin() + b);
        }
      continue;
    }
    for (std::int64_t k = k0; k <= k1; ++k)
      for (std::int64_t j = j0; j <= j1; ++j)
        for (std::int64_t i = i0; i <= i1; ++i) {
          const std::uint64_t key = pack(i, j, k);
          const auto it = std::lower_bound(g.keys.begin(), g.keys.end(), key);
          if (it == g.keys.end() || *it != key) continue;
          const std::size_t q = static_cast<std::size_t>(it - g.keys.begin());
          out.insert(out.end(), g.items.begin() + g.start[q], g.items.begin() + g.start[q + 1]);
        }
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
  out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end()), out.end());
}

} // namespace rubble
