#pragma once
/// \file
/// Indices of a store's particles by their id: a sorted table of (id, index). Checkpoints,
/// imported histories and MPI exchanges name particles by id, never by index.
#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "rubble/core/types.hpp"
#include "rubble/particles/particle_store.hpp"

namespace rubble {

class IdIndex {
public:
  static constexpr Index kNone = 0xffffffffu; ///< no particle with that id (NeighborList::kNone)
  IdIndex() = default;
  /// Particle i of `ps` under its index i, or under index[i] when `index` is given (for example
  /// the index each particle had at the last list build).
  explicit IdIndex(const ParticleStore& ps, std::span<const Index> index = {}) : by_id_(ps.size()) {
    for (std::size_t i = 0; i < ps.size(); ++i)
      by_id_[i] = {ps.id()[i], index.empty() ? static_cast<Index>(i) : index[i]};
    std::sort(by_id_.begin(), by_id_.end());
  }
  /// The index of id q, or kNone.
  [[nodiscard]] Index operator()(ParticleId q) const {
    auto it = std::lower_bound(by_id_.begin(), by_id_.end(), std::pair<ParticleId, Index>{q, 0});
    return (it != by_id_.end() && it->first == q) ? it->second : kNone;
  }

private:
  std::vector<std::pair<ParticleId, Index>> by_id_;
};

} // namespace rubble
