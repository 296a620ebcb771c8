// Checkpoints end to end: a run stopped half-way and continued with --restart ends
// byte-identical to the same run made in one go; a checkpoint that is corrupt, truncated, of
// another format or of a different scenario is refused (exit 2) without touching the folder;
// SIGTERM and SIGINT stop a run with exit status 130 after writing a checkpoint that continues
// exactly.
#include "regression_support.hpp"

#include <set>

using namespace rubble::regression;

namespace {

const std::string kSettling = kSource + "/examples/settling-box.yaml";

/// settling-box with a short end time and frequent outputs. With 40 t/h fed from 0.30-0.50 m
/// at 1 m/s, the first particles reach the floor after ~0.16 s; by 0.24 s about a hundred
/// particle-particle and some wall contacts exist, so the restart must carry contact history
/// (tangential and rolling springs), not only positions.
std::vector<std::string> settling(const std::string& out, const std::string& end, std::vector<std::string> more = {}) {
  std::vector<std::string> a{"run", kSettling, "--out", out, "--quiet", "--threads", "1",
                             "--set", "output.plots=false", "--set", "output.vtk=true",
                             "--set", "output.every=0.02 s", "--set", "output.checkpoint_every=0.1 s",
                             "--set", "time.end=" + end};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

std::set<std::string> names_in(const std::string& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator(dir)) s.insert(e.path().filename().string());
  return s;
}

/// summary.json without the figures that measure the machine (wall time, speed).
nlohmann::json physics_of(const std::string& summary) {
  nlohmann::json j = read_json(summary);
  j.erase("wall_time_s");
  j.erase("particle_steps_per_s");
  return j;
}

/// A checkpoint of settling-box at t = 0.02 s (1000 steps), cheap to make.
std::string small_checkpoint(const TempDir& dir) {
  const auto args = settling(dir.file("src"), "0.02 s");
  const Result r = run(dir, args);
  EXPECT_EQ(r.code, 0) << describe(args, r);
  return dir.file("src/checkpoint.rbk");
}

} // namespace

TEST(Restart, StoppedAndContinuedRunIsByteIdentical) {
  TempDir dir;
  const std::string full = dir.file("full"), split = dir.file("split");
  const auto a = settling(full, "0.3 s");
  const Result r1 = run(dir, a);
  ASSERT_EQ(r1.code, 0) << describe(a, r1);
  // first half, stopped at 0.24 s (a multiple of output.every, so both runs write the same
  // rows), then continued into the same folder to 0.3 s
  const auto b = settling(split, "0.24 s");
  const Result r2 = run(dir, b);
  ASSERT_EQ(r2.code, 0) << describe(b, r2);
  {
    const Csv ts = read_csv(split + "/timeseries.csv");
    const std::size_t last = ts.rows.size() - 1;
    EXPECT_DOUBLE_EQ(ts.num(last, "time_s"), 0.24);
    // the restart point is inside the pile-up: contact history must cross it
    EXPECT_GE(ts.num(last, "contacts"), 20) << "too few contacts at the restart point to test history";
    EXPECT_GE(ts.num(last, "wall_contacts"), 5) << "too few wall contacts at the restart point";
  }
  const auto c = settling(split, "0.3 s", {"--restart", split + "/checkpoint.rbk"});
  const Result r3 = run(dir, c);
  ASSERT_EQ(r3.code, 0) << describe(c, r3);

  const std::string ck_full = read_bytes(full + "/checkpoint.rbk"), ck_split = read_bytes(split + "/checkpoint.rbk");
  ASSERT_GT(ck_full.size(), 1000u);
  EXPECT_TRUE(ck_full == ck_split) << "final checkpoints differ (" << ck_full.size() << " and " << ck_split.size()
                                   << " bytes)";
  const std::string last = last_frame(full);
  ASSERT_EQ(fs::path(last).filename(), "particles_000015.vtu"); // frames at 0, 0.02, ..., 0.30
  EXPECT_TRUE(read_bytes(last) == read_bytes(split + "/particles_000015.vtu")) << "last frames differ";
  // every other output too: all frames, the tables, the series files
  std::set<std::string> nf = names_in(full), ns = names_in(split);
  EXPECT_EQ(nf, ns);
  for (const auto& n : nf) {
    if (n == "summary.json" || n.ends_with(".log")) continue;
    EXPECT_TRUE(read_bytes(full + "/" + n) == read_bytes(split + "/" + n)) << n << " differs";
  }
  EXPECT_EQ(physics_of(full + "/summary.json"), physics_of(split + "/summary.json"));
  const nlohmann::json s = read_json(split + "/summary.json");
  EXPECT_TRUE(s["completed"].get<bool>());
  EXPECT_EQ(s["steps"].get<long>(), 15000); // 0.3 s / 2e-5 s
}

