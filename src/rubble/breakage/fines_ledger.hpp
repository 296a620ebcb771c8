#pragma once
/// \file
/// The fines ledger: mass below the smallest resolved size, kept as a size distribution.
///
/// Fragments smaller than the resolution are not made as particles (the paper's "dummy
/// particles"); their mass is held here. Keeping only a total, or one representative size per
/// event, puts all of it into one sieve class, so a product whose d50 lies below the
/// resolution (the plant's 7.1 mm) could not be measured at all. The ledger therefore keeps
/// mass per size bin:
///  * bins are [a 2^(k/8), a 2^((k+1)/8)) for integer k, a the sieve anchor of the analysis,
///    so that four bins nest exactly in each sqrt(2) sieve class of the product PSD (which
///    passes through the same anchor) and the PSD at every sieve is exact;
///  * a breakage event adds its fines along its own progeny curve: the mass in a bin is the
///    event's fines mass times (P(x_hi) - P(x_lo)) / P(x_c), x = d / d_mother, below the size
///    x_c d_mother at which fragment generation stopped (tavares.hpp, Progeny::fines_ceiling);
///  * mass given at one size (feed fines at their class size, or an event whose curve has no
///    mass below the ceiling) goes into the bin of that size;
///  * bins below 2^-12 of the ceiling (a factor 4096) are lumped into the lowest one kept.
/// Mass is exact: each addition's last bin takes the remainder, so the bins of one addition
/// sum to its mass to rounding, and the total is kept separately as the plain sum.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "rubble/breakage/tavares.hpp"

namespace rubble {

class BinaryWriter;
class BinaryReader;

class FinesLedger {
public:
  static constexpr int kBinsPerOctave = 8;
  static constexpr int kOctavesKept = 12; ///< below the ceiling; finer mass is lumped

  explicit FinesLedger(double anchor = 1e-3);

  /// Adds `mass` [kg] distributed like the progeny curve of a mother of diameter D [m] below
  /// `ceiling` [m]. Where the curve has no mass below the ceiling, adds it at `fallback` [m].
  void add_curve(const breakage::ProgenyCurve& curve, double D, double ceiling, double mass, double fallback);
  /// Adds `mass` [kg] at diameter d [m].
  void add_at(double d, double mass);

  [[nodiscard]] double total() const { return total_; }
  [[nodiscard]] bool empty() const { return mass_.empty(); }
  /// (representative diameter, mass) per bin, ascending in size; the diameter is the
  /// geometric middle of the bin, strictly inside it.
  [[nodiscard]] std::vector<std::pair<double, double>> bins() const;
  /// Bin index of a diameter, and the bin's lower edge.
  [[nodiscard]] int bin_of(double d) const;
  [[nodiscard]] double edge(int k) const;

  /// Checkpoints (rubble/io/archive.hpp): the anchor, the total and the bins as two arrays.
  template <class Archive> void serialize(Archive& ar);
  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

private:
  double anchor_;
  double total_ = 0;
  std::map<int, double> mass_;
};

} // namespace rubble
