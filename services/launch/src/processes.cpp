#include "coopnav/services/launch/processes.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <limits>
#include <stdexcept>

namespace coopnav::launch {
namespace {

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

ExitStatus from_wait_status(int status) {
  if (WIFSIGNALED(status)) return ExitStatus::killed(WTERMSIG(status));
  return ExitStatus::exited(WIFEXITED(status) ? WEXITSTATUS(status) : status);
}

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

ChildProcess::ChildProcess(std::string label)
    : label_(std::move(label)), pending_(std::numeric_limits<std::size_t>::max()) {}

ChildProcess::~ChildProcess() {
  if (fd_ >= 0) close(fd_);
}

pid_t ChildProcess::start(const std::vector<std::string>& argv) {
  std::vector<std::string> copy = argv;  // execv's argument array, built before fork
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(os_error("pipe"));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(os_error("fork"));
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    setpgid(0, 0);                     // a terminal's Ctrl-C goes to the launcher alone
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // and a launcher that dies takes its children with it
    if (getppid() == 1) _exit(1);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  if (fd_ >= 0) close(fd_);  // the previous run's pipe, held open by a descendant
  pid_ = pid;
  fd_ = fds[0];
  pending_.take_rest();
  return pid;
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

void ChildProcess::drain(std::FILE* out, bool flush) {
  if (fd_ >= 0) {
    char buf[4096];
    for (;;) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n > 0) {
        pending_.append(std::string_view(buf, static_cast<std::size_t>(n)));
        continue;
      }
      if (n == 0) {
        close(fd_);
        fd_ = -1;
        flush = true;
      }
      break;
    }
  }
  while (auto line = pending_.next_line()) std::fprintf(out, "[%s] %s\n", label_.c_str(), line->c_str());
  if (flush) {
    const std::string rest = pending_.take_rest();
    if (!rest.empty()) std::fprintf(out, "[%s] %s\n", label_.c_str(), rest.c_str());
  }
  std::fflush(out);
}

std::optional<ExitStatus> ChildProcess::reap(std::FILE* out) {
  if (pid_ <= 0) return std::nullopt;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) != pid_) return std::nullopt;
  pid_ = -1;
  drain(out, true);
  return from_wait_status(status);
}

ControlFifo::ControlFifo(std::string path) : path_(std::move(path)) {
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0) {
    if (!S_ISFIFO(st.st_mode)) {
      error_ = "a file that is no FIFO is there";
      return;
    }
    unlink(path_.c_str());  // a stale FIFO of an earlier launcher
  }
  if (mkfifo(path_.c_str(), 0600) != 0) {
    error_ = std::strerror(errno);
    return;
  }
  read_fd_ = open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  keep_fd_ = open(path_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);  // no EOF when a client closes
  if (read_fd_ < 0) error_ = std::strerror(errno);
}

ControlFifo::~ControlFifo() {
  if (read_fd_ >= 0) close(read_fd_);
  if (keep_fd_ >= 0) close(keep_fd_);
  if (read_fd_ >= 0) unlink(path_.c_str());
}

std::vector<std::string> ControlFifo::read_lines(std::size_t& overflows) {
  std::vector<std::string> lines;
  overflows = 0;
  if (read_fd_ < 0) return lines;
  char buf[512];
  ssize_t n;
  while ((n = read(read_fd_, buf, sizeof buf)) > 0)
    pending_.append(std::string_view(buf, static_cast<std::size_t>(n)));
  while (auto line = pending_.next_line()) lines.push_back(std::move(*line));
  overflows = pending_.overflows() - overflows_seen_;
  overflows_seen_ = pending_.overflows();
  return lines;
}

std::string send_control_line(const std::string& fifo_path, const std::string& line) {
  const int fd = open(fifo_path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return "no launcher is listening on " + fifo_path + " (" + std::strerror(errno) + ")";
  const std::string text = line + "\n";
  const ssize_t n = write(fd, text.data(), text.size());
  const int write_errno = errno;
  close(fd);
  if (n != static_cast<ssize_t>(text.size()))
    return "writing to " + fifo_path + ": " + (n < 0 ? std::strerror(write_errno) : "short write");
  return {};
}

int run_processes(Supervisor& supervisor, ControlFifo* control, const RunHooks& hooks, std::FILE* out) {
  std::deque<ChildProcess> children;
  const auto& processes = supervisor.processes();
  auto execute = [&](const std::vector<Action>& actions) {
    while (children.size() < processes.size()) children.emplace_back(processes[children.size()].label);
    for (const Action& a : actions) {
      switch (a.kind) {
        case Action::Kind::report:
          std::fprintf(out, "launch: %s\n", a.text.c_str());
          break;
        case Action::Kind::start: {
          const Process& p = processes[a.process];
          const pid_t pid = children[a.process].start(p.argv);
          std::fprintf(out, "launch: started %s (pid %d)%s\n", p.label.c_str(), static_cast<int>(pid),
                       p.starts > 1 ? " again" : "");
          break;
        }
        case Action::Kind::terminate:
          children[a.process].signal(SIGTERM);
          break;
        case Action::Kind::kill:
          children[a.process].signal(SIGKILL);
          break;
      }
    }
    std::fflush(out);
  };
  auto now = [&] { return Now{hooks.run_time_s(), steady_now_ns()}; };
  execute({});
  for (;;) {
    if (control != nullptr) {
      std::size_t overflows = 0;
      for (const std::string& line : control->read_lines(overflows))
        if (!line.empty()) execute(supervisor.control(line, now()));
      for (std::size_t i = 0; i < overflows; ++i) execute(supervisor.control_overflow());
    }
    if (hooks.stop_requested()) execute(supervisor.stop(now()));
    execute(supervisor.tick(now()));
    std::vector<pollfd> fds;
    for (const auto& c : children)
      if (c.output_fd() >= 0) fds.push_back({c.output_fd(), POLLIN, 0});
    poll(fds.data(), fds.size(), 20);
    for (auto& c : children) c.drain(out, false);
    for (std::size_t i = 0; i < children.size(); ++i)
      if (processes[i].running)
        if (const auto status = children[i].reap(out)) execute(supervisor.exited(i, *status, now()));
    if (supervisor.done()) break;
  }
  for (const std::string& line : supervisor.summary()) std::fprintf(out, "launch: %s\n", line.c_str());
  std::fflush(out);
  return supervisor.exit_code();
}

}  // namespace coopnav::launch
