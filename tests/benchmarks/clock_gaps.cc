// How long this machine pauses a busy thread: each of THREADS threads
// (default 1) spins for SECONDS (default 15) reading the steady clock and
// prints the longest gap between two readings, and how many gaps were over
// 1 ms and over 10 ms. Nothing is shared between the threads, so a long gap
// is the machine's (the scheduler, the hypervisor), not a program's: the
// floor under every latency a benchmark here reports.
//   clock_gaps [SECONDS] [THREADS]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 15;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  struct Gaps {
    double longest_ms = 0;
    long over_1ms = 0, over_10ms = 0;
  };
  std::vector<Gaps> gaps(static_cast<size_t>(threads));
  std::vector<std::thread> spinners;
  for (Gaps& g : gaps) {
    spinners.emplace_back([&g, seconds] {
      using Clock = std::chrono::steady_clock;
      const Clock::time_point start = Clock::now();
      Clock::time_point last = start;
      while (std::chrono::duration<double>(last - start).count() < seconds) {
        const Clock::time_point now = Clock::now();
        const double ms =
            std::chrono::duration<double, std::milli>(now - last).count();
        g.longest_ms = ms > g.longest_ms ? ms : g.longest_ms;
        g.over_1ms += ms > 1;
        g.over_10ms += ms > 10;
        last = now;
      }
    });
  }
  for (std::thread& t : spinners) t.join();
  for (const Gaps& g : gaps) {
    std::printf(
        "longest gap %.2f ms; over 1 ms: %ld, over 10 ms: %ld in %.0f s\n",
        g.longest_ms, g.over_1ms, g.over_10ms, seconds);
  }
}
