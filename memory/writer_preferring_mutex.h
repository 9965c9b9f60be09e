#ifndef OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_
#define OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_

#include <pthread.h>

#include <atomic>

namespace objmem {

// A reader-writer lock under which a waiting writer blocks new readers.
// std::shared_mutex on glibc prefers readers: under a steady stream of
// Recognize calls a Teach would wait forever. Meets the SharedMutex
// requirements, so std::shared_lock and std::unique_lock work with it.
// Not recursive: a thread must not take it twice. WriterWaiting lets a
// holder whose work can be split (background upkeep) make way for a
// writer.
class WriterPreferringMutex {
 public:
  WriterPreferringMutex() {
    pthread_rwlockattr_t attributes;
    pthread_rwlockattr_init(&attributes);
    pthread_rwlockattr_setkind_np(&attributes,
                                  PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP);
    pthread_rwlock_init(&lock_, &attributes);
    pthread_rwlockattr_destroy(&attributes);
  }
  ~WriterPreferringMutex() { pthread_rwlock_destroy(&lock_); }
  WriterPreferringMutex(const WriterPreferringMutex&) = delete;
  WriterPreferringMutex& operator=(const WriterPreferringMutex&) = delete;

  void lock() {
    writers_waiting_.fetch_add(1, std::memory_order_relaxed);
    pthread_rwlock_wrlock(&lock_);
    writers_waiting_.fetch_sub(1, std::memory_order_relaxed);
  }
  bool try_lock() { return pthread_rwlock_trywrlock(&lock_) == 0; }
  void unlock() { pthread_rwlock_unlock(&lock_); }
  void lock_shared() { pthread_rwlock_rdlock(&lock_); }
  bool try_lock_shared() { return pthread_rwlock_tryrdlock(&lock_) == 0; }
  void unlock_shared() { pthread_rwlock_unlock(&lock_); }

  // Whether another thread is waiting in lock(), as of a moment ago.
  bool WriterWaiting() const {
    return writers_waiting_.load(std::memory_order_relaxed) > 0;
  }

 private:
  pthread_rwlock_t lock_;
  std::atomic<int> writers_waiting_{0};
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_
