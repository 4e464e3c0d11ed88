#include "coopnav/testing/processes.hpp"

#include <fcntl.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace coopnav::testing {
namespace fs = std::filesystem;

bool enter_private_network_namespace(std::string* why) {
  static int state = 0;  // 0 not tried, 1 done, -1 failed
  static std::string reason;
  if (state == 0) {
    if (unshare(CLONE_NEWNET) != 0) {
      reason = std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
      state = -1;
    } else {
      const int s = socket(AF_INET, SOCK_DGRAM, 0);
      ifreq req{};
      std::strncpy(req.ifr_name, "lo", IFNAMSIZ - 1);
      if (s < 0 || ioctl(s, SIOCGIFFLAGS, &req) != 0 ||
          (req.ifr_flags |= IFF_UP, ioctl(s, SIOCSIFFLAGS, &req)) != 0) {
        reason = std::string("bringing lo up: ") + std::strerror(errno);
        state = -1;
      } else {
        state = 1;
      }
      if (s >= 0) close(s);
    }
  }
  if (why) *why = reason;
  return state == 1;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ChildProcess::ChildProcess(std::vector<std::string> argv, std::string name) : name_(std::move(name)) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess: empty argv");
  if (name_.empty()) name_ = fs::path(argv[0]).filename().string();
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    // A child never outlives the test that started it, even when the test is killed.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  out_thread_ = std::thread([this, fd = out[0]] { read_loop(fd, true); });
  err_thread_ = std::thread([this, fd = err[0]] { read_loop(fd, false); });
}

ChildProcess::~ChildProcess() {
  if (running()) signal(SIGKILL);
  (void)wait_exit(std::chrono::seconds(10));
  if (out_thread_.joinable()) out_thread_.join();
  if (err_thread_.joinable()) err_thread_.join();
}

void ChildProcess::read_loop(int fd, bool is_stdout) {
  std::string partial;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    std::lock_guard lock(mutex_);
    if (!is_stdout) {
      stderr_.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    partial.append(buf, static_cast<std::size_t>(n));
    std::size_t pos;
    while ((pos = partial.find('\n')) != std::string::npos) {
      lines_.push_back(partial.substr(0, pos));
      partial.erase(0, pos + 1);
    }
    changed_.notify_all();
  }
  close(fd);
  std::lock_guard lock(mutex_);
  if (is_stdout) {
    if (!partial.empty()) lines_.push_back(partial);
    stdout_closed_ = true;
  }
  changed_.notify_all();
}

std::optional<std::string> ChildProcess::wait_for_line(const std::string& text,
                                                       std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  std::optional<std::string> found;
  changed_.wait_for(lock, timeout, [&] {
    for (const std::string& l : lines_) {
      if (l.find(text) != std::string::npos) {
        found = l;
        return true;
      }
    }
    return stdout_closed_;
  });
  return found;
}

std::size_t ChildProcess::count_lines(const std::string& text) const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const std::string& l : lines_) n += l.find(text) != std::string::npos ? 1 : 0;
  return n;
}

std::vector<std::string> ChildProcess::lines() const {
  std::lock_guard lock(mutex_);
  return lines_;
}

std::string ChildProcess::output() const {
  std::lock_guard lock(mutex_);
  std::string s = "--- " + name_ + " stdout\n";
  for (const std::string& l : lines_) s += l + "\n";
  s += "--- " + name_ + " stderr\n" + stderr_;
  return s;
}

void ChildProcess::signal(int sig) {
  if (pid_ > 0 && !status_) ::kill(pid_, sig);
}

bool ChildProcess::running() {
  if (status_ || pid_ <= 0) return false;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return false;
  }
  return true;
}

std::optional<int> ChildProcess::wait_exit(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return status_;
}

namespace {

bool is_fastdds_shm(const std::string& name) {
  return name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
         name.rfind("fast_datasharing_", 0) == 0 || name.rfind("sem.fast_datasharing_", 0) == 0;
}

std::set<std::string> shm_entries() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) out.insert(e.path().filename().string());
  return out;
}

// /dev/shm files some living process has open or mapped.
std::set<std::string> shm_in_use() {
  std::set<std::string> used;
  std::error_code ec;
  for (const auto& p : fs::directory_iterator("/proc", ec)) {
    const std::string pid = p.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(p.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto pos = line.find("/dev/shm/");
      if (pos != std::string::npos) used.insert(line.substr(pos + 9, line.find(' ', pos) - pos - 9));
    }
    std::error_code ec2;
    for (const auto& fd : fs::directory_iterator(p.path() / "fd", ec2)) {
      std::error_code ec3;
      const std::string target = fs::read_symlink(fd.path(), ec3).string();
      if (!ec3 && target.rfind("/dev/shm/", 0) == 0) used.insert(target.substr(9));
    }
  }
  return used;
}

}  // namespace

ProcessGroup::ProcessGroup() : shm_before_(shm_entries()) {}

ProcessGroup::~ProcessGroup() {
  for (auto& c : children_) c->signal(SIGKILL);
  children_.clear();
  clean_shared_memory();
}

ChildProcess& ProcessGroup::start(std::vector<std::string> argv, std::string name) {
  children_.push_back(std::make_unique<ChildProcess>(std::move(argv), std::move(name)));
  return *children_.back();
}

bool ProcessGroup::wait_all_for(const std::string& text, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (auto& c : children_) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (!c->wait_for_line(text, std::max(left, std::chrono::milliseconds(0)))) return false;
  }
  return true;
}

std::string ProcessGroup::report() const {
  std::string s;
  for (const auto& c : children_) s += c->output();
  return s;
}

std::size_t ProcessGroup::clean_shared_memory() {
  const std::set<std::string> now = shm_entries();
  const std::set<std::string> used = shm_in_use();
  std::size_t removed = 0;
  for (const std::string& name : now) {
    if (!is_fastdds_shm(name) || shm_before_.count(name) || used.count(name)) continue;
    std::error_code ec;
    if (fs::remove(fs::path("/dev/shm") / name, ec)) ++removed;
  }
  return removed;
}

}  // namespace coopnav::testing
