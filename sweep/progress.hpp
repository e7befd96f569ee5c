#pragma once
// Counters of a running sweep, shared by the worker threads, and the one-line summary the
// terminal and the log show: runs done/running/failed/total, strain per second, ETA.
#include <chrono>
#include <mutex>
#include <string>

namespace shearfarm {

class Progress {
 public:
  // `work_seconds`: the cost model's total for what is left to do (measured runs and pre-shears).
  Progress(int total, int done, int failed, double work_seconds, int jobs);

  void run_started();
  void run_ended(bool done, bool failed);   // neither: interrupted
  // Simulated strain and the share of the cost model it stands for.
  void add_work(double strain, double work_seconds);
  // A run that ends short of its planned strain (the cost model's expected strain) frees its
  // remaining cost; one that ran beyond it (negative) adds what it took.
  void forgive(double work_seconds);

  struct Snapshot {
    int total = 0, done = 0, running = 0, failed = 0;
    double strain_per_second = 0;
    double eta_seconds = -1;   // < 0: unknown
  };
  Snapshot snapshot() const;
  std::string line() const;

 private:
  using Clock = std::chrono::steady_clock;
  mutable std::mutex mutex_;
  Clock::time_point start_ = Clock::now();
  int total_, done_, failed_, running_ = 0, jobs_;
  double strain_ = 0, work_total_, work_done_ = 0;
};

std::string format_duration(double seconds);   // "42s", "3m07s", "2h05m"

}  // namespace shearfarm
