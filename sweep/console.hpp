#pragma once
// The sweep's logger: everything (down to one line per cycle) goes to the log file next to the
// database; the terminal gets warnings and a live status line when stderr is a terminal, and
// info lines (including periodic progress) when it is not (batch jobs, pipes).
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include <spdlog/logger.h>
#include <spdlog/sinks/base_sink.h>

namespace shearfarm {

// Writes log lines to stderr above a status line that it redraws after each of them.
class StatusLineSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit StatusLineSink(bool tty) : tty_(tty) {}
  void set_status(const std::string& line);   // tty only; ignored otherwise
  void clear_status();                        // erases the line (end of the sweep)

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  bool tty_;
  std::string status_;
};

struct SweepLog {
  std::shared_ptr<spdlog::logger> logger;
  std::shared_ptr<StatusLineSink> console;
  bool tty = false;
};

SweepLog make_sweep_log(const std::filesystem::path& log_file);

}  // namespace shearfarm
