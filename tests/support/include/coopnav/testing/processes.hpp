// A multi-process test harness: start N child processes, read their output line
// by line, wait for lines with a time-out, signal them, and always clean up
// (children killed and reaped, Fast DDS shared-memory files they left removed).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace coopnav::testing {

// Moves this process into a new network namespace with only `lo` (up), so that
// DDS traffic of one test never meets another's. Needs root (CAP_SYS_ADMIN);
// returns false with the reason in `why` when not possible. Idempotent.
bool enter_private_network_namespace(std::string* why = nullptr);

// CLOCK_MONOTONIC in ns: shared by every process of the machine.
std::int64_t monotonic_ns();

class ChildProcess {
 public:
  // Starts argv[0] with the arguments; stdout and stderr are captured.
  explicit ChildProcess(std::vector<std::string> argv, std::string name = {});
  ~ChildProcess();  // SIGKILL if still running, then reap
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }

  // Waits until a stdout line containing `text` has been printed (counting from
  // the first line); returns that line, or nullopt at the time-out or exit.
  std::optional<std::string> wait_for_line(const std::string& text, std::chrono::milliseconds timeout);
  // Number of stdout lines containing `text` so far.
  std::size_t count_lines(const std::string& text) const;
  std::vector<std::string> lines() const;
  std::string output() const;  // stdout and stderr, for failure messages

  void signal(int sig);
  // Waits for exit; returns the exit status (128 + signal when killed), nullopt at the time-out.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);
  bool running();

 private:
  void read_loop(int fd, bool is_stdout);

  std::string name_;
  pid_t pid_ = -1;
  std::optional<int> status_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> lines_;
  std::string stderr_;
  bool stdout_closed_ = false;
  std::thread out_thread_, err_thread_;
};

// A set of children with one clean-up: on destruction every child is killed and
// reaped and the /dev/shm entries of Fast DDS that appeared meanwhile and that no
// living process still uses are removed.
class ProcessGroup {
 public:
  ProcessGroup();
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  ChildProcess& start(std::vector<std::string> argv, std::string name = {});
  std::size_t size() const { return children_.size(); }
  ChildProcess& operator[](std::size_t i) { return *children_[i]; }

  // Waits until every child printed a line containing `text`; false at the time-out.
  bool wait_all_for(const std::string& text, std::chrono::milliseconds timeout);
  // Everything every child printed, for failure messages.
  std::string report() const;
  // Removes leftover shared-memory files now; returns how many were removed.
  std::size_t clean_shared_memory();

 private:
  std::set<std::string> shm_before_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
};

}  // namespace coopnav::testing
