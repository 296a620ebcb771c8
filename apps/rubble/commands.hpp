#pragma once
// Sub-commands of the rubble program.
#include <optional>
#include <string>
#include <vector>

namespace rubble::app {

struct DemoOptions {
  double seconds = 0; ///< 0: the demo's own end time
  int threads = 0;
  unsigned long long seed = 1;
  std::string out;
};
int run_demo(const DemoOptions& o);

struct BenchOptions {
  std::string kind; // bed | drum
  std::string file;
  int threads = 1;
  int steps = 2000;
  int warmup = -1;   ///< untimed steps first; -1: the case's own (bed 10, drum 0)
  std::string mesh;  ///< drum: the STL (empty: shared/bench/liggghts/drum.stl, searched)
  int every = 0;     ///< drum: print the drum's state every N timed steps (0: at the end only)
  std::string rolling = "off";
  std::string write; ///< write the final state as `id x y z radius` to this file
  double dt = 1e-5;
  bool exact_sums = false; ///< SimConfig::exact_sums
  std::size_t chunk = 0;   ///< SimConfig::chunk_size (0: its default)
  /// a second rolling model: the same case run with it too, in this process, the two taking
  /// turns in blocks of `block` timed steps; the report gives the cost of one over the other
  std::string against;
  int block = 200;
};
int run_bench(const BenchOptions& o);

struct RunCliOptions {
  std::string file;
  std::string out;
  std::vector<std::string> sets;
  int threads = 0;
  std::optional<unsigned long long> seed;
  int replicates = 1;
  std::string restart;
  bool quiet = false;
  bool fixed_threads = false; ///< keep --threads throughout (no ThreadGovernor)
};
/// `rubble run`: 0 on success, 130 when stopped by a signal (after writing a checkpoint).
int run_scenario(const RunCliOptions& o);
/// `rubble check`: a scenario, a study or a calibration file (told apart by their keys) is
/// read and set up as its run would be, with the same errors; prints counts per material and
/// size, Rayleigh times, the parts and the expected cost. Writes nothing.
int check_file(const std::string& file, const std::vector<std::string>& sets, const std::string& restart = {},
               const std::string& profile = "full");
/// `rubble psd`: sieve analysis, d50 and d80 of a product.csv.
int psd_of_product(const std::string& file, double anchor);

struct StudyCliOptions {
  std::string file;
  std::string profile = "full";
  std::string out;
  int cores = 0;
  int ranks = 1; ///< MPI ranks a run (--ranks)
  bool quiet = false;
  bool report_only = false;
};
/// `rubble study`: 0 when every run completed, 1 if one failed, 130 when stopped.
int run_study_file(const StudyCliOptions& o);

struct CalibrateCliOptions {
  std::string file;
  std::string profile = "full";
  std::string out;
  int cores = 0;
  bool quiet = false;
};
/// `rubble calibrate`: 0 on success, 1 if a run failed, 130 when stopped.
int run_calibrate_file(const CalibrateCliOptions& o);

/// Sets the OpenMP thread count (0 keeps the default); returns the count in use.
int set_threads(int n);

} // namespace rubble::app
namespace rubble {
struct Scenario;
}
namespace rubble::app {
/// This machine's particle-steps per second on one thread now, from half a second of a probe
/// bed with the scenario's first material and contact model (check_cmd.cpp).
double measured_rate(const Scenario& sc);

} // namespace rubble::app
