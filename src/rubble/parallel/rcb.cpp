#include "rubble/parallel/rcb.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>

namespace rubble {

namespace {

constexpr int kBins = 256;     ///< bins of one histogram round
constexpr int kMaxRounds = 8;  ///< 256^8 = 2^64: a double range cannot shrink further
constexpr int kWeightBits = 40; ///< the largest weight becomes an integer in [2^40, 2^41)
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kMagic = 0x31424352; // "RCB1"

/// An internal node of the tree being built (more than one part), global totals.
struct Node {
  int slot = 0;  ///< index of its cut in preorder
  int first = 0; ///< its first part
  int count = 0; ///< its parts, > 1
  int128 n = 0;  ///< its points
  int128 w = 0;  ///< their fixed-point weight
  int axis = 0;  ///< the cut axis: the longest extent of its points' bounding box
  double lo = 0, hi = 0; ///< that bounding box on the axis
};

/// What a search looks for, on G(c) = the weight (or count) of the node's points with
/// x[axis] < c:
///   weight:    the cut whose G is nearest to the target share of the node's weight;
///   min_below: the smallest cut with at least `num + 1` points below;
///   max_below: the largest cut with at most `num` points below.
enum class Goal { weight, min_below, max_below };

/// The search for one node's cut. Each round splits [L, R) into kBins bins with edges that
/// every rank computes alike, and keeps the bin where G passes the target T = num / den:
/// G(L) <= T < G(R) (exact integers: G * den against num).
struct Search {
  int node = 0;
  Goal goal = Goal::weight;
  int128 num = 0, den = 1;
  double L = 0, R = 0;
  int128 lo_n = 0, lo_w = 0; ///< points and weight below L
  int128 hi_n = 0, hi_w = 0; ///< below R
  int rounds = 0;
  bool done = false;
  double cut = 0;             ///< the result, once done
  int128 cut_n = 0, cut_w = 0; ///< points and weight below it
  [[nodiscard]] int128 g(int128 n, int128 w) const { return goal == Goal::weight ? w : n; }
};

/// Edges e[0..kBins] of [L, R): e[0] = L, e[kBins] = R, non-decreasing (rounding is monotone,
/// and the clamp keeps a rounded-up edge from passing R).
void make_edges(double L, double R, double* e) {
  const double w = (R - L) / kBins;
  e[0] = L;
  for (int j = 1; j < kBins; ++j) e[j] = std::min(L + w * static_cast<double>(j), R);
  e[kBins] = R;
}

/// The bin b of x in [e[0], e[kBins]): e[b] <= x < e[b + 1], exactly (the estimate from the
/// bin width is corrected against the edges, so the bins agree with the cut rule x < edge).
int bin_of(double x, const double* e) {
  const double w = (e[kBins] - e[0]) / kBins;
  const double t = (x - e[0]) / w;
  int b = 0;
  if (t >= kBins - 1) b = kBins - 1;
  else if (t > 0) b = static_cast<int>(t); // NaN (w = 0) stays 0
  while (b > 0 && x < e[b]) --b;
  while (b < kBins - 1 && x >= e[b + 1]) ++b;
  return b;
}

/// Buffers reused by every round.
struct Work {
  std::vector<int> active;         ///< searches not done
  std::vector<int> search_of_node; ///< node -> index in `active`, or -1
  std::vector<double> edges;       ///< (kBins + 1) per active search
  std::vector<int128> hist;        ///< (count, weight) per bin per active search
};

/// Runs rounds until every search is done. One reduction per round for all searches (all
/// nodes of a tree level). Every decision reads only reduced (global) values, so every rank
/// takes the same path.
void refine(std::vector<Search>& searches, const std::vector<Node>& nodes,
            std::span<const Vec3> points, const std::vector<std::int64_t>& wfix,
            const std::vector<int>& node_of, Comm& comm, Work& work) {
  constexpr std::size_t E = kBins + 1;
  for (;;) {
    work.active.clear();
    for (std::size_t s = 0; s < searches.size(); ++s)
      if (!searches[s].done) work.active.push_back(static_cast<int>(s));
    if (work.active.empty()) return;
    const std::size_t na = work.active.size();
    work.search_of_node.assign(nodes.size(), -1);
    work.edges.resize(na * E);
    work.hist.assign(na * kBins * 2, 0);
    for (std::size_t a = 0; a < na; ++a) {
      const Search& s = searches[static_cast<std::size_t>(work.active[a])];
      work.search_of_node[static_cast<std::size_t>(s.node)] = static_cast<int>(a);
      make_edges(s.L, s.R, &work.edges[a * E]);
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const int k = node_of[i];
      if (k < 0) continue;
      const int a = work.search_of_node[static_cast<std::size_t>(k)];
      if (a < 0) continue;
      const auto ua = static_cast<std::size_t>(a);
      const Search& s = searches[static_cast<std::size_t>(work.active[ua])];
      const double x = coord(points[i], nodes[static_cast<std::size_t>(k)].axis);
      if (!(x >= s.L && x < s.R)) continue;
      const auto b = static_cast<std::size_t>(bin_of(x, &work.edges[ua * E]));
      int128* h = &work.hist[2 * (ua * kBins + b)];
      h[0] += 1;
      h[1] += wfix[i];
    }
    comm.sum_in_place(work.hist);

    for (std::size_t a = 0; a < na; ++a) {
      Search& s = searches[static_cast<std::size_t>(work.active[a])];
      const double* e = &work.edges[a * E];
      const int128* h = &work.hist[2 * a * kBins];
      ++s.rounds;
      s.hi_n = s.lo_n;
      s.hi_w = s.lo_w;
      for (int j = 0; j < kBins; ++j) {
        s.hi_n += h[2 * j];
        s.hi_w += h[2 * j + 1];
      }
      if (s.g(s.hi_n, s.hi_w) * s.den <= s.num) {
        // only in the first round (R is the bounding box's top, whose points are not in
        // [L, R)): the target is at or above G(R), so the cut is R
        s.L = s.R;
        s.lo_n = s.hi_n;
        s.lo_w = s.hi_w;
        s.done = true;
        continue;
      }
      int128 n = s.lo_n, w = s.lo_w;
      int j = 0;
      for (;; ++j) { // ends: G(R) > T
        if (s.g(n + h[2 * j], w + h[2 * j + 1]) * s.den > s.num) break;
        n += h[2 * j];
        w += h[2 * j + 1];
      }
      const bool shrinks = e[j] != s.L || e[j + 1] != s.R;
      s.L = e[j];
      s.R = e[j + 1];
      s.lo_n = n;
      s.lo_w = w;
      s.hi_n = n + h[2 * j];
      s.hi_w = w + h[2 * j + 1];
      // a bin with one point gives the same G at both ends however fine it gets
      s.done = h[2 * j] <= 1 || !shrinks || s.rounds >= kMaxRounds;
    }
  }
}

/// The cut of a finished search: L or R of its last bin.
void finish(Search& s) {
  bool at_lo = false;
  switch (s.goal) {
  case Goal::weight: // the nearer end; a tie goes below
    at_lo = s.num - s.lo_w * s.den <= s.hi_w * s.den - s.num;
    break;
  case Goal::min_below: at_lo = false; break; // R: at least num + 1 points below
  case Goal::max_below: at_lo = true; break;  // L: at most num points below
  }
  if (s.L == s.R) at_lo = true;
  s.cut = at_lo ? s.L : s.R;
  s.cut_n = at_lo ? s.lo_n : s.hi_n;
  s.cut_w = at_lo ? s.lo_w : s.hi_w;
}

long long as_ll(int128 v) { return static_cast<long long>(v); }

std::string too_many(int parts) {
  return fmt::format("more ranks than the domain can be split into: {} parts asked", parts);
}

} // namespace

Decomposition Decomposition::build(std::span<const Vec3> local_points,
                                   std::span<const double> local_weights, int parts,
                                   Comm& comm) {
  // ---- arguments, checked together so that every rank throws alike ----
  const std::size_t np = local_points.size();
  const bool bad_size = !local_weights.empty() && local_weights.size() != np;
  bool bad_point = false, bad_weight = false;
  double wmax_local = 0;
  for (std::size_t i = 0; i < np; ++i) {
    const Vec3 p = local_points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) bad_point = true;
    if (bad_size) continue;
    const double w = local_weights.empty() ? 1.0 : local_weights[i];
    if (!std::isfinite(w) || w < 0) bad_weight = true;
    else wmax_local = std::max(wmax_local, w);
  }
  if (comm.any(bad_size))
    throw InputError("RCB: a rank passed a different number of weights than points");
  if (comm.any(bad_point)) throw InputError("RCB: a point with a coordinate that is not finite");
  if (comm.any(bad_weight)) throw InputError("RCB: a weight that is negative or not finite");
  const double pmin = comm.min(static_cast<double>(parts));
  if (pmin != comm.max(static_cast<double>(parts)))
    throw InputError("RCB: the ranks asked for different part counts");
  if (parts < 1) throw InputError(fmt::format("RCB: {} parts asked (at least 1)", parts));

