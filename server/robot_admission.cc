#include "server/robot_admission.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "objmem/status_conversion.h"

namespace objmem::server {
namespace {

// The weight of the newest call in a robot's mean call time.
constexpr double kMeanWeight = 0.05;

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(
      std::max<int64_t>(1, static_cast<int64_t>(std::ceil(seconds * 1e3))));
}

}  // namespace

absl::Status ValidateCallLimits(const storage::CallLimits& limits) {
  if (limits.max_calls_in_flight &&
      (*limits.max_calls_in_flight < 0 ||
       *limits.max_calls_in_flight > kMaxCallsInFlightLimit)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_calls_in_flight must be 0 (no limit) to ", kMaxCallsInFlightLimit,
        "; got ", *limits.max_calls_in_flight));
  }
  if (limits.max_calls_per_second &&
      !(*limits.max_calls_per_second >= 0 &&
        *limits.max_calls_per_second <= kMaxCallsPerSecondLimit)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_calls_per_second must be 0 (no limit) to ",
        absl::StrFormat("%.15g", kMaxCallsPerSecondLimit), "; got ",
        absl::StrFormat("%.15g", *limits.max_calls_per_second)));
  }
  return absl::OkStatus();
}

AdmissionOptions AdmissionOptions::ForThisMachine() {
  AdmissionOptions options;
  options.recognition_slots =
      8 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return options;
}

RobotAdmission::RobotAdmission(AdmissionOptions options,
                               std::function<Clock::time_point()> now)
    : options_(options), now_(std::move(now)) {}

RobotAdmission::Ticket& RobotAdmission::Ticket::operator=(
    Ticket&& other) noexcept {
  if (this != &other) {
    Release();
    admission_ = std::exchange(other.admission_, nullptr);
    robot_ = std::move(other.robot_);
    admitted_ = other.admitted_;
  }
  return *this;
}

void RobotAdmission::Ticket::Release() {
  if (admission_ == nullptr) return;
  std::exchange(admission_, nullptr)->Finish(robot_, admitted_);
}

absl::StatusOr<RobotAdmission::Ticket> RobotAdmission::Admit(
    const std::string& robot, const storage::CallLimits& limits) {
  const int max_in_flight =
      limits.max_calls_in_flight.value_or(options_.max_in_flight);
  const double max_rate =
      limits.max_calls_per_second.value_or(options_.max_rate);
  // Where a refusal's limit comes from, as an operator would change it.
  const auto source = [](bool token, const char* field, const char* flag) {
    return token ? absl::StrCat("its token's ", field)
                 : absl::StrCat("--", flag);
  };
  const Clock::time_point now = now_();
  std::lock_guard lock(mutex_);
  if (robots_.size() >= kMaxRobotsKept && !robots_.contains(robot)) {
    for (auto it = robots_.begin(); it != robots_.end();) {
      if (it->second.in_flight > 0) {
        ++it;
        continue;
      }
      folded_admitted_ += it->second.admitted;
      folded_refused_ += it->second.refused;
      it = robots_.erase(it);
    }
  }
  const double burst = std::max(1.0, max_rate);
  auto [it, added] = robots_.try_emplace(robot);
  Robot& r = it->second;
  if (added) {
    r.tokens = burst;
    r.refilled = now;
  }
  if (max_in_flight > 0 && r.in_flight >= max_in_flight) {
    ++r.refused;
    return WithRetryPushback(
        absl::ResourceExhaustedError(
            absl::StrCat("robot ", robot, " has ", r.in_flight,
                         " calls in the server, its limit (",
                         source(limits.max_calls_in_flight.has_value(),
                                "max_calls_in_flight", "max-calls-in-flight"),
                         " ", max_in_flight, "); retry when one has ended")),
        Milliseconds(r.mean_call_seconds));
  }
  if (max_rate > 0) {
    r.tokens = std::min(
        burst,
        r.tokens +
            max_rate * std::chrono::duration<double>(now - r.refilled).count());
    r.refilled = now;
    if (r.tokens < 1) {
      ++r.refused;
      return WithRetryPushback(
          absl::ResourceExhaustedError(absl::StrCat(
              "robot ", robot, " is over its rate of ", max_rate,
              " calls a second (",
              source(limits.max_calls_per_second.has_value(),
                     "max_calls_per_second", "max-calls-per-second"),
              ")")),
          Milliseconds((1 - r.tokens) / max_rate));
    }
    r.tokens -= 1;
  }
  ++r.in_flight;
  ++r.admitted;
  return Ticket(this, robot, now);
}

void RobotAdmission::Finish(const std::string& robot,
                            Clock::time_point admitted) {
  const double seconds =
      std::chrono::duration<double>(now_() - admitted).count();
  std::lock_guard lock(mutex_);
  auto it = robots_.find(robot);
  if (it == robots_.end()) return;  // folded while a call was in flight
  Robot& r = it->second;
  --r.in_flight;
  r.mean_call_seconds =
      r.mean_call_seconds == 0
          ? seconds
          : (1 - kMeanWeight) * r.mean_call_seconds + kMeanWeight * seconds;
}

std::string RobotAdmission::Render() const {
  struct Line {
    std::string robot;
    uint64_t admitted, refused;
    int in_flight;
  };
  std::vector<Line> lines;
  Line other{"other", 0, 0, 0};
  {
    std::lock_guard lock(mutex_);
    other.admitted = folded_admitted_;
    other.refused = folded_refused_;
    for (const auto& [robot, r] : robots_) {
      lines.push_back({robot, r.admitted, r.refused, r.in_flight});
    }
  }
  std::sort(lines.begin(), lines.end(), [](const Line& a, const Line& b) {
    return a.admitted + a.refused != b.admitted + b.refused
               ? a.admitted + a.refused > b.admitted + b.refused
               : a.robot < b.robot;
  });
  const size_t named = std::min(
      lines.size(), static_cast<size_t>(std::max(0, options_.metrics_robots)));
  for (size_t i = named; i < lines.size(); ++i) {
    other.admitted += lines[i].admitted;
    other.refused += lines[i].refused;
    other.in_flight += lines[i].in_flight;
  }
  lines.resize(named);
  lines.push_back(other);
  std::string out =
      "# HELP objmem_robot_calls_total Calls by robot (the busiest, the rest "
      "as other), admitted or refused over the robot's share.\n"
      "# TYPE objmem_robot_calls_total counter\n";
  for (const Line& line : lines) {
    absl::StrAppend(&out, "objmem_robot_calls_total{robot=\"", line.robot,
                    "\",result=\"admitted\"} ", line.admitted, "\n",
                    "objmem_robot_calls_total{robot=\"", line.robot,
                    "\",result=\"refused\"} ", line.refused, "\n");
  }
  absl::StrAppend(&out,
                  "# HELP objmem_robot_calls_in_flight Calls in the server, "
                  "by robot.\n# TYPE objmem_robot_calls_in_flight gauge\n");
  for (const Line& line : lines) {
    absl::StrAppend(&out, "objmem_robot_calls_in_flight{robot=\"", line.robot,
                    "\"} ", line.in_flight, "\n");
  }
  return out;
}

}  // namespace objmem::server