// A lone sphere resting on the tilting plate of the inclined-plane stand holds its contact in
// wall springs only, the rolling spring (epsd2) among them, and no particle pair. A checkpoint
// must keep that rolling spring too (it once kept it only when some particle pair had one, and
// the continued run then left the uninterrupted one; so did an MPI rank that took the sphere
// over). Stopped at 2 s on the plate tilting since 0.2 s, continued to 3 s: the same bytes.
TEST(Restart, LoneSphereOnAPlateKeepsItsWallRollingSpring) {
  TempDir dir;
  const std::string stand = kSource + "/studies/calibration/inclined-plane.yaml";
  auto args = [&](const std::string& out, const char* end) {
    return std::vector<std::string>{"run", stand, "--out", out, "--quiet", "--threads", "1", "--set",
                                    std::string("time.end=") + end};
  };
  const std::string full = dir.file("full"), split = dir.file("split");
  for (const auto& a : {args(full, "3 s"), args(split, "2 s")}) {
    const Result r = run(dir, a);
    ASSERT_EQ(r.code, 0) << describe(a, r);
  }
  auto c = args(split, "3 s");
  c.insert(c.end(), {"--restart", split + "/checkpoint.rbk"});
  const Result r = run(dir, c);
  ASSERT_EQ(r.code, 0) << describe(c, r);
  const Csv ts = read_csv(split + "/timeseries.csv");
  EXPECT_EQ(ts.num(ts.rows.size() - 1, "wall_contacts"), 1); // the sphere still rests on the plate
  EXPECT_TRUE(read_bytes(full + "/timeseries.csv") == read_bytes(split + "/timeseries.csv")) << "time series differ";
  EXPECT_TRUE(read_bytes(full + "/checkpoint.rbk") == read_bytes(split + "/checkpoint.rbk")) << "checkpoints differ";
}

TEST(Restart, CorruptTruncatedAndForeignFilesAreRefused) {
  TempDir dir;
  const std::string good = small_checkpoint(dir);
  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 100u);
  // header: 8 bytes magic, 4 bytes format, 8 bytes payload size; then payload and CRC-32
  struct Bad {
    const char* name;
    std::string data;
    const char* message;
  };
  std::string flip_mid = bytes, flip_crc = bytes, magic = bytes, format = bytes;
  flip_mid[bytes.size() / 2] = static_cast<char>(flip_mid[bytes.size() / 2] ^ 0x10);
  flip_crc[bytes.size() - 1] = static_cast<char>(flip_crc[bytes.size() - 1] ^ 0x01);
  magic[0] = 'X';
  format[8] = 9;
  const std::vector<Bad> cases = {
      {"flipped payload byte", flip_mid, ": checkpoint is corrupt (checksum mismatch)"},
      {"flipped checksum byte", flip_crc, ": checkpoint is corrupt (checksum mismatch)"},
      {"truncated", bytes.substr(0, bytes.size() - 100), ": checkpoint is truncated or has trailing bytes"},
      {"trailing byte", bytes + "x", ": checkpoint is truncated or has trailing bytes"},
      {"header only", bytes.substr(0, 10), ": not a rubble checkpoint"},
      {"empty", "", ": not a rubble checkpoint"},
      {"bad magic", magic, ": not a rubble checkpoint"},
      {"other format", format, ": checkpoint format 9 is not supported by this rubble (format 6)"},
  };
  // the run folder holds a good checkpoint; a refused restart must leave it alone
  const std::string out = dir.file("src");
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.name);
    const std::string f = dir.file("bad.rbk");
    write_bytes(f, b.data);
    const auto args = settling(out, "0.04 s", {"--restart", f});
    const Result r = run(dir, args);
    EXPECT_EQ(r.code, 2) << describe(args, r);
    EXPECT_NE(r.output.find(f + b.message), std::string::npos) << describe(args, r);
    EXPECT_TRUE(read_bytes(good) == bytes) << "the folder's checkpoint was changed";
  }
  const auto args = settling(out, "0.04 s", {"--restart", dir.file("missing.rbk")});
  const Result r = run(dir, args);
  EXPECT_EQ(r.code, 2) << describe(args, r);
  EXPECT_NE(r.output.find(dir.file("missing.rbk") + ": cannot open the checkpoint"), std::string::npos) << r.output;
}