  Decomposition d;
  d.parts_ = parts;
  d.cuts_.resize(static_cast<std::size_t>(parts - 1));
  if (parts == 1) return d;

  // ---- weights to fixed point: a pure function of the weight and the global largest one
  // (a power-of-two scale, exact), so that every sum below is exact and order-free. With the
  // largest weight below 2^41, G * den stays below 2^127 for up to 2^50 points. ----
  const double wmax = comm.max(wmax_local);
  const int scale = wmax > 0 ? kWeightBits - std::ilogb(wmax) : 0;
  std::vector<std::int64_t> wfix(np);
  int128 wsum = 0;
  for (std::size_t i = 0; i < np; ++i) {
    wfix[i] = std::llround(std::ldexp(local_weights.empty() ? 1.0 : local_weights[i], scale));
    wsum += wfix[i];
  }
  std::array<int128, 2> total{static_cast<int128>(np), wsum};
  comm.sum_in_place(total);
  if (total[0] < parts)
    throw DecompositionError(fmt::format("{} for {} points", too_many(parts), as_ll(total[0])));
  if (total[1] == 0) throw InputError("RCB: every weight is zero");

  // ---- level by level: every internal node of a level in the same reductions ----
  std::vector<int> node_of(np, 0); // index in `level` of each local point's node; -1: a leaf
  std::vector<Node> level{Node{0, 0, parts, total[0], total[1]}};
  std::vector<Node> next;
  std::vector<double> box;
  std::vector<Search> searches, fixes;
  std::vector<int> child_lo, child_hi;
  Work work;
  while (!level.empty()) {
    const std::size_t nk = level.size();
    // bounding boxes as min of x and min of -x, in one reduction (min and max are exact;
    // x + 0.0 turns -0 into +0, so that no result depends on which zero comes first)
    box.assign(6 * nk, kInf);
    for (std::size_t i = 0; i < np; ++i) {
      if (node_of[i] < 0) continue;
      double* b = &box[6 * static_cast<std::size_t>(node_of[i])];
      for (int a = 0; a < 3; ++a) {
        const double x = coord(local_points[i], a) + 0.0;
        b[a] = std::min(b[a], x);
        b[3 + a] = std::min(b[3 + a], -x);
      }
    }
    comm.min_in_place(box);
    for (std::size_t k = 0; k < nk; ++k) {
      Node& nd = level[k];
      const double* b = &box[6 * k];
      double longest = 0;
      for (int a = 0; a < 3; ++a) {
        const double ext = -b[3 + a] - b[a];
        if (ext > longest) { // a tie keeps the lower axis
          longest = ext;
          nd.axis = a;
        }
      }
      if (!(longest > 0))
        throw DecompositionError(fmt::format("{}: the {} points of a region for {} parts all "
                                             "lie at one position",
                                             too_many(parts), as_ll(nd.n), nd.count));
      nd.lo = b[nd.axis] + 0.0;
      nd.hi = -b[3 + nd.axis] + 0.0;
    }

    // the cut nearest to the weight share lo_parts / count below it ...
    searches.clear();
    for (std::size_t k = 0; k < nk; ++k) {
      const Node& nd = level[k];
      Search s;
      s.node = static_cast<int>(k);
      s.goal = Goal::weight;
      s.num = nd.w * (nd.count / 2);
      s.den = nd.count;
      s.L = nd.lo;
      s.R = nd.hi;
      searches.push_back(s);
    }
    refine(searches, level, local_points, wfix, node_of, comm, work);
    for (Search& s : searches) finish(s);

    // ... moved, where a side would have fewer points than parts, to the nearest cut that
    // leaves enough (few points, or heavy ones)
    fixes.clear();
    for (std::size_t k = 0; k < nk; ++k) {
      const Node& nd = level[k];
      const int lo_parts = nd.count / 2, hi_parts = nd.count - lo_parts;
      Search s;
      s.node = static_cast<int>(k);
      s.L = nd.lo;
      s.R = nd.hi;
      if (searches[k].cut_n < lo_parts) {
        s.goal = Goal::min_below;
        s.num = lo_parts - 1;
      } else if (nd.n - searches[k].cut_n < hi_parts) {
        s.goal = Goal::max_below;
        s.num = nd.n - hi_parts;
      } else {
        continue;
      }
      fixes.push_back(s);
    }
    if (!fixes.empty()) { // the same on every rank: it reads reduced values only
      refine(fixes, level, local_points, wfix, node_of, comm, work);
      for (Search& s : fixes) {
        finish(s);
        searches[static_cast<std::size_t>(s.node)] = s;
      }
    }

    // the cuts, the next level and where each local point goes
    next.clear();
    child_lo.assign(nk, -1);
    child_hi.assign(nk, -1);
    for (std::size_t k = 0; k < nk; ++k) {
      const Node& nd = level[k];
      const Search& s = searches[k];
      const int lo_parts = nd.count / 2, hi_parts = nd.count - lo_parts;
      if (s.cut_n < lo_parts || nd.n - s.cut_n < hi_parts)
        throw DecompositionError(fmt::format(
            "{}: the {} points of a region for {} parts cannot be cut into {} and {} parts "
            "of at least one point each (points at the same position)",
            too_many(parts), as_ll(nd.n), nd.count, lo_parts, hi_parts));
      d.cuts_[static_cast<std::size_t>(nd.slot)] = RcbCut{nd.axis, s.cut, lo_parts};
      if (lo_parts > 1) {
        child_lo[k] = static_cast<int>(next.size());
        next.push_back(Node{nd.slot + 1, nd.first, lo_parts, s.cut_n, s.cut_w});
      }
      if (hi_parts > 1) {
        child_hi[k] = static_cast<int>(next.size());
        next.push_back(Node{nd.slot + lo_parts, nd.first + lo_parts, hi_parts, nd.n - s.cut_n,
                            nd.w - s.cut_w});
      }
    }
    for (std::size_t i = 0; i < np; ++i) {
      const int k = node_of[i];
      if (k < 0) continue;
      const auto uk = static_cast<std::size_t>(k);
      const RcbCut& c = d.cuts_[static_cast<std::size_t>(level[uk].slot)];
      node_of[i] = coord(local_points[i], c.axis) < c.position ? child_lo[uk] : child_hi[uk];
    }
    level.swap(next);
  }
  return d;
}

