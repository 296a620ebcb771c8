#pragma once
/// \file
/// The thread count of a run that may share its machine (issue 11, item 4).
///
/// With another busy process on the cores, a run's OpenMP threads wait at every barrier for
/// a thread the system has descheduled, and libgomp's spinning waits take time from both: on
/// the 2-core machine, `bed_10k` ran at 3.5e6 particle-steps/s with 2 threads beside two busy
/// processes against 4.4-5.8e6 with 1. The wait policy cannot be changed once libgomp has
/// loaded, so rubble measures instead: the governor runs a short window (0.5 s of wall time)
/// with the other choice now and then (15 s after a change, the interval doubling to at most
/// 120 s while the choice stands; at once when the current rate falls below 80 % of what the
/// other choice last gave) and keeps whichever gave more particle-steps per second. Results
/// do not depend on the thread count (the force sums have a fixed order), so switching never
/// changes them. The cost is the exploring windows at the slower count: one of
/// 0.5 s every 15 s at first (3 %), every 120 s in a steady state (0.4 %).
///
/// The governor only decides; the caller sets the count (threads::set_team_size). The clock is
/// passed in, so the decisions are tested without one.
#include <algorithm>

namespace rubble {

class ThreadGovernor {
public:
  /// `max_threads` <= 1: nothing to choose (threads() stays at it).
  explicit ThreadGovernor(int max_threads, double window_s = 0.5, double period_s = 15.0, double max_period_s = 120.0)
      : max_(std::max(1, max_threads)), current_(max_), window_(window_s), period0_(period_s), period_(period_s),
        max_period_(max_period_s) {}

  /// After a step: `work` particle-steps done in it, `now` the wall clock [s]. Returns the
  /// thread count for the next step.
  int after_step(double work, double now) {
    if (max_ <= 1) return current_;
    if (start_ < 0) { // the first call starts the first window
      start_ = now;
      next_explore_ = now + period_;
      return current_;
    }
    work_ += work;
    const double elapsed = now - start_;
    if (elapsed < window_) return current_;
    const double rate = work_ / elapsed;
    rate_of(current_) = rate;
    work_ = 0;
    start_ = now;
    const int other = current_ == max_ ? 1 : max_;
    if (exploring_) {
      // the window at the other choice is done: keep the faster of the two
      exploring_ = false;
      const int chosen = rate_of(max_) >= rate_of(1) ? max_ : 1;
      // the same choice again: look less often; a change: look again soon
      period_ = chosen == before_ ? std::min(2 * period_, max_period_) : period0_;
      current_ = chosen;
      next_explore_ = now + period_;
      ++decisions_;
      return current_;
    }
    const bool fell = rate_of(other) > 0 && rate < 0.8 * rate_of(other);
    if (now >= next_explore_ || rate_of(other) == 0 || fell) {
      if (fell) period_ = period0_;
      exploring_ = true;
      before_ = current_;
      current_ = other;
    }
    return current_;
  }

  [[nodiscard]] int threads() const { return current_; }
  [[nodiscard]] int max_threads() const { return max_; }
  /// The last measured rates [particle-steps/s] at the full count and at one thread (0: none yet).
  [[nodiscard]] double rate_full() const { return rate_max_; }
  [[nodiscard]] double rate_one() const { return rate_one_; }
  /// Choices made after an exploring window.
  [[nodiscard]] int decisions() const { return decisions_; }

private:
  double& rate_of(int t) { return t == max_ ? rate_max_ : rate_one_; }

  int max_, current_;
  double window_, period0_, period_, max_period_;
  int before_ = 0; ///< the count before an exploring window
  double start_ = -1, work_ = 0, next_explore_ = 0;
  double rate_max_ = 0, rate_one_ = 0;
  bool exploring_ = false;
  int decisions_ = 0;
};

} // namespace rubble
