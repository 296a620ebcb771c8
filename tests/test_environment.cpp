// Linked into both test executables: every test starts at one OpenMP thread (restored before
// each test), whatever OMP_NUM_THREADS says, so that ctest -j2 on 2 cores does not
// oversubscribe. Tests that check thread independence set 1 and 2 threads explicitly
// (test::ScopedThreads).
#include <gtest/gtest.h>

#include "rubble/core/threads.hpp"

namespace {

class OneThreadPerTest : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override { rubble::threads::set_team_size(1); }
};

const bool kRegistered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new OneThreadPerTest);
  return true;
}();

} // namespace
