// RobotAdmission with a test's clock: a robot's calls in flight and its
// rate are bounded, each refusal names the robot and the limit and says
// how long to wait, other robots pass meanwhile, and the per-robot counts
// stay a bounded set of series.
#include "server/robot_admission.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "objmem/status_conversion.h"

namespace objmem::server {
namespace {

using Clock = RobotAdmission::Clock;
using std::chrono::milliseconds;

TEST(RobotAdmissionTest, CallsInFlightAreBoundedPerRobot) {
  Clock::time_point now = Clock::now();
  RobotAdmission admission(AdmissionOptions{.max_in_flight = 2},
                           [&now] { return now; });
  absl::StatusOr<RobotAdmission::Ticket> first = admission.Admit("busy");
  absl::StatusOr<RobotAdmission::Ticket> second = admission.Admit("busy");
  ASSERT_TRUE(first.ok() && second.ok());
  now += milliseconds(30);
  first->Release();  // its robot's mean call: 30 ms
  first = admission.Admit("busy");
  ASSERT_TRUE(first.ok()) << first.status();

  absl::StatusOr<RobotAdmission::Ticket> third = admission.Admit("busy");
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(third.status().message().find("robot busy has 2 calls"),
            std::string::npos)
      << third.status();
  EXPECT_NE(third.status().message().find("--max-calls-in-flight 2"),
            std::string::npos)
      << third.status();
  EXPECT_EQ(RetryPushback(third.status()), milliseconds(30));
  // Another robot is not held back by this one's calls.
  EXPECT_TRUE(admission.Admit("polite").ok());
  // A ticket moved or destroyed frees its slot once.
  RobotAdmission::Ticket moved = *std::move(second);
  { RobotAdmission::Ticket gone = std::move(moved); }
  EXPECT_TRUE(admission.Admit("busy").ok());
}

TEST(RobotAdmissionTest, TheRateIsATokenBucketOfASecond) {
  Clock::time_point now = Clock::now();
  RobotAdmission admission(AdmissionOptions{.max_rate = 10},
                           [&now] { return now; });
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(admission.Admit("busy").ok()) << i;  // a second's burst
  }
  absl::StatusOr<RobotAdmission::Ticket> over = admission.Admit("busy");
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(over.status().message().find("rate of 10 calls a second"),
            std::string::npos)
      << over.status();
  EXPECT_EQ(RetryPushback(over.status()), milliseconds(100));
  EXPECT_TRUE(admission.Admit("polite").ok());
  now += milliseconds(100);  // one token back
  EXPECT_TRUE(admission.Admit("busy").ok());
  EXPECT_FALSE(admission.Admit("busy").ok());
}

// A token's own limits stand in for the flags for its calls, and a refusal
// names them as the token's, so the operator knows which to change.
TEST(RobotAdmissionTest, ATokensLimitsStandInForTheFlags) {
  Clock::time_point now = Clock::now();
  RobotAdmission admission(AdmissionOptions{.max_in_flight = 2, .max_rate = 0},
                           [&now] { return now; });
  const storage::CallLimits one_at_a_time{.max_calls_in_flight = 1};
  absl::StatusOr<RobotAdmission::Ticket> first =
      admission.Admit("arm", one_at_a_time);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<RobotAdmission::Ticket> second =
      admission.Admit("arm", one_at_a_time);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(second.status().message().find("its token's max_calls_in_flight 1"),
            std::string::npos)
      << second.status();
  // A token with no limit of its own (0) lifts the flag's.
  std::vector<RobotAdmission::Ticket> unbounded;
  for (int i = 0; i < 10; ++i) {
    absl::StatusOr<RobotAdmission::Ticket> ticket =
        admission.Admit("cam", {.max_calls_in_flight = 0});
    ASSERT_TRUE(ticket.ok()) << i << ": " << ticket.status();
    unbounded.push_back(*std::move(ticket));
  }
  // A rate where the flags set none.
  const storage::CallLimits five{.max_calls_per_second = 5};
  for (int i = 0; i < 5; ++i) {
    absl::StatusOr<RobotAdmission::Ticket> ticket =
        admission.Admit("eye", five);
    ASSERT_TRUE(ticket.ok()) << i;
  }
  absl::StatusOr<RobotAdmission::Ticket> over = admission.Admit("eye", five);
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(over.status().message().find(
                "rate of 5 calls a second (its token's max_calls_per_second)"),
            std::string::npos)
      << over.status();
  EXPECT_EQ(RetryPushback(over.status()), milliseconds(200));
}

TEST(RobotAdmissionTest, TheLimitsRangesAreNamed) {
  EXPECT_TRUE(ValidateCallLimits({}).ok());
  EXPECT_TRUE(
      ValidateCallLimits({.max_calls_in_flight = 0, .max_calls_per_second = 0})
          .ok());
  const absl::Status many =
      ValidateCallLimits({.max_calls_in_flight = kMaxCallsInFlightLimit + 1});
  EXPECT_EQ(many.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(many.message().find("max_calls_in_flight must be 0 (no limit) to "
                                "100000; got 100001"),
            std::string::npos)
      << many;
  for (const double rate : {-1.0, 2e6, std::nan("")}) {
    const absl::Status bad = ValidateCallLimits({.max_calls_per_second = rate});
    EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument) << rate;
    EXPECT_NE(bad.message().find("max_calls_per_second must be 0 (no limit)"),
              std::string::npos)
        << bad;
  }
}

TEST(RobotAdmissionTest, ZeroIsNoLimit) {
  RobotAdmission admission(AdmissionOptions{.max_in_flight = 0, .max_rate = 0});
  std::vector<RobotAdmission::Ticket> tickets;
  for (int i = 0; i < 1000; ++i) {
    absl::StatusOr<RobotAdmission::Ticket> ticket = admission.Admit("one");
    ASSERT_TRUE(ticket.ok()) << i;
    tickets.push_back(*std::move(ticket));
  }
}

TEST(RobotAdmissionTest, TheBusiestRobotsAreNamedAndTheRestSummed) {
  RobotAdmission admission(
      AdmissionOptions{.max_in_flight = 1, .metrics_robots = 2});
  std::vector<RobotAdmission::Ticket> held;
  for (const auto& [robot, calls] :
       {std::pair{"a", 5}, {"b", 3}, {"c", 2}, {"d", 1}}) {
    for (int i = 0; i < calls; ++i) {
      absl::StatusOr<RobotAdmission::Ticket> ticket = admission.Admit(robot);
      if (ticket.ok()) held.push_back(*std::move(ticket));
    }
  }
  const std::string text = admission.Render();
  EXPECT_NE(
      text.find("objmem_robot_calls_total{robot=\"a\",result=\"admitted\"} 1"),
      std::string::npos)
      << text;
  EXPECT_NE(
      text.find("objmem_robot_calls_total{robot=\"a\",result=\"refused\"} 4"),
      std::string::npos)
      << text;
  EXPECT_NE(
      text.find("objmem_robot_calls_total{robot=\"b\",result=\"refused\"} 2"),
      std::string::npos)
      << text;
  // c and d: 2 admitted (one each), 1 refused, 2 in flight.
  EXPECT_NE(
      text.find(
          "objmem_robot_calls_total{robot=\"other\",result=\"admitted\"} 2"),
      std::string::npos)
      << text;
  EXPECT_NE(
      text.find(
          "objmem_robot_calls_total{robot=\"other\",result=\"refused\"} 1"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("objmem_robot_calls_in_flight{robot=\"other\"} 2"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("robot=\"c\""), std::string::npos) << text;
}

}  // namespace
}  // namespace objmem::server
