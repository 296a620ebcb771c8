// `rubble bench bed FILE --against MODEL`: two rolling models in one process, their timed steps
// taking turns in blocks. Each simulation must keep its own state: the paired run's --write (the
// --rolling model's final state) is byte for byte that of the model run alone. The rounds are
// ceil(steps / block). Bad values exit 2 with the option named.
#include "regression_support.hpp"

#include <fmt/format.h>

using namespace rubble::regression;

namespace {

/// 48 spheres of radius 1 mm on a 4 x 4 x 3 lattice of pitch 1.98 mm: each pair of neighbours
/// overlaps by 20 um, so the bed pushes itself apart and every contact and wall is at work.
std::string lattice_bed() {
  std::string text = "# id x y z radius (SI, metres); box 0 0.00794 0 0.00794 0 0.012; walls at x,y lo/hi and z lo\n";
  int id = 1;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        text += fmt::format("{} {} {} {} 0.001\n", id++, 0.001 + 0.00198 * i, 0.001 + 0.00198 * j, 0.001 + 0.00198 * k);
  return text;
}

} // namespace

TEST(BenchAgainst, EachModelKeepsItsOwnStateAndTheRoundsCoverTheSteps) {
  TempDir dir;
  const std::string bed = dir.write("bed.xyz", lattice_bed());
  // epsd2 as A: its state after a paired run with off, and alone
  const std::vector<std::string> paired{"bench", "bed", bed, "--threads", "1", "--steps", "45", "--block", "10",
                                        "--rolling", "epsd2", "--against", "off", "--write", dir.file("paired.xyz")};
  const Result r = run(dir, paired);
  ASSERT_EQ(r.code, 0) << describe(paired, r);
  const Result alone = run(dir, {"bench", "bed", bed, "--threads", "1", "--steps", "45", "--rolling", "epsd2",
                                 "--write", dir.file("alone.xyz")});
  ASSERT_EQ(alone.code, 0) << alone.output;
  const Result off = run(dir, {"bench", "bed", bed, "--threads", "1", "--steps", "45", "--write", dir.file("off.xyz")});
  ASSERT_EQ(off.code, 0) << off.output;
  const std::string p = read_bytes(dir.file("paired.xyz")), a = read_bytes(dir.file("alone.xyz"));
  ASSERT_GT(p.size(), 48 * 20u); // 48 particle lines
  EXPECT_EQ(p, a) << "the paired run's epsd2 state differs from epsd2 run alone";
  // and the model matters here, so the comparison above sees which model A ran
  EXPECT_NE(p, read_bytes(dir.file("off.xyz")));
  // 45 steps in blocks of 10: rounds of 10, 10, 10, 10 and 5
  EXPECT_NE(r.output.find("then 5 rounds of 10 timed steps of each"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("# paired: cost of off over epsd2: "), std::string::npos) << r.output;
  // one result line per model, each with the whole bed and all the timed steps
  std::size_t lines = 0;
  for (std::size_t q = r.output.find("rubble bed N=48 threads=1 steps=45 wall_s="); q != std::string::npos;
       q = r.output.find("rubble bed N=48 threads=1 steps=45 wall_s=", q + 1))
    ++lines;
  EXPECT_EQ(lines, 2u) << r.output;
  EXPECT_NE(r.output.find(" rolling=epsd2\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" rolling=off\n"), std::string::npos) << r.output;
}

TEST(BenchAgainst, BadValuesExit2NamingTheOption) {
  TempDir dir;
  const std::string bed = dir.write("bed.xyz", lattice_bed());
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"bench", "bed", bed, "--against", "cdt"}, "--against: 'cdt' names three different torques"},
      {{"bench", "bed", bed, "--against", "spin"}, "--against: spin not in {"},
      {{"bench", "bed", bed, "--against", "epsd2", "--block", "0"}, "--block: 0 is too small (expected an integer >= 1)"},
      {{"bench", "bed", bed, "--against", "epsd2", "--every", "5"}, "--against: --every is for one model's run"},
  };
  for (const Case& c : cases) {
    const Result r = run(dir, c.args);
    EXPECT_EQ(r.code, 2) << describe(c.args, r);
    EXPECT_NE(r.output.find(c.message), std::string::npos) << describe(c.args, r);
  }
}