TEST(Restart, CheckpointOfADifferentScenarioIsRefused) {
  TempDir dir;
  const std::string ck = small_checkpoint(dir);
  const std::string bytes = read_bytes(ck);
  // each change, and the part of the scenario the refusal must name
  const std::vector<std::pair<std::vector<std::string>, std::string>> changes = {
      {{"--set", "seed=7"}, "seed differs"},
      {{"--seed", "7"}, "seed differs"},
      {{"--set", "time.step=1e-5 s"}, "time.step differs"},
      // a changed material: the dolomite-dolomite pair with another restitution
      {{"--set", "interactions=[{materials: [dolomite, dolomite], restitution: 0.2, sliding_friction: 0.6, "
                 "rolling_friction: 0.4}]"},
       "materials and interactions differs"},
      {{"--set", "gravity=[0, 0, -9.8]"}, "gravity differs"},
      {{"--set", "feed.0.rate=41 t/h"}, "feed[0] ('"},
      {{"--set", "geometry.0.open=[top, xmin]"}, "geometry[0] ('"},
      {{"--set", "contact.rolling=epsd2"}, "contact (rolling, skin) differs"},
      {{"--set", "contact.limit_damping=true"}, "contact.limit_damping differs"},
      // breakage switched on: its parameters decide the trajectory too
      {{"--set", "breakage={model: tavares, min_fragment: 8 mm, materials: {dolomite: {preset: dolomite}}}"}, "breakage"},
  };
  for (const auto& [ch, names] : changes) {
    SCOPED_TRACE(ch.back());
    const auto args = settling(dir.file("src"), "0.04 s", [&] {
      std::vector<std::string> m{"--restart", ck};
      m.insert(m.end(), ch.begin(), ch.end());
      return m;
    }());
    const Result r = run(dir, args);
    EXPECT_EQ(r.code, 2) << describe(args, r);
    EXPECT_NE(r.output.find(ck + ": checkpoint was written by a different scenario: "), std::string::npos)
        << describe(args, r);
    EXPECT_NE(r.output.find(names), std::string::npos) << describe(args, r);
    EXPECT_TRUE(read_bytes(ck) == bytes);
  }
  // what does not change the trajectory may change: the end time and the outputs
  const auto ok = settling(dir.file("src"), "0.04 s",
                           {"--restart", ck, "--set", "output.every=0.005 s", "--set", "output.vtk=false"});
  const Result r = run(dir, ok);
  EXPECT_EQ(r.code, 0) << describe(ok, r);
  EXPECT_EQ(read_json(dir.file("src/summary.json"))["steps"].get<long>(), 2000);
}

