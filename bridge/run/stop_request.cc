#include "bridge/run/stop_request.h"

#include <unistd.h>

#include <csignal>
#include <cstring>

namespace sandbridge::bridge {

namespace {
volatile std::sig_atomic_t requested_signal = 0;
volatile std::sig_atomic_t in_checkpointing_phase = 0;

extern "C" void request_stop(int signal) {
  if (requested_signal != 0) {
    std::signal(signal, SIG_DFL);  // the second signal: at once
    std::raise(signal);
    return;
  }
  requested_signal = signal;
  if (in_checkpointing_phase == 0) {
    // No checkpoint is coming: nothing is lost by stopping now (what is written is complete,
    // every file is renamed into place only when whole). Only async-signal-safe calls here.
    const char* text = signal == SIGINT
                           ? "sandbridge: stopped by SIGINT; no checkpoint was written\n"
                           : "sandbridge: stopped by SIGTERM; no checkpoint was written\n";
    const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
    (void)ignored;
    ::_exit(128 + signal);
  }
}

const char* signal_name(int signal) {
  return signal == SIGTERM ? "SIGTERM" : signal == SIGINT ? "SIGINT" : "a signal";
}
}  // namespace

void install_stop_handlers() {
  std::signal(SIGTERM, request_stop);
  std::signal(SIGINT, request_stop);
}

int stop_signal() {
  return requested_signal;
}

void set_checkpointing(bool on) {
  in_checkpointing_phase = on ? 1 : 0;
}

StopRequested::StopRequested(int signal, std::string checkpoint)
    : std::runtime_error(std::string("stopped by ") + signal_name(signal) +
                         (checkpoint.empty() ? std::string("; no checkpoint was written")
                                             : "; final checkpoint " + checkpoint)),
      signal_(signal),
      checkpoint_(std::move(checkpoint)) {}

}  // namespace sandbridge::bridge
