// One wall-clock deadline for a whole run (--time-budget-ms), polled by every stage: the search,
// the refinement, the covering and the view check each stop with the best result so far.
#pragma once
#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

namespace evorec {

/// Milliseconds of wall time since `t0` (the stage timings of the result JSON).
inline double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  /// No deadline.
  Deadline() = default;
  /// `budget_ms` from now; <= 0 means none.
  explicit Deadline(double budget_ms) : start_(Clock::now()), budget_ms_(budget_ms) {}

  bool active() const { return budget_ms_ > 0; }
  bool Passed() const { return active() && ElapsedMs() >= budget_ms_; }
  /// Milliseconds left (at least 1e-3 while active, so it still reads as a budget); 0 when none.
  double RemainingMs() const { return active() ? std::max(budget_ms_ - ElapsedMs(), 1e-3) : 0.0; }
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }

 private:
  Clock::time_point start_ = Clock::now();
  double budget_ms_ = 0.0;
};

/// The deadline of the current run, for code far from the caller that polls it like
/// Interrupted() (a distance-field build, a CPU fitness batch). None unless the command sets it.
inline Deadline& RunDeadline() {
  static Deadline run;
  return run;
}
inline void SetRunDeadline(const Deadline& d) { RunDeadline() = d; }
inline bool RunDeadlinePassed() { return RunDeadline().Passed(); }

/// Sets the run's deadline for one scope (a stage), restoring the previous one after it.
class ScopedRunDeadline {
 public:
  explicit ScopedRunDeadline(const Deadline& d) : saved_(RunDeadline()) { RunDeadline() = d; }
  ~ScopedRunDeadline() { RunDeadline() = saved_; }
  ScopedRunDeadline(const ScopedRunDeadline&) = delete;
  ScopedRunDeadline& operator=(const ScopedRunDeadline&) = delete;

 private:
  Deadline saved_;
};

/// Thrown where work that must be whole (a distance field) was cut by the run's deadline; the
/// caller falls back to what it has (status timeout).
struct DeadlinePassed : std::runtime_error {
  DeadlinePassed() : std::runtime_error("the time budget ran out") {}
};

}  // namespace evorec
