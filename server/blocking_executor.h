#ifndef OBJMEM_SERVER_BLOCKING_EXECUTOR_H_
#define OBJMEM_SERVER_BLOCKING_EXECUTOR_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace objmem::server {

// Threads of the server's own for the work that waits on the disk (SQLite
// reads of listings and point counts, online backups), so gRPC's callback
// threads never block: a handler posts the work and returns; the work
// finishes the call.
//
// Thread-safe. The destructor runs every task already posted, then joins.
class BlockingExecutor {
 public:
  explicit BlockingExecutor(size_t threads);
  ~BlockingExecutor();
  BlockingExecutor(const BlockingExecutor&) = delete;
  BlockingExecutor& operator=(const BlockingExecutor&) = delete;

  // Runs `task` on one of the threads, in the order posted.
  void Post(std::function<void()> task);

 private:
  void Run();

  std::mutex mutex_;
  std::condition_variable posted_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace objmem::server

#endif  // OBJMEM_SERVER_BLOCKING_EXECUTOR_H_
