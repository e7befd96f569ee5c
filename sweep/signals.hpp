#pragma once
// SIGINT, SIGTERM and SIGUSR1 (the batch system's "time is nearly up") ask the sweep to stop:
// the handler only records the signal; workers poll stop_signal() between slices of work,
// checkpoint and return. A second signal of the same kind gets the default action (kill).
namespace shearfarm {

class StopSignals {
 public:
  StopSignals();    // installs the handlers and clears any earlier signal
  ~StopSignals();   // restores the previous handlers
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

int stop_signal();            // 0, or the number of the first signal caught
void request_stop(int signo); // as if the signal had arrived (tests, internal errors)
const char* signal_name(int signo);

}  // namespace shearfarm
