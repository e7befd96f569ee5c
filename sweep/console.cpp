#include "sweep/console.hpp"

#include <cstdio>

#include <unistd.h>

#include <spdlog/sinks/basic_file_sink.h>

namespace shearfarm {

void StatusLineSink::set_status(const std::string& line) {
  if (!tty_) return;
  std::lock_guard lock(mutex_);
  status_ = line;
  std::fprintf(stderr, "\r\033[K%s", status_.c_str());
  std::fflush(stderr);
}

void StatusLineSink::clear_status() {
  std::lock_guard lock(mutex_);
  if (tty_ && !status_.empty()) std::fprintf(stderr, "\r\033[K");
  status_.clear();
  std::fflush(stderr);
}

void StatusLineSink::sink_it_(const spdlog::details::log_msg& msg) {
  spdlog::memory_buf_t text;
  formatter_->format(msg, text);
  if (tty_ && !status_.empty()) std::fprintf(stderr, "\r\033[K");
  std::fwrite(text.data(), 1, text.size(), stderr);
  if (tty_ && !status_.empty()) std::fprintf(stderr, "%s", status_.c_str());
  std::fflush(stderr);
}

void StatusLineSink::flush_() { std::fflush(stderr); }

SweepLog make_sweep_log(const std::filesystem::path& log_file) {
  SweepLog log;
  log.tty = ::isatty(STDERR_FILENO) == 1;
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string(), false);
  file->set_level(spdlog::level::debug);
  file->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%l] [t%t] %v");
  log.console = std::make_shared<StatusLineSink>(log.tty);
  log.console->set_level(log.tty ? spdlog::level::warn : spdlog::level::info);
  log.console->set_pattern("sweep: %^%l%$: %v");
  log.logger = std::make_shared<spdlog::logger>("sweep", spdlog::sinks_init_list{file, log.console});
  log.logger->set_level(spdlog::level::debug);
  // Every line reaches the file at once: the log must show what happened up to a kill -9.
  log.logger->flush_on(spdlog::level::debug);
  return log;
}

}  // namespace shearfarm
