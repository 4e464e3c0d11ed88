// The thin POSIX layer under the Supervisor: child processes (fork/exec, output through a pipe,
// prefixed with the process's label), the control FIFO, and the loop that feeds the supervisor
// the clocks and events and executes its actions. No decision is taken here.
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/services/launch/control.hpp"
#include "coopnav/services/launch/supervisor.hpp"

namespace coopnav::launch {

// One child: its stdout and stderr through one pipe, printed line by line as "[label] LINE".
// The child gets its own process group (a terminal's Ctrl-C goes to the launcher alone, which
// stops the children in order) and SIGTERM when the launcher dies.
class ChildProcess {
 public:
  explicit ChildProcess(std::string label);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();  // closes the pipe; the process itself is the caller's to stop

  // Starts argv (argv[0] a path; a failed exec exits 127 with the reason on the pipe), again after
  // an end. Throws std::runtime_error when pipe or fork fail.
  pid_t start(const std::vector<std::string>& argv);
  void signal(int sig) const;
  int output_fd() const { return fd_; }
  // Prints every complete line that arrived (all of it with `flush`) to `out`.
  void drain(std::FILE* out, bool flush);
  // The exit status once the process has ended (not blocking); its output drained.
  std::optional<ExitStatus> reap(std::FILE* out);
  pid_t pid() const { return pid_; }

 private:
  std::string label_;
  pid_t pid_ = -1;
  int fd_ = -1;
  LineBuffer pending_;
};

// The launcher's end of the control FIFO: created (replacing a stale one), read without blocking,
// removed on destruction. Held open for writing too, so that a client closing gives no EOF.
class ControlFifo {
 public:
  // A file at `path` that is no FIFO is left alone (not ok()).
  explicit ControlFifo(std::string path);
  ~ControlFifo();
  ControlFifo(const ControlFifo&) = delete;
  ControlFifo& operator=(const ControlFifo&) = delete;
  bool ok() const { return read_fd_ >= 0; }
  const std::string& error() const { return error_; }  // why not ok()
  const std::string& path() const { return path_; }
  // The complete lines that arrived; `overflows` counts overlong lines dropped since the last call.
  std::vector<std::string> read_lines(std::size_t& overflows);

 private:
  std::string path_, error_;
  int read_fd_ = -1, keep_fd_ = -1;
  LineBuffer pending_;
  std::size_t overflows_seen_ = 0;
};

// Writes one line to a launcher's control FIFO. Returns "" or why it could not (no launcher
// listening, a short write).
std::string send_control_line(const std::string& fifo_path, const std::string& line);

// What the loop asks of its caller: the run's simulated time and whether a stop was requested.
struct RunHooks {
  std::function<double()> run_time_s;
  std::function<bool()> stop_requested;
};

// Runs the supervisor's processes until it is done: starts, signals and reaps them, prints their
// prefixed output and every report as "launch: ..." on `out`, then the summary. Returns the
// supervisor's exit code.
int run_processes(Supervisor& supervisor, ControlFifo* control, const RunHooks& hooks,
                  std::FILE* out = stdout);

}  // namespace coopnav::launch
