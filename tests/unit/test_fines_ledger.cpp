// Unit tests of the fines ledger (src/rubble/breakage/fines_ledger.*): the fines of one
// breakage keep the t-family progeny curve below the cut, nest in the sqrt(2) sieves of the
// product PSD, and conserve mass. The reference is the progeny curve P(x) itself
// (breakage::progeny_passing), which tests/unit/test_tavares.cpp checks against the
// t-family; the ledger is checked against it.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "rubble/analysis/size_distribution.hpp"
#include "rubble/breakage/fines_ledger.hpp"
#include "rubble/breakage/tavares.hpp"
#include "rubble/io/binary_io.hpp"

namespace rb = rubble::breakage;
using rubble::FinesLedger;

namespace {

constexpr double mm = 1e-3;

// One event of a 100 mm dolomite mother, resolved to 20 mm (t10 = 25 %: most of its mass is fines).
struct OneEvent {
  rb::TavaresParams p = rb::TavaresParams::paper("dolomite");
  double D = 100 * mm, rho = 2830, t10 = 0.25, dres = 20 * mm;
  rb::Progeny prog;
  FinesLedger ledger{1e-3};
  OneEvent() {
    const double M = rho * M_PI / 6 * D * D * D;
    prog = rb::sample_progeny(p, D, M, rho, t10, dres, 11, 3);
    ledger.add_curve(rb::ProgenyCurve(p, t10), D, prog.fines_ceiling, prog.fines_mass, prog.fines_diameter);
  }
};

} // namespace

TEST(FinesLedger, OneEventKeepsTheProgenyCurveBelowTheCut) {
  OneEvent ev;
  ASSERT_GT(ev.prog.fines_mass, 0);
  ASSERT_GT(ev.prog.fines_ceiling, 0);
  ASSERT_LE(ev.prog.fines_ceiling, ev.dres * (1 + 1e-12));
  const double c = ev.prog.fines_ceiling / ev.D;
  const double pc = rb::progeny_passing(ev.p, ev.t10, c);
  // cumulative ledger mass below each bin edge, against M_f P(x)/P(c): the bins are the
  // curve's own increments, so they agree to rounding (1e-12 relative)
  const auto bins = ev.ledger.bins();
  double below = 0;
  int checked = 0;
  for (std::size_t k = 0; k + 1 < bins.size(); ++k) {
    below += bins[k].second;
    const int kb = ev.ledger.bin_of(bins[k].first);
    const double upper = ev.ledger.edge(kb + 1);
    if (upper >= ev.prog.fines_ceiling) break;
    // the lowest bin also holds what lies below the 2^-12 floor: its cumulative includes it
    const double expect = ev.prog.fines_mass * rb::progeny_passing(ev.p, ev.t10, upper / ev.D) / pc;
    EXPECT_NEAR(below, expect, 1e-12 * ev.prog.fines_mass) << "edge " << upper;
    ++checked;
  }
  EXPECT_GT(checked, 40); // 12 octaves at 8 bins each below a 20 mm cut
}

TEST(FinesLedger, MassIsExact) {
  OneEvent ev;
  double sum = 0;
  for (const auto& [d, m] : ev.ledger.bins()) sum += m;
  // each addition's last bin takes the remainder: one rounding of the total
  EXPECT_NEAR(sum, ev.prog.fines_mass, 4e-16 * ev.prog.fines_mass);
  EXPECT_EQ(ev.ledger.total(), ev.prog.fines_mass);
  // and with the resolved fragments, the mother's mass (sample_progeny's own balance)
  double frag = 0;
  for (double d : ev.prog.diameters) frag += ev.rho * M_PI / 6 * d * d * d;
  const double M = ev.rho * M_PI / 6 * ev.D * ev.D * ev.D;
  EXPECT_NEAR(frag + sum, M, 1e-14 * M);
}

TEST(FinesLedger, ProductPsdOfTheLedgerIsExactAtTheSieves) {
  OneEvent ev;
  std::vector<double> d, m;
  for (const auto& [dd, mm_] : ev.ledger.bins()) {
    d.push_back(dd);
    m.push_back(mm_);
  }
  const auto sieves = rubble::analysis::sqrt2_sieve_series(d.front(), d.back(), 1e-3);
  const auto psd = rubble::analysis::mass_psd(d, m, sieves);
  const double pc = rb::progeny_passing(ev.p, ev.t10, ev.prog.fines_ceiling / ev.D);
  int checked = 0;
  for (std::size_t k = 1; k < sieves.size(); ++k) {
    if (sieves[k] >= ev.prog.fines_ceiling) break;
    // four ledger bins nest in each sqrt(2) class, so the passing at a sieve is the curve's
    // (1e-12: rounding of the sums)
    EXPECT_NEAR(psd.passing[k], rb::progeny_passing(ev.p, ev.t10, sieves[k] / ev.D) / pc, 1e-12) << sieves[k];
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(FinesLedger, MassAtOneSizeGoesToItsBin) {
  FinesLedger l(1e-3);
  // 5 mm is inside [1 mm 2^(18/8), 1 mm 2^(19/8)) = [4.757, 5.187) mm
  EXPECT_EQ(l.bin_of(5e-3), 18);
  // an edge belongs to the bin above it
  EXPECT_EQ(l.bin_of(l.edge(-7)), -7);
  l.add_at(5e-3, 2.5);
  l.add_at(5e-3, 0.5);
  ASSERT_EQ(l.bins().size(), 1u);
  EXPECT_DOUBLE_EQ(l.bins()[0].second, 3.0);
  EXPECT_NEAR(l.bins()[0].first, 1e-3 * std::exp2(18.5 / 8), 1e-15);
}

TEST(FinesLedger, CheckpointRoundTrip) {
  OneEvent ev;
  ev.ledger.add_at(5e-3, 1.25);
  rubble::BinaryWriter w;
  ev.ledger.save(w);
  FinesLedger back(2e-3);
  rubble::BinaryReader r(w.bytes().data(), w.bytes().size(), "test");
  back.load(r);
  ASSERT_EQ(back.bins().size(), ev.ledger.bins().size());
  for (std::size_t k = 0; k < back.bins().size(); ++k) {
    EXPECT_EQ(back.bins()[k].first, ev.ledger.bins()[k].first);
    EXPECT_EQ(back.bins()[k].second, ev.ledger.bins()[k].second);
  }
  EXPECT_EQ(back.total(), ev.ledger.total());
}
