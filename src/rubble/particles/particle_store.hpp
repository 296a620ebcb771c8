#pragma once
/// \file
/// The particle store: structure of arrays, one array per field. Indices change when the
/// store is sorted or compacted; ids never do. Code outside the store reaches the arrays
/// through the accessors so the layout can change (e.g. to split x/y/z) without touching
/// callers.
#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <unordered_set>
#include <vector>

#include "rubble/core/types.hpp"
#include "rubble/core/vec3.hpp"

namespace rubble {

/// One particle as handed to ParticleStore::add. Mass and inertia follow from radius and
/// density unless given.
struct ParticleInit {
  Vec3 position;
  Vec3 velocity;
  Vec3 angular_velocity;
  double radius = 0;
  MaterialId material = 0;
  double density = 0;            ///< used to compute mass = rho 4/3 pi r^3
  ParticleId id = 0;             ///< 0: the store assigns the next free id
};

class ParticleStore {
public:
  /// Every array bit for bit (checkpoints, rubble/io/archive.hpp); reading replaces the whole
  /// store. Instantiated for Writer and Reader.
  template <class Archive> void serialize(Archive& ar);

  /// Adds a particle at the end of the store. Validates radius > 0, finite values and a
  /// unique id. Returns the index it got.
  Index add(const ParticleInit& p);
  /// Reserves room for n particles in every array (avoids growth slack when loading).
  void reserve(std::size_t n);
  /// Marks the particle at index i for removal; it is dropped at the next compact().
  /// Marked particles take no part in contact and are not integrated.
  void mark_removed(Index i);
  /// Drops the marked particles, keeping the order of the others. Returns how many.
  std::size_t compact();
  /// Reorders all arrays by the permutation: new index k holds old index perm[k].
  void permute(std::span<const Index> perm);
  /// Appends every field of particle i (forces and state fields included) to `out` as bytes:
  /// a particle that moves to another MPI rank, or a copy of it there (a ghost).
  void pack(Index i, std::vector<std::byte>& out) const;
  /// Bytes that pack() writes for one particle of this store.
  [[nodiscard]] std::size_t packed_bytes() const;
  /// Appends a particle from bytes that pack() wrote on a store with the same fields, from
  /// `offset` on (advanced past it); returns its index. The id is not checked for uniqueness:
  /// the bytes come from another rank of this run, whose particles are disjoint.
  Index unpack(std::span<const std::byte> in, std::size_t& offset);
  /// Number of model-state slots (doubles per particle) reserved for sub-models such as
  /// breakage (fracture energy, damage, ...). Existing particles get `fill`.
  std::size_t add_state_field(const std::string& name, double fill = 0.0);
  [[nodiscard]] std::size_t state_field(const std::string& name) const;
  /// Names of the state fields, in field order.
  [[nodiscard]] const std::vector<std::string>& state_names() const { return state_names_; }
  /// An id-valued state field (a ParticleId per particle, 0 for new ones): a sub-model's
  /// reference to another particle, kept exact (a double holds ids only to 2^53).
  std::size_t add_id_field(const std::string& name);
  [[nodiscard]] const std::vector<std::string>& id_field_names() const { return id_names_; }

  [[nodiscard]] std::size_t size() const { return id_.size(); }
  [[nodiscard]] bool empty() const { return id_.empty(); }
  [[nodiscard]] ParticleId next_id() const { return next_id_; }
  /// Advances the id counter as add(p) would, without adding the particle: a particle another
  /// MPI rank adds, so that every rank hands out the same ids.
  void skip_id(ParticleId given = 0) { next_id_ = given == 0 ? next_id_ + 1 : std::max(next_id_, given + 1); }
  /// A store with the same fields (state and id fields, fills) and id counter, and no particles.
  [[nodiscard]] ParticleStore empty_like() const;
  [[nodiscard]] bool removed(Index i) const { return removed_[i] != 0; }
  [[nodiscard]] std::size_t removed_count() const { return n_removed_; }

  // field access (SoA)
  Vec3* x() { return x_.data(); }
  Vec3* v() { return v_.data(); }
  Vec3* w() { return w_.data(); }
  Vec3* f() { return f_.data(); }
  Vec3* t() { return t_.data(); }
  const Vec3* x() const { return x_.data(); }
  const Vec3* v() const { return v_.data(); }
  const Vec3* w() const { return w_.data(); }
  const Vec3* f() const { return f_.data(); }
  const Vec3* t() const { return t_.data(); }
  const double* radius() const { return r_.data(); }
  const double* mass() const { return m_.data(); }
  const double* inv_mass() const { return inv_m_.data(); }
  const double* inv_inertia() const { return inv_i_.data(); }
  const MaterialId* material() const { return mat_.data(); }
  const ParticleId* id() const { return id_.data(); }
  /// model state field k: one double per particle
  double* state(std::size_t k) { return state_[k].data(); }
  const double* state(std::size_t k) const { return state_[k].data(); }
  /// id field k: one ParticleId per particle
  ParticleId* id_state(std::size_t k) { return id_state_[k].data(); }
  const ParticleId* id_state(std::size_t k) const { return id_state_[k].data(); }

  /// Moment of inertia of a solid sphere, 2/5 m r^2.
  [[nodiscard]] double inertia(Index i) const { return 1.0 / inv_i_[i]; }
  /// Bytes held per particle by the arrays (capacity included).
  [[nodiscard]] std::size_t bytes() const;

private:
  std::vector<Vec3> x_, v_, w_, f_, t_;
  std::vector<double> r_, m_, inv_m_, inv_i_;
  std::vector<MaterialId> mat_;
  std::vector<ParticleId> id_;
  std::vector<unsigned char> removed_;
  std::vector<std::vector<double>> state_;
  std::vector<std::string> state_names_;
  std::vector<double> state_fill_;
  std::vector<std::vector<ParticleId>> id_state_;
  std::vector<std::string> id_names_;
  ParticleId next_id_ = 1;
  /// The ids in the store, kept once an explicit id below next_id_ had to be checked (a file
  /// whose ids are not ascending, as a written state after a spatial sort): each such check is
  /// then a lookup, not a pass over every id (a 1M-particle file took minutes to load). A
  /// bitmap over [0, next_id_) while it takes at most 8 bytes a particle (ids counted from 1,
  /// as rubble numbers them), else a hash set (sparse ids): a hash set of a 1M-particle file's
  /// ids held 44 bytes a particle for the whole run, a tenth of item 5's 400. Anything that
  /// drops or replaces ids frees it (forget_ids).
  std::vector<std::uint64_t> known_bits_;
  std::unordered_set<ParticleId> known_ids_;
  bool ids_known_ = false, ids_sparse_ = false;
  void know_ids();                          ///< the store's ids, as above
  [[nodiscard]] bool id_known(ParticleId pid) const;
  void note_id(ParticleId pid);             ///< pid added (the store's last id)
  void forget_ids();
  std::size_t n_removed_ = 0;
};

} // namespace rubble
