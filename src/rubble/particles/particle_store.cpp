#include "rubble/particles/particle_store.hpp"

#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "rubble/core/error.hpp"
#include "rubble/io/archive.hpp"

namespace rubble {

namespace {
bool finite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

template <class T> void apply_perm(std::vector<T>& a, std::span<const Index> perm, std::vector<T>& tmp) {
  tmp.resize(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) tmp[k] = a[perm[k]];
  a.swap(tmp);
}

/// A bitmap of ids below next: at most this many bytes a particle (and 1 MB for small stores).
bool ids_dense(ParticleId next, std::size_t n) { return next / 8 <= 8 * n + (std::size_t{1} << 20); }
} // namespace

void ParticleStore::know_ids() {
  forget_ids();
  ids_known_ = true;
  ids_sparse_ = !ids_dense(next_id_, id_.size());
  if (ids_sparse_) {
    known_ids_.insert(id_.begin(), id_.end());
    return;
  }
  known_bits_.assign(next_id_ / 64 + 1, 0);
  for (const ParticleId id : id_) known_bits_[id / 64] |= std::uint64_t{1} << (id % 64);
}

bool ParticleStore::id_known(ParticleId pid) const {
  if (ids_sparse_) return known_ids_.contains(pid);
  return pid / 64 < known_bits_.size() && ((known_bits_[pid / 64] >> (pid % 64)) & 1) != 0;
}

void ParticleStore::note_id(ParticleId pid) {
  if (!ids_known_) return;
  if (ids_sparse_) {
    known_ids_.insert(pid);
    return;
  }
  if (pid / 64 >= known_bits_.size()) {
    if (!ids_dense(pid + 1, id_.size())) { // an id far beyond the others: a hash set from now on
      ids_sparse_ = true;
      std::vector<std::uint64_t>().swap(known_bits_);
      known_ids_.insert(id_.begin(), id_.end());
      return;
    }
    known_bits_.resize(std::max(pid / 64 + 1, 2 * known_bits_.size()), 0);
  }
  known_bits_[pid / 64] |= std::uint64_t{1} << (pid % 64);
}

void ParticleStore::forget_ids() {
  ids_known_ = ids_sparse_ = false;
  std::vector<std::uint64_t>().swap(known_bits_);
  std::unordered_set<ParticleId>().swap(known_ids_);
}

Index ParticleStore::add(const ParticleInit& p) {
  const ParticleId pid = p.id == 0 ? next_id_ : p.id;
  if (!(std::isfinite(p.radius) && p.radius > 0))
    throw InputError(fmt::format("particle {}: radius = {} m, must be > 0", pid, p.radius));
  if (!(std::isfinite(p.density) && p.density > 0))
    throw InputError(fmt::format("particle {}: density = {} kg/m^3, must be > 0", pid, p.density));
  if (!finite(p.position) || !finite(p.velocity) || !finite(p.angular_velocity))
    throw InputError(fmt::format("particle {}: non-finite position or velocity", pid));
  if (pid < next_id_ && p.id != 0) {
    // ids given explicitly must be unique: below next_id_ one may be taken already
    if (!ids_known_) know_ids();
    if (id_known(pid)) throw InputError(fmt::format("particle id {} used twice", pid));
  }
  const double m = p.density * (4.0 / 3.0) * std::numbers::pi * p.radius * p.radius * p.radius;
  x_.push_back(p.position);
  v_.push_back(p.velocity);
  w_.push_back(p.angular_velocity);
  f_.push_back({});
  t_.push_back({});
  r_.push_back(p.radius);
  m_.push_back(m);
  inv_m_.push_back(1.0 / m);
  inv_i_.push_back(1.0 / (0.4 * m * p.radius * p.radius));
  mat_.push_back(p.material);
  id_.push_back(pid);
  note_id(pid);
  removed_.push_back(0);
  for (std::size_t k = 0; k < state_.size(); ++k) state_[k].push_back(state_fill_[k]);
  for (auto& s : id_state_) s.push_back(0);
  if (pid >= next_id_) next_id_ = pid + 1;
  return static_cast<Index>(id_.size() - 1);
}

void ParticleStore::reserve(std::size_t n) {
  for (auto* a : {&x_, &v_, &w_, &f_, &t_}) a->reserve(n);
  for (auto* a : {&r_, &m_, &inv_m_, &inv_i_}) a->reserve(n);
  mat_.reserve(n);
  id_.reserve(n);
  removed_.reserve(n);
  for (auto& s : state_) s.reserve(n);
  for (auto& s : id_state_) s.reserve(n);
}

void ParticleStore::mark_removed(Index i) {
  if (!removed_[i]) {
    removed_[i] = 1;
    ++n_removed_;
  }
}

ParticleStore ParticleStore::empty_like() const {
  ParticleStore s;
  s.state_.assign(state_.size(), {});
  s.state_names_ = state_names_;
  s.state_fill_ = state_fill_;
  s.id_state_.assign(id_state_.size(), {});
  s.id_names_ = id_names_;
  s.next_id_ = next_id_;
  return s;
}

std::size_t ParticleStore::compact() {
  if (n_removed_ == 0) return 0;
  std::vector<Index> keep;
  keep.reserve(size() - n_removed_);
  for (std::size_t i = 0; i < size(); ++i)
    if (!removed_[i]) keep.push_back(static_cast<Index>(i));
  const std::size_t dropped = n_removed_;
  permute(keep);
  std::fill(removed_.begin(), removed_.end(), 0);
  n_removed_ = 0;
  return dropped;
}

void ParticleStore::permute(std::span<const Index> perm) {
  forget_ids(); // a permutation may drop particles (compact)
  std::vector<Vec3> tv;
  std::vector<double> td;
  apply_perm(x_, perm, tv);
  apply_perm(v_, perm, tv);
  apply_perm(w_, perm, tv);
  apply_perm(f_, perm, tv);
  apply_perm(t_, perm, tv);
  apply_perm(r_, perm, td);
  apply_perm(m_, perm, td);
  apply_perm(inv_m_, perm, td);
  apply_perm(inv_i_, perm, td);
  for (auto& s : state_) apply_perm(s, perm, td);
  std::vector<MaterialId> tm;
  apply_perm(mat_, perm, tm);
  std::vector<ParticleId> ti;
  apply_perm(id_, perm, ti);
  for (auto& s : id_state_) apply_perm(s, perm, ti);
  std::vector<unsigned char> tr;
  apply_perm(removed_, perm, tr);
  n_removed_ = 0;
  for (auto c : removed_) n_removed_ += c;
}

namespace {
template <class T> void put_bytes(std::vector<std::byte>& out, const T& v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}
template <class T> T get_bytes(std::span<const std::byte> in, std::size_t& offset) {
  if (offset + sizeof(T) > in.size()) throw std::runtime_error("particle bytes end early (a rank sent fewer than it said)");
  T v;
  std::memcpy(&v, in.data() + offset, sizeof(T));
  offset += sizeof(T);
  return v;
}
} // namespace

std::size_t ParticleStore::packed_bytes() const {
  return 5 * sizeof(Vec3) + 4 * sizeof(double) + sizeof(MaterialId) + sizeof(ParticleId) +
         state_.size() * sizeof(double) + id_state_.size() * sizeof(ParticleId);
}

void ParticleStore::pack(Index i, std::vector<std::byte>& out) const {
  put_bytes(out, x_[i]);
  put_bytes(out, v_[i]);
  put_bytes(out, w_[i]);
  put_bytes(out, f_[i]);
  put_bytes(out, t_[i]);
  put_bytes(out, r_[i]);
  put_bytes(out, m_[i]);
  put_bytes(out, inv_m_[i]);
  put_bytes(out, inv_i_[i]);
  put_bytes(out, mat_[i]);
  put_bytes(out, id_[i]);
  for (const auto& s : state_) put_bytes(out, s[i]);
  for (const auto& s : id_state_) put_bytes(out, s[i]);
}

Index ParticleStore::unpack(std::span<const std::byte> in, std::size_t& offset) {
  x_.push_back(get_bytes<Vec3>(in, offset));
  v_.push_back(get_bytes<Vec3>(in, offset));
  w_.push_back(get_bytes<Vec3>(in, offset));
  f_.push_back(get_bytes<Vec3>(in, offset));
  t_.push_back(get_bytes<Vec3>(in, offset));
  r_.push_back(get_bytes<double>(in, offset));
  m_.push_back(get_bytes<double>(in, offset));
  inv_m_.push_back(get_bytes<double>(in, offset));
  inv_i_.push_back(get_bytes<double>(in, offset));
  mat_.push_back(get_bytes<MaterialId>(in, offset));
  const auto pid = get_bytes<ParticleId>(in, offset);
  id_.push_back(pid);
  note_id(pid);
  removed_.push_back(0);
  for (auto& s : state_) s.push_back(get_bytes<double>(in, offset));
  for (auto& s : id_state_) s.push_back(get_bytes<ParticleId>(in, offset));
  if (pid >= next_id_) next_id_ = pid + 1;
  return static_cast<Index>(id_.size() - 1);
}

std::size_t ParticleStore::add_state_field(const std::string& name, double fill) {
  for (std::size_t k = 0; k < state_names_.size(); ++k)
    if (state_names_[k] == name) return k;
  state_names_.push_back(name);
  state_fill_.push_back(fill);
  state_.emplace_back(size(), fill);
  return state_.size() - 1;
}

std::size_t ParticleStore::add_id_field(const std::string& name) {
  for (std::size_t k = 0; k < id_names_.size(); ++k)
    if (id_names_[k] == name) return k;
  id_names_.push_back(name);
  id_state_.emplace_back(size(), ParticleId{0});
  return id_state_.size() - 1;
}

std::size_t ParticleStore::state_field(const std::string& name) const {
  for (std::size_t k = 0; k < state_names_.size(); ++k)
    if (state_names_[k] == name) return k;
  throw InputError(fmt::format("no particle state field '{}'", name));
}

template <class Archive> void ParticleStore::serialize(Archive& ar) {
  ar.vec(x_);
  ar.vec(v_);
  ar.vec(w_);
  ar.vec(f_);
  ar.vec(t_);
  ar.vec(r_);
  ar.vec(m_);
  ar.vec(inv_m_);
  ar.vec(inv_i_);
  ar.vec(mat_);
  ar.vec(id_);
  if constexpr (Archive::reading) forget_ids();
  ar.vec(removed_);
  const std::size_t n = id_.size();
  if constexpr (Archive::reading)
    for (const std::size_t sz : {x_.size(), v_.size(), w_.size(), f_.size(), t_.size(), r_.size(), m_.size(),
                                 inv_m_.size(), inv_i_.size(), mat_.size(), removed_.size()})
      if (sz != n) ar.fail("particle arrays of different lengths");
  const std::uint64_t ns = ar.count(state_.size());
  if constexpr (Archive::reading) {
    state_.clear();
    state_names_.clear();
    state_fill_.clear();
  }
  for (std::size_t k = 0; k < ns; ++k) {
    if constexpr (Archive::reading) { // grown one by one: a bad count fails as truncated
      state_names_.emplace_back();
      state_fill_.push_back(0.0);
      state_.emplace_back();
    }
    ar.str(state_names_[k]);
    ar(state_fill_[k]);
    ar.vec(state_[k]);
    if constexpr (Archive::reading)
      if (state_[k].size() != n) ar.fail("state field of wrong length");
  }
  const std::uint64_t ni = ar.count(id_state_.size());
  if constexpr (Archive::reading) {
    id_state_.clear();
    id_names_.clear();
  }
  for (std::size_t k = 0; k < ni; ++k) {
    if constexpr (Archive::reading) {
      id_names_.emplace_back();
      id_state_.emplace_back();
    }
    ar.str(id_names_[k]);
    ar.vec(id_state_[k]);
    if constexpr (Archive::reading)
      if (id_state_[k].size() != n) ar.fail("id field of wrong length");
  }
  ar(next_id_);
  if constexpr (Archive::reading) {
    n_removed_ = 0;
    for (auto c : removed_) n_removed_ += c;
  }
}

template void ParticleStore::serialize(Writer&);
template void ParticleStore::serialize(Reader&);

std::size_t ParticleStore::bytes() const {
  std::size_t b = 5 * x_.capacity() * sizeof(Vec3) + 4 * r_.capacity() * sizeof(double) +
                  mat_.capacity() * sizeof(MaterialId) + id_.capacity() * sizeof(ParticleId) +
                  removed_.capacity();
  for (const auto& s : state_) b += s.capacity() * sizeof(double);
  for (const auto& s : id_state_) b += s.capacity() * sizeof(ParticleId);
  // the known ids: a hash set's node holds the id and a pointer, its buckets a pointer each
  b += known_bits_.capacity() * sizeof(std::uint64_t) +
       known_ids_.size() * (sizeof(ParticleId) + sizeof(void*)) + known_ids_.bucket_count() * sizeof(void*);
  return b;
}

} // namespace rubble
