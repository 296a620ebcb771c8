#include "rubble/breakage/fines_ledger.hpp"

#include <algorithm>
#include <cmath>

#include "rubble/core/error.hpp"
#include "rubble/io/archive.hpp"

namespace rubble {

FinesLedger::FinesLedger(double anchor) : anchor_(anchor) {
  if (!(anchor > 0) || !std::isfinite(anchor))
    throw InputError("fines ledger: sieve anchor must be finite and > 0");
}

double FinesLedger::edge(int k) const {
  return anchor_ * std::exp2(static_cast<double>(k) / kBinsPerOctave);
}

int FinesLedger::bin_of(double d) const {
  int k = static_cast<int>(std::floor(std::log2(d / anchor_) * kBinsPerOctave));
  // the logarithm may round across an edge: settle on the bin whose [lo, hi) holds d
  while (k > -100000 && edge(k) > d) --k;
  while (edge(k + 1) <= d) ++k;
  return k;
}

void FinesLedger::add_at(double d, double mass) {
  if (!(mass > 0)) return;
  mass_[bin_of(d)] += mass;
  total_ += mass;
}

void FinesLedger::add_curve(const breakage::ProgenyCurve& curve, double D, double ceiling, double mass,
                            double fallback) {
  if (!(mass > 0)) return;
  const double pc = ceiling > 0 ? curve.passing(ceiling / D) : 0.0;
  if (!(pc > 0)) {
    add_at(fallback, mass);
    return;
  }
  const int top = bin_of(ceiling);
  const int bottom = top - kOctavesKept * kBinsPerOctave;
  double given = 0;
  for (int k = top; k > bottom; --k) {
    const double hi = k == top ? ceiling : edge(k + 1);
    const double lo = edge(k);
    const double f = (curve.passing(hi / D) - curve.passing(lo / D)) / pc;
    if (f <= 0) continue;
    const double m = std::min(mass * f, mass - given);
    if (m <= 0) break;
    mass_[k] += m;
    given += m;
  }
  // what lies below the kept range (and rounding) goes into the lowest bin
  if (mass - given > 0) mass_[bottom + 1] += mass - given;
  total_ += mass;
}

std::vector<std::pair<double, double>> FinesLedger::bins() const {
  std::vector<std::pair<double, double>> out;
  out.reserve(mass_.size());
  for (const auto& [k, m] : mass_)
    if (m > 0) out.emplace_back(anchor_ * std::exp2((static_cast<double>(k) + 0.5) / kBinsPerOctave), m);
  return out;
}

template <class Archive> void FinesLedger::serialize(Archive& ar) {
  ar(anchor_, total_);
  std::vector<std::int64_t> keys;
  std::vector<double> vals;
  if constexpr (!Archive::reading)
    for (const auto& [k, m] : mass_) {
      keys.push_back(k);
      vals.push_back(m);
    }
  ar.vec(keys);
  ar.vec(vals);
  if constexpr (Archive::reading) {
    if (keys.size() != vals.size()) throw InputError("checkpoint: fines ledger sizes differ");
    mass_.clear();
    for (std::size_t i = 0; i < keys.size(); ++i) mass_[static_cast<int>(keys[i])] = vals[i];
  }
}

template void FinesLedger::serialize(Writer&);
template void FinesLedger::serialize(Reader&);

void FinesLedger::save(BinaryWriter& w) const {
  Writer ar(w);
  const_cast<FinesLedger*>(this)->serialize(ar); // a Writer only reads
}

void FinesLedger::load(BinaryReader& r) {
  Reader ar(r);
  serialize(ar);
}

} // namespace rubble