int Decomposition::owner(Vec3 x) const {
  std::size_t slot = 0;
  int first = 0, count = parts_;
  while (count > 1) {
    const RcbCut& c = cuts_[slot];
    if (coord(x, c.axis) < c.position) {
      slot += 1;
      count = c.lo_parts;
    } else {
      slot += static_cast<std::size_t>(c.lo_parts);
      first += c.lo_parts;
      count -= c.lo_parts;
    }
  }
  return first;
}

Box Decomposition::region(int part) const {
  if (part < 0 || part >= parts_)
    throw InputError(fmt::format("Decomposition::region: part {} of {}", part, parts_));
  double lo[3] = {-kInf, -kInf, -kInf}, hi[3] = {kInf, kInf, kInf};
  std::size_t slot = 0;
  int first = 0, count = parts_;
  // the intersection of the half-spaces on the way to the leaf: exactly the x that owner()
  // sends there
  while (count > 1) {
    const RcbCut& c = cuts_[slot];
    if (part < first + c.lo_parts) {
      hi[c.axis] = std::min(hi[c.axis], c.position);
      slot += 1;
      count = c.lo_parts;
    } else {
      lo[c.axis] = std::max(lo[c.axis], c.position);
      slot += static_cast<std::size_t>(c.lo_parts);
      first += c.lo_parts;
      count -= c.lo_parts;
    }
  }
  return Box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
}

