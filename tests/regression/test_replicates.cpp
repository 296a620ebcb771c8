// `rubble run --replicates K`: K runs with seeds seed..seed+K-1 and the mean and spread of
// every figure in the top summary.json (the paper averages three simulations).
#include "regression_support.hpp"

#include <fmt/format.h>

namespace rubble::regression {
namespace {

TEST(Replicates, RunsWithSuccessiveSeedsAndAveragesTheFigures) {
  TempDir dir;
  const std::vector<std::string> args{"run", kSource + "/examples/settling-box.yaml", "--out", dir.file("out"),
                                      "--quiet", "--threads", "1", "--replicates", "3", "--set", "time.end=0.06 s",
                                      "--set", "output.plots=false", "--set", "output.vtk=false"};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  std::vector<double> mass;
  std::vector<std::string> ckpt;
  for (int k = 1; k <= 3; ++k) {
    const auto s = read_json(dir.file(fmt::format("out/replicate-{}/summary.json", k)));
    EXPECT_EQ(s["seed"].get<int>(), k); // the file's seed is 1
    mass.push_back(s["mass_balance_kg"]["in_system"].get<double>());
    ckpt.push_back(read_bytes(dir.file(fmt::format("out/replicate-{}/checkpoint.rbk", k))));
  }
  // other seeds place the particles elsewhere
  EXPECT_NE(ckpt[0], ckpt[1]);
  EXPECT_NE(ckpt[1], ckpt[2]);
  const auto top = read_json(dir.file("out/summary.json"));
  EXPECT_EQ(top["replicates"].get<int>(), 3);
  const auto& f = top["figures"]["mass_in_system_kg"];
  const double mean = (mass[0] + mass[1] + mass[2]) / 3;
  double var = 0;
  for (double m : mass) var += (m - mean) * (m - mean);
  EXPECT_NEAR(f["mean"].get<double>(), mean, 1e-15 * mean);
  if (var > 0) {
    EXPECT_NEAR(f["stddev"].get<double>(), std::sqrt(var / 2), 1e-9 * mean);
  }
  EXPECT_EQ(f["n"].get<int>(), 3);
}

} // namespace
} // namespace rubble::regression
