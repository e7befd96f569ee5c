#include "sweep/progress.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace shearfarm {

Progress::Progress(int total, int done, int failed, double work_seconds, int jobs)
    : total_(total), done_(done), failed_(failed), jobs_(std::max(1, jobs)), work_total_(work_seconds) {}

void Progress::run_started() {
  std::lock_guard lock(mutex_);
  ++running_;
}

void Progress::run_ended(bool done, bool failed) {
  std::lock_guard lock(mutex_);
  --running_;
  done_ += done;
  failed_ += failed;
}

void Progress::add_work(double strain, double work_seconds) {
  std::lock_guard lock(mutex_);
  strain_ += strain;
  work_done_ += work_seconds;
}

void Progress::forgive(double work_seconds) {
  std::lock_guard lock(mutex_);
  work_total_ -= work_seconds;
}

Progress::Snapshot Progress::snapshot() const {
  std::lock_guard lock(mutex_);
  Snapshot s{total_, done_, running_, failed_};
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  s.strain_per_second = elapsed > 0 ? strain_ / elapsed : 0;
  const double left = std::max(0.0, work_total_ - work_done_);
  if (work_done_ > 0 && elapsed > 1)
    s.eta_seconds = left * elapsed / work_done_;   // the measured rate of this sweep
  else if (work_total_ > 0)
    s.eta_seconds = left / jobs_;                  // the cost model alone, before any progress
  if (s.done + s.failed >= s.total) s.eta_seconds = 0;
  return s;
}

std::string Progress::line() const {
  const Snapshot s = snapshot();
  return fmt::format("runs {}/{} done, {} running, {} failed | {:.3g} strain/s | ETA {}", s.done, s.total, s.running,
                     s.failed, s.strain_per_second, s.eta_seconds < 0 ? "unknown" : format_duration(s.eta_seconds));
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return "unknown";
  const long long t = std::llround(std::max(0.0, seconds));
  if (t < 60) return fmt::format("{}s", t);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  if (t < 86400 * 3) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  return fmt::format("{}d{:02}h", t / 86400, (t % 86400) / 3600);
}

}  // namespace shearfarm
