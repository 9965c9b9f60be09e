#include "server/log_follower.h"

#include <spdlog/spdlog.h>

#include <string>

namespace objmem::server {

LogFollower::LogFollower(storage::MemoryStore& store, WritePipeline& pipeline,
                         Options options)
    : store_(store),
      pipeline_(pipeline),
      options_(options),
      thread_([this] { Run(); }) {}

LogFollower::~LogFollower() { Stop(); }

void LogFollower::Stop() {
  following_ = false;
  if (thread_.joinable()) thread_.join();
}

void LogFollower::Run() {
  using std::chrono::steady_clock;
  auto last_catch_up = steady_clock::now();
  bool reported = false;
  while (following_) {
    absl::StatusOr<bool> woken = store_.WaitForChange(options_.wait);
    if (!woken.ok()) {
      if (!reported) {
        spdlog::warn("lost touch with the store's change log (retrying): {}",
                     std::string(woken.status().message()));
        reported = true;
      }
      std::this_thread::sleep_for(options_.wait);
      continue;
    }
    if (reported) spdlog::info("back in touch with the store's change log");
    reported = false;
    if (*woken || steady_clock::now() - last_catch_up >= options_.poll) {
      pipeline_.CatchUp();
      last_catch_up = steady_clock::now();
    }
  }
}

}  // namespace objmem::server
