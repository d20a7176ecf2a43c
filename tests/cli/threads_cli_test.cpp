// Seeded runs repeat whatever the thread count and however they are launched: `evorec
// recognize` and `evorec detect` with --threads 1, 2 and 3 and the throughput mode give the same
// JSON but the timings and the device line (which names the thread count).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {

nlohmann::json Comparable(const Proc& p) {
  EXPECT_EQ(p.code, 0) << p.err;
  nlohmann::json j = nlohmann::json::parse(p.code == 0 ? p.out : "{}");
  j.erase("timing_ms");
  if (j.contains("backend")) j["backend"].erase("device");
  return j;
}

class Threads : public CliTest {};

TEST_F(Threads, RecognizeGivesTheSameResultWithOneTwoAndThreeThreads) {
  // The refinement at its defaults: multi-start, covering starts, view check.
  const nlohmann::json one = Comparable(Exec(RecognizeArgs(in_->target, {"--threads", "1"})));
  ASSERT_FALSE(one.empty());
  for (const char* threads : {"2", "3"})
    EXPECT_EQ(Comparable(Exec(RecognizeArgs(in_->target, {"--threads", threads}))), one)
        << threads << " threads";
  // The throughput mode, on threads, gives each target the same result too.
  const Proc many =
      Exec(RecognizeArgs(in_->target, {"--threads", "2", "--out", tmp_ + "/results"}));
  ASSERT_EQ(many.code, 0) << many.err;
  Proc written;
  written.code = 0;
  written.out = ReadAll(tmp_ + "/results/target.json");
  EXPECT_EQ(Comparable(written), one);
}

TEST_F(Threads, RecognizeRefusesANegativeThreadCount) {
  EXPECT_ONE_ERROR(Exec(RecognizeArgs(in_->target, {"--threads", "-1"})), 64, "--threads");
}

TEST_F(Threads, DetectGivesTheSameResultWithOneAndTwoThreads) {
  auto detect = [&](const char* threads) {
    return Comparable(Exec({EvorecBin(), "detect", "--models", in_->db, "--scene", in_->target,
                            "--backend", "cpu", "--seed", "3", "--threads", threads}));
  };
  const nlohmann::json one = detect("1");
  ASSERT_FALSE(one.value("detections", nlohmann::json::array()).empty()) << one.dump();
  EXPECT_EQ(detect("2"), one);
}

}  // namespace
}  // namespace evorec::clitest
