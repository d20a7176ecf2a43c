// --time-budget-ms honoured (bad-inputs.md case 33, fault F9): the wall time after loading stays
// within the budget + 10 % + 100 ms, whatever the search sizes, with the best result so far and
// status "timeout". The JSON's timing_ms (total - load) is the run's own clock; of the time past
// the budget, what a loaded machine kept its main thread waiting for a CPU does not count.
#include <cstdio>

#include "cli_fixture.h"

// Under AddressSanitizer one detect generation takes seconds (it polls the deadline between
// generations), so there only the 1 ms case runs; the release suite checks every budget.
#if defined(__SANITIZE_ADDRESS__)
#define EVOREC_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define EVOREC_UNDER_ASAN 1
#endif
#endif
#ifndef EVOREC_UNDER_ASAN
#define EVOREC_UNDER_ASAN 0
#endif

namespace evorec::clitest {
namespace {

class Budget : public CliTest {
 protected:
  // Runs and checks the bound; returns the result JSON.
  nlohmann::json Within(const std::vector<std::string>& argv, double budget_ms, bool need_result = true,
                        bool may_finish = false) {
    RunOptions o;
    o.timeout_s = 120;
    const Proc p = Exec(argv, o);
    EXPECT_EQ(p.code, 0) << p.err;
    if (p.code != 0) return {};
    const nlohmann::json j = nlohmann::json::parse(p.out);
    const double after_load = j["timing_ms"]["total"].get<double>() - j["timing_ms"]["load"].get<double>();
    // Past the deadline, the time the machine withheld is not the run's: while its main thread
    // sat runnable with no CPU free (at load 13-15 on two cores that alone broke the bound).
    const double late_ms = after_load - budget_ms;
    const double starved_ms = late_ms > 0 ? 1000.0 * p.StarvedInLast(late_ms / 1000.0) : 0.0;
    EXPECT_LE(late_ms - starved_ms, budget_ms * 0.1 + 100.0)
        << "budget " << budget_ms << " ms, " << starved_ms
        << " ms of the overrun waiting for a CPU: " << j["timing_ms"].dump();
    std::fprintf(stderr,
                 "budget %.0f ms: %.0f ms after loading, %.0f ms past it waiting for a CPU\n",
                 budget_ms, after_load, starved_ms);
    if (may_finish) {
      EXPECT_TRUE(j["status"] == "timeout" || j["status"] == "ok") << j["status"];
    } else {
      EXPECT_EQ(j["status"], "timeout") << j["timing_ms"].dump();
    }
    if (need_result) {
      EXPECT_FALSE(j["detections"].empty());
    }
    return j;
  }
};

TEST_F(Budget, Case33RecognizeStopsWithinTheBudgetAtEveryStage) {
  // Search sizes that would run for minutes, the multi-start, the covering and the view check on:
  // each stage must poll the one deadline.
  // How far the search gets (the distance fields come first) depends on the machine's load, so
  // only the bound, the status and the presence of a result are checked.
  for (double budget : {1.0, 300.0, 1500.0})
    Within(RecognizeArgs(in_->target, {"--time-budget-ms", std::to_string(budget), "--generations",
                                       "100000", "--particles", "64", "--max-points", "4000",
                                       "--search-points", "1000", "--multistart-step", "5"}),
           budget);
}

TEST_F(Budget, Case33DetectStopsWithinTheBudget) {
  // At 1 ms no round starts, so "the best so far" is no detection (exit 0, status timeout);
  // with more, what the scene's distance field and the swarms reach depends on the machine, and
  // the swarms may stagnate (end early, status ok) before the budget.
  const std::vector<double> budgets =
      EVOREC_UNDER_ASAN ? std::vector<double>{1.0} : std::vector<double>{1.0, 500.0, 1500.0};
  for (double budget : budgets)
    Within({EvorecBin(), "detect", "--models", in_->db, "--scene", in_->target, "--backend", "cpu",
            "--time-budget-ms", std::to_string(budget), "--generations", "100000"},
           budget, false, budget > 1.0);
}

}  // namespace
}  // namespace evorec::clitest
