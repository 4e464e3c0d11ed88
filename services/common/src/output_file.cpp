#include "coopnav/services/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace coopnav::services {
namespace {

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace

std::string unused_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A device or a FIFO (/dev/full, a pipe) is written as named: there is no recording to keep.
  if (!fs::exists(path, ec) || !fs::is_regular_file(path, ec)) return path;
  const fs::path p(path);
  for (int n = 1;; ++n) {
    const fs::path candidate =
        p.parent_path() / (p.stem().string() + "-" + std::to_string(n) + p.extension().string());
    if (!fs::exists(candidate, ec)) return candidate.string();
  }
}

OutputFile::OutputFile(std::string path, OutputFileOptions options)
    : path_(std::move(path)), options_(options) {
  // Past RLIMIT_FSIZE the kernel sends SIGXFSZ, which kills by default; ignored, write gives EFBIG.
  std::signal(SIGXFSZ, SIG_IGN);
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (options_.append ? O_APPEND : O_TRUNC);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) throw std::runtime_error(path_ + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode)) {
    regular_ = true;
    size_at_open_ = static_cast<std::uint64_t>(st.st_size);
  }
  // A line cut by a crash is closed, so that the first record appended starts a line of its own.
  if (size_at_open_ > 0) {
    const std::string tail = [&] {
      std::string t(1, '\0');
      const int rd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
      if (rd >= 0) {
        if (::pread(rd, t.data(), 1, static_cast<off_t>(size_at_open_ - 1)) != 1) t.clear();
        ::close(rd);
      }
      return t;
    }();
    if (!tail.empty() && tail[0] != '\n') pending_ = "\n";
  }
  last_sync_ = retry_at_ = Clock::now();
}

OutputFile::~OutputFile() {
  flush();
  if (fd_ >= 0) ::close(fd_);
}

std::string OutputFile::read_existing(std::size_t max_bytes) const {
  std::string out;
  if (!regular_ || size_at_open_ == 0) return out;
  const int rd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (rd < 0) return out;
  out.resize(std::min<std::uint64_t>(max_bytes, size_at_open_));
  const ssize_t n = ::pread(rd, out.data(), out.size(), 0);
  ::close(rd);
  out.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return out;
}

void OutputFile::write(std::string record) {
  ++stats_.records;
  if (pending_.size() + record.size() > options_.max_pending_bytes) {
    ++stats_.dropped;
  } else {
    pending_ += record;
  }
  const Clock::time_point now = Clock::now();
  if (!stats_.failing || now >= retry_at_) try_write(now);
  stats_.pending_bytes = pending_.size();
}

void OutputFile::poll() {
  const Clock::time_point now = Clock::now();
  if (!pending_.empty() && (!stats_.failing || now >= retry_at_)) try_write(now);
  sync(now, false);
  stats_.pending_bytes = pending_.size();
}

void OutputFile::flush() {
  if (fd_ < 0) return;
  const Clock::time_point now = Clock::now();
  if (!pending_.empty()) try_write(now);
  sync(now, true);
  stats_.pending_bytes = pending_.size();
}

void OutputFile::sync(Clock::time_point now, bool force) {
  if (!dirty_ || !pending_.empty() || (!force && now - last_sync_ < seconds(options_.sync_interval_s)))
    return;
  last_sync_ = now;
  dirty_ = false;
  // A device (/dev/full, a pipe) cannot be synced: EINVAL is no failure of the data.
  if (::fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) fail("sync failed", errno, now);
}

void OutputFile::try_write(Clock::time_point now) {
  std::size_t done = 0;
  while (done < pending_.size()) {
    const ssize_t n = ::write(fd_, pending_.data() + done, pending_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      pending_.erase(0, done);  // what was written is on its way; the rest waits
      fail("write failed", n < 0 ? errno : ENOSPC, now);
      return;
    }
    done += static_cast<std::size_t>(n);
    dirty_ = true;
  }
  pending_.clear();
  if (stats_.failing) {
    events_.push_back(path_ + ": writing again after " + std::to_string(failures_in_streak_) +
                      " failed attempts (" + std::to_string(stats_.dropped) + " records dropped in all)");
    stats_.failing = false;
    failures_in_streak_ = 0;
  }
  sync(now, false);
}

void OutputFile::fail(const char* what, int err, Clock::time_point now) {
  ++stats_.write_failures;
  ++failures_in_streak_;
  stats_.last_error = std::strerror(err);
  retry_at_ = now + seconds(options_.retry_interval_s);
  if (!stats_.failing)
    events_.push_back(path_ + ": " + what + ": " + stats_.last_error + " (retrying every " +
                      std::to_string(options_.retry_interval_s).substr(0, 3) + " s, records wait in memory)");
  stats_.failing = true;
}

std::vector<std::string> OutputFile::take_events() {
  std::vector<std::string> e;
  e.swap(events_);
  return e;
}

}  // namespace coopnav::services
