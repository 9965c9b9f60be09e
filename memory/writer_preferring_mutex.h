#ifndef OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_
#define OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_

#include <pthread.h>

namespace objmem {

// A reader-writer lock under which a waiting writer blocks new readers.
// std::shared_mutex on glibc prefers readers: under a steady stream of
// Recognize calls a Teach would wait forever. Meets the SharedMutex
// requirements, so std::shared_lock and std::unique_lock work with it.
// Not recursive: a thread must not take it twice.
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

  void lock() { pthread_rwlock_wrlock(&lock_); }
  bool try_lock() { return pthread_rwlock_trywrlock(&lock_) == 0; }
  void unlock() { pthread_rwlock_unlock(&lock_); }
  void lock_shared() { pthread_rwlock_rdlock(&lock_); }
  bool try_lock_shared() { return pthread_rwlock_tryrdlock(&lock_) == 0; }
  void unlock_shared() { pthread_rwlock_unlock(&lock_); }

 private:
  pthread_rwlock_t lock_;
};

}  // namespace objmem

#endif  // OBJMEM_MEMORY_WRITER_PREFERRING_MUTEX_H_
