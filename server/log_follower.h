#ifndef OBJMEM_SERVER_LOG_FOLLOWER_H_
#define OBJMEM_SERVER_LOG_FOLLOWER_H_

#include <atomic>
#include <chrono>
#include <thread>

#include "server/write_pipeline.h"
#include "storage/memory_store.h"

namespace objmem::server {

// Keeps a replica's memory in step with what other replicas commit: a
// thread of its own waits for the store's word of a change
// (MemoryStore::WaitForChange: PostgreSQL's NOTIFY) and asks the pipeline
// to catch up (WritePipeline::CatchUp, which runs on the pipeline's
// thread). It also catches up once every `poll` without a word, so a lost
// notification delays a change by `poll` at most; while the store cannot be
// reached it retries, logging once.
//
// Thread-safe. The store's WaitForChange is called from this thread only,
// as MemoryStore requires.
class LogFollower {
 public:
  struct Options {
    // The longest single wait: Stop returns within about this long.
    std::chrono::milliseconds wait{100};
    std::chrono::milliseconds poll{1000};
  };

  // Starts following at once.
  LogFollower(storage::MemoryStore& store, WritePipeline& pipeline,
              Options options);
  // Stops.
  ~LogFollower();
  LogFollower(const LogFollower&) = delete;
  LogFollower& operator=(const LogFollower&) = delete;

  // Returns once the thread has ended; the pipeline is not called after.
  void Stop();

 private:
  void Run();

  storage::MemoryStore& store_;
  WritePipeline& pipeline_;
  const Options options_;
  std::atomic<bool> following_{true};
  std::thread thread_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_LOG_FOLLOWER_H_
