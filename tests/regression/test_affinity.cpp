// The program under OMP_PROC_BIND: its threads get one CPU each, not all the first one.
//
// rubble replaces itself once at start-up (exec, for glibc's huge-page tunable, main.cpp).
// GCC's OpenMP binds the initial thread to the first place as the library loads, and the exec
// kept that one-CPU mask: every thread of the new image then ran on CPU 0, so `--threads 2`
// ran at the speed of one (the 20k drum: 1.33e7 PS/s with and without the second thread).
// OMP_DISPLAY_AFFINITY makes the library print each thread's CPU set when a parallel region
// starts; the test counts the distinct sets of the first team.
#include <sched.h>

#include <cstdlib>
#include <regex>
#include <set>

#include "regression_support.hpp"

namespace rubble::regression {
namespace {

/// Sets an environment variable for the test's children; restores the old value at the end.
class ScopedEnv {
public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) ::setenv(name_.c_str(), old_.c_str(), 1);
    else ::unsetenv(name_.c_str());
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
  std::string name_, old_;
  bool had_ = false;
};

TEST(Affinity, TwoThreadsUnderProcBindGetTwoCpus) {
  cpu_set_t mine;
  ASSERT_EQ(::sched_getaffinity(0, sizeof mine, &mine), 0);
  if (CPU_COUNT(&mine) < 2) GTEST_SKIP() << "this process may use one CPU only";
  TempDir dir;
  const ScopedEnv bind("OMP_PROC_BIND", "true");
  const ScopedEnv show("OMP_DISPLAY_AFFINITY", "true");
  const ScopedEnv format("OMP_AFFINITY_FORMAT", "rubble-thread %n cpus %A");
  const std::vector<std::string> args{"demo", "--time", "0.002", "--threads", "2", "--out", dir.file("demo")};
  const Result r = run(dir, args);
  ASSERT_EQ(r.code, 0) << describe(args, r);
  // the first team's lines: thread 0 and thread 1, each with its CPU set
  std::map<int, std::string> cpus;
  const std::regex line(R"(rubble-thread (\d+) cpus (\S+))");
  for (std::sregex_iterator m(r.output.begin(), r.output.end(), line), e; m != e; ++m)
    cpus.emplace(std::stoi((*m)[1]), (*m)[2]);
  ASSERT_EQ(cpus.size(), 2u) << describe(args, r);
  // one place each: two different CPU sets (before the fix both read "0")
  EXPECT_NE(cpus[0], cpus[1]) << describe(args, r);
}

} // namespace
} // namespace rubble::regression
