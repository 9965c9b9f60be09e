#ifndef OBJMEM_SERVER_ROBOT_ADMISSION_H_
#define OBJMEM_SERVER_ROBOT_ADMISSION_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

#include "absl/status/statusor.h"
#include "storage/token_store.h"

namespace objmem::server {

// The largest per-robot limits a flag or a token may set.
inline constexpr int kMaxCallsInFlightLimit = 100'000;
inline constexpr double kMaxCallsPerSecondLimit = 1e6;

// InvalidArgument, naming the field and its range, unless a token's limits
// lie within [0, the largest above].
absl::Status ValidateCallLimits(const storage::CallLimits& limits);

// How much of the server one robot may hold at once (server flags; a
// token's storage::CallLimits stand in for them for its calls).
struct AdmissionOptions {
  // A robot's calls in the server at once, running or waiting their turn
  // (FairQueue); 0: no limit. 128: twice a 64-way burst, so a robot that
  // pipelines its calls is not refused, while what its backlog holds stays
  // bounded (128 views' clouds, about 3 MB).
  int max_in_flight = 128;
  // Calls a second one robot may start, on average (a token bucket of a
  // second's worth, at least one); 0: no limit.
  double max_rate = 0;
  // Robots named in /metrics (the busiest); the others are summed as
  // robot="other", so the series stay few however many robots come.
  int metrics_robots = 10;
  // Calls describing or searching at once, server-wide (Recognize, Teach
  // and Correct with a cloud, RecognizeScene, TrackFrame); the rest wait
  // their robot's turn (FairQueue). By default eight a core (ForThisMachine):
  // a waiting call starts after a hand-off to another thread, and at two a
  // core those hand-offs cost a quarter of the throughput beside a 64-way
  // flood, at eight a core none (BENCHMARKS.md, "Issue 45 §2").
  int recognition_slots = 16;

  // The defaults, with recognition_slots from this machine's cores.
  static AdmissionOptions ForThisMachine();
};

// Each robot's share of the server: a call is admitted while its robot has
// fewer than max_in_flight calls in the server and a token in its bucket
// (each the call's token's own limit where it sets one, else the flag's),
// and refused otherwise with ResourceExhausted naming the robot and the
// limit, carrying the wait before a retry may pass (WithRetryPushback):
// for the rate, until the next token; for calls in flight, the robot's
// mean call time, the soonest one of its calls is likely to end. What it
// counts per robot (admitted, refused, in flight) is in Render's lines.
//
// Thread-safe. A Ticket must be released (or destroyed) once its call ends.
class RobotAdmission {
 public:
  using Clock = std::chrono::steady_clock;

  explicit RobotAdmission(AdmissionOptions options,
                          std::function<Clock::time_point()> now = Clock::now);
  RobotAdmission(const RobotAdmission&) = delete;
  RobotAdmission& operator=(const RobotAdmission&) = delete;

  // One admitted call: it holds one of its robot's slots until destroyed.
  class Ticket {
   public:
    Ticket() = default;
    Ticket(Ticket&& other) noexcept { *this = std::move(other); }
    Ticket& operator=(Ticket&& other) noexcept;
    ~Ticket() { Release(); }
    // Frees the slot now (once; later calls do nothing).
    void Release();

   private:
    friend class RobotAdmission;
    Ticket(RobotAdmission* admission, std::string robot, Clock::time_point at)
        : admission_(admission), robot_(std::move(robot)), admitted_(at) {}
    RobotAdmission* admission_ = nullptr;
    std::string robot_;
    Clock::time_point admitted_;
  };

  // `limits`: the call's token's own, in place of the options' (a robot's
  // bucket refills at the rate of the call that takes from it).
  absl::StatusOr<Ticket> Admit(const std::string& robot,
                               const storage::CallLimits& limits = {});

  // objmem_robot_calls_total{robot,result} (admitted, refused) and
  // objmem_robot_calls_in_flight{robot}, for the busiest metrics_robots
  // robots and "other".
  std::string Render() const;

  const AdmissionOptions& options() const { return options_; }

 private:
  struct Robot {
    int in_flight = 0;
    double tokens = 0;
    Clock::time_point refilled;
    double mean_call_seconds = 0;  // exponentially weighted
    uint64_t admitted = 0;
    uint64_t refused = 0;
  };
  void Finish(const std::string& robot, Clock::time_point admitted);

  // Robots kept at most; beyond, the idle ones (no call in flight) are
  // folded into the "other" counts, so that robot ids made up by callers
  // (with auth off) cannot grow the map without end.
  static constexpr size_t kMaxRobotsKept = 4096;

  const AdmissionOptions options_;
  const std::function<Clock::time_point()> now_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Robot> robots_;
  uint64_t folded_admitted_ = 0;
  uint64_t folded_refused_ = 0;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_ROBOT_ADMISSION_H_
