#include "sweep/signals.hpp"

#include <array>
#include <atomic>
#include <csignal>

namespace shearfarm {
namespace {

std::atomic<int> caught{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

constexpr std::array<int, 3> stop_signals = {SIGINT, SIGTERM, SIGUSR1};
std::array<struct sigaction, 3> previous{};

extern "C" void on_stop_signal(int signo) {
  int none = 0;
  caught.compare_exchange_strong(none, signo);
}

}  // namespace

StopSignals::StopSignals() {
  caught.store(0);
  for (std::size_t k = 0; k < stop_signals.size(); ++k) {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;   // a second signal kills: checkpoints are atomic anyway
    sigaction(stop_signals[k], &sa, &previous[k]);
  }
}

StopSignals::~StopSignals() {
  for (std::size_t k = 0; k < stop_signals.size(); ++k) sigaction(stop_signals[k], &previous[k], nullptr);
}

int stop_signal() { return caught.load(std::memory_order_relaxed); }

void request_stop(int signo) {
  int none = 0;
  caught.compare_exchange_strong(none, signo);
}

const char* signal_name(int signo) {
  switch (signo) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGUSR1: return "SIGUSR1";
    default: return "signal";
  }
}

}  // namespace shearfarm