// The example of issue 14: a checkpoint of a run with breakage, restarted with one Tavares
// parameter changed, is refused and the refusal names that material's breakage parameters.
TEST(Restart, ChangedBreakageParameterIsRefusedByName) {
  TempDir dir;
  const std::vector<std::string> brk{"--set", "breakage={model: tavares, min_fragment: 8 mm, materials: "
                                              "{dolomite: {preset: dolomite}, shale: {preset: shale}}}"};
  const auto first = settling(dir.file("src"), "0.02 s", brk);
  const Result r0 = run(dir, first);
  ASSERT_EQ(r0.code, 0) << describe(first, r0);
  const std::string ck = dir.file("src/checkpoint.rbk");
  auto again = settling(dir.file("src"), "0.04 s", brk);
  again.insert(again.end(), {"--restart", ck, "--set", "breakage.materials.dolomite.e_inf=5000 J/kg"});
  const Result r = run(dir, again);
  EXPECT_EQ(r.code, 2) << describe(again, r);
  EXPECT_NE(r.output.find("a different scenario: breakage.materials.dolomite differs"), std::string::npos)
      << describe(again, r);
  // the same breakage set-up restarts
  auto same = settling(dir.file("src"), "0.04 s", brk);
  same.insert(same.end(), {"--restart", ck});
  const Result r2 = run(dir, same);
  EXPECT_EQ(r2.code, 0) << describe(same, r2);
}

namespace {

/// Starts a long settling-box run (0.8 s, as shipped), waits until it is stepping (its first
/// timeseries.csv exists), sends `sig`, and returns the exit status.
int start_and_stop(const TempDir& dir, const std::string& out, int sig) {
  const auto args = settling(out, "0.8 s", {"--set", "output.every=0.01 s"});
  const pid_t pid = spawn(args, dir.file(fs::path(out).filename().string() + ".log"));
  const auto t0 = std::chrono::steady_clock::now();
  // the first output is at 0.01 s (500 steps of a few dozen particles): well under a second
  while (!fs::exists(out + "/timeseries.csv") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, sig);
  return wait_code(pid);
}

} // namespace

TEST(Signals, SigtermWritesACheckpointThatContinuesExactly) {
  TempDir dir;
  const std::string stopped = dir.file("stopped");
  ASSERT_EQ(start_and_stop(dir, stopped, SIGTERM), 130) << read_bytes(dir.file("stopped.log"));
  ASSERT_TRUE(fs::exists(stopped + "/checkpoint.rbk"));
  const nlohmann::json s = read_json(stopped + "/summary.json");
  EXPECT_FALSE(s["completed"].get<bool>());
  const double t_stop = s["time_s"].get<double>();
  // the whole run takes ~15 s of CPU: a stop after ~0.2 s of stepping lands near t = 0.05 s
  ASSERT_GT(t_stop, 0.0);
  ASSERT_LT(t_stop, 0.3) << "the run was not stopped early enough for this test";
  // continue to 0.3 s and compare with the same run made in one go
  const auto cont = settling(stopped, "0.3 s", {"--set", "output.every=0.01 s", "--restart", stopped + "/checkpoint.rbk"});
  const Result rc = run(dir, cont);
  ASSERT_EQ(rc.code, 0) << describe(cont, rc);
  const std::string straight = dir.file("straight");
  const auto st = settling(straight, "0.3 s", {"--set", "output.every=0.01 s"});
  const Result rs = run(dir, st);
  ASSERT_EQ(rs.code, 0) << describe(st, rs);
  EXPECT_TRUE(read_bytes(stopped + "/checkpoint.rbk") == read_bytes(straight + "/checkpoint.rbk"));
  EXPECT_TRUE(read_bytes(stopped + "/timeseries.csv") == read_bytes(straight + "/timeseries.csv"));
  EXPECT_TRUE(read_bytes(last_frame(stopped)) == read_bytes(last_frame(straight)));
  EXPECT_EQ(fs::path(last_frame(stopped)).filename(), "particles_000030.vtu");
  EXPECT_EQ(physics_of(stopped + "/summary.json"), physics_of(straight + "/summary.json"));
}

TEST(Signals, SigintStopsWithACheckpointToo) {
  TempDir dir;
  const std::string out = dir.file("int");
  ASSERT_EQ(start_and_stop(dir, out, SIGINT), 130) << read_bytes(dir.file("int.log"));
  ASSERT_TRUE(fs::exists(out + "/checkpoint.rbk"));
  const nlohmann::json s = read_json(out + "/summary.json");
  EXPECT_FALSE(s["completed"].get<bool>());
  EXPECT_LT(s["time_s"].get<double>(), 0.8);
  expect_mass_balance(out); // the tables written at the stop are consistent
}
