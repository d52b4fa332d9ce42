#pragma once
// SIGTERM and SIGINT: once a run has written a checkpoint, the signal is left to the next point
// where it would checkpoint, which writes a final checkpoint there and stops the run (exit
// 128 + signal, summary.json "interrupted", resumable). Before that, or in a run without
// checkpoints, nothing would be saved by waiting: the run stops at once with a message. A second
// signal ends the process at once, as without the handlers.

#include <stdexcept>
#include <string>

namespace sandbridge::bridge {

/// Installs the handlers for SIGTERM and SIGINT (once per process).
void install_stop_handlers();
/// The signal that asked the run to stop, 0 while none has.
int stop_signal();
/// Marks that the run has reached a phase that checkpoints (a checkpoint was written): a stop is
/// then left to the next checkpoint, so that it writes a final one.
void set_checkpointing(bool on);

/// Thrown where a run stops for a signal; checkpoint is the file written, empty for none.
class StopRequested : public std::runtime_error {
 public:
  StopRequested(int signal, std::string checkpoint);
  int signal() const { return signal_; }
  const std::string& checkpoint() const { return checkpoint_; }

 private:
  int signal_;
  std::string checkpoint_;
};

}  // namespace sandbridge::bridge