std::vector<std::byte> Decomposition::serialize() const {
  std::vector<std::byte> out;
  out.reserve(12 + cuts_.size() * 16);
  append_pod(out, kMagic);
  append_pod(out, static_cast<std::int32_t>(parts_));
  append_pod(out, static_cast<std::uint32_t>(cuts_.size()));
  for (const RcbCut& c : cuts_) {
    append_pod(out, static_cast<std::int32_t>(c.axis));
    append_pod(out, static_cast<std::int32_t>(c.lo_parts));
    append_pod(out, c.position);
  }
  return out;
}

Decomposition Decomposition::deserialize(std::span<const std::byte> bytes) {
  std::size_t at = 0;
  if (read_pod<std::uint32_t>(bytes, at) != kMagic)
    throw InputError("Decomposition::deserialize: not a serialized decomposition");
  const auto parts = read_pod<std::int32_t>(bytes, at);
  const auto ncuts = read_pod<std::uint32_t>(bytes, at);
  if (parts < 1 || ncuts != static_cast<std::uint32_t>(parts - 1) ||
      bytes.size() != 12 + static_cast<std::size_t>(ncuts) * 16)
    throw InputError(fmt::format("Decomposition::deserialize: {} parts, {} cuts in {} bytes",
                                 parts, ncuts, bytes.size()));
  Decomposition d;
  d.parts_ = parts;
  d.cuts_.resize(ncuts);
  for (RcbCut& c : d.cuts_) {
    c.axis = read_pod<std::int32_t>(bytes, at);
    c.lo_parts = read_pod<std::int32_t>(bytes, at);
    c.position = read_pod<double>(bytes, at);
  }
  // the tree's shape: the node at each slot has the parts its place implies, and its cut
  // puts half of them (rounded down) below
  std::vector<std::array<int, 2>> stack{{0, parts}}; // (slot, parts) of nodes to check
  while (!stack.empty()) {
    const auto [slot, count] = stack.back();
    stack.pop_back();
    if (count < 2) continue;
    const RcbCut& c = d.cuts_[static_cast<std::size_t>(slot)];
    if (c.axis < 0 || c.axis > 2 || c.lo_parts != count / 2 || std::isnan(c.position))
      throw InputError(fmt::format("Decomposition::deserialize: cut {} (axis {}, {} of {} "
                                   "parts below, at {}) is not a valid cut",
                                   slot, c.axis, c.lo_parts, count, c.position));
    stack.push_back({slot + 1, c.lo_parts});
    stack.push_back({slot + c.lo_parts, count - c.lo_parts});
  }
  return d;
}

} // namespace rubble
