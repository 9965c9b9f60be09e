#ifndef OBJMEM_TESTS_FAULT_PROXY_H_
#define OBJMEM_TESTS_FAULT_PROXY_H_

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace objmem::testing {

// A TCP proxy on loopback that a test owns, between a client (a replica)
// and a server (PostgreSQL), making the faults of a real network on
// command: it passes, delays, stalls or cuts every connection through it,
// those open and those to come. (Debian has no Toxiproxy, and the kernel
// here has no netem.) Nothing leaves 127.0.0.1.
//
// One thread moves every connection's bytes (poll). Thread-safe: any thread
// may command; a command has taken effect when it returns.
class FaultProxy {
 public:
  // Listens on 127.0.0.1 on a port the OS chooses and forwards to
  // 127.0.0.1:`upstream_port`; nullptr, with the reason in `error`, when it
  // cannot listen.
  static std::unique_ptr<FaultProxy> Start(int upstream_port,
                                           std::string& error);
  // Closes every connection and stops.
  ~FaultProxy();
  FaultProxy(const FaultProxy&) = delete;
  FaultProxy& operator=(const FaultProxy&) = delete;

  int port() const { return port_; }

  // Forwards at once (the start state); stalled connections resume and
  // new ones are accepted again.
  void Pass();
  // Adds `round_trip` to every round trip: each byte waits half of it in
  // each direction. Zero: no delay.
  void Delay(std::chrono::milliseconds round_trip);
  // Half-open: connections, open and new, are accepted but nothing is read
  // or forwarded (the peer's kernel still acknowledges what fits its
  // buffers, so TCP on the client's side sees nothing wrong).
  void Stall();
  // Resets (RST) every open connection, and every new one at once, until
  // Pass: a partition the client sees at its next read or write.
  void Cut();

  // Connections accepted, and reset by a cut, so far.
  int accepted() const;
  int resets() const;
  // Round trips begun so far, over every connection: the times a client
  // sent after its server had answered (or first). A pipelined exchange is
  // one; what a test can bound without a clock.
  long round_trips() const;

 private:
  enum class Mode { kPass, kStall, kCut };
  struct Connection;

  FaultProxy() = default;
  void Run();
  // Makes the loop see a command and waits until it has.
  void Command(Mode mode, std::chrono::milliseconds delay);

  int port_ = 0;
  int upstream_port_ = 0;
  int listener_ = -1;
  int wake_ = -1;  // eventfd
  mutable std::mutex mutex_;
  std::condition_variable applied_;
  Mode mode_ = Mode::kPass;
  std::chrono::milliseconds delay_{0};
  long command_ = 0;  // commands given; the loop acknowledges each
  long seen_ = 0;
  bool stopping_ = false;
  int accepted_ = 0;
  int resets_ = 0;
  long round_trips_ = 0;
  std::thread loop_;
};

}  // namespace objmem::testing

#endif  // OBJMEM_TESTS_FAULT_PROXY_H_
