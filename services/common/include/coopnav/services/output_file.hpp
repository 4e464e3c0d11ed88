// An output file a service writes while flying (a trajectory, an index): opened in append mode,
// never truncated; every record handed to the kernel at once (a killed process loses nothing it
// wrote) and the file synced to the disk at most `sync_interval_s` apart. A failed write (disk
// full, file size limit, I/O error) is counted and retried, never fatal: records wait in memory
// up to `max_pending_bytes`, beyond which new records are dropped and counted.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace coopnav::services {

struct OutputFileOptions {
  bool append = true;             // false: replace the file (a batch run's outputs)
  double sync_interval_s = 1.0;   // fdatasync at most this far apart while records arrive
  double retry_interval_s = 1.0;  // after a failed write, the next attempt waits this long
  std::size_t max_pending_bytes = 1 << 20;
};

struct OutputFileStats {
  std::uint64_t records = 0;         // accepted by write()
  std::uint64_t write_failures = 0;  // failed write or sync attempts
  std::uint64_t dropped = 0;         // records refused because too much was waiting
  std::size_t pending_bytes = 0;
  bool failing = false;    // the last attempt failed
  std::string last_error;  // strerror of the last failure
};

// `path` when nothing or no regular file is there (a device such as /dev/full is written as
// named), else the first free `stem-N.ext` (N = 1, 2, ...): for a file that
// cannot be appended to (an MCAP recording), so that a restart never truncates the last one.
std::string unused_path(const std::string& path);

class OutputFile {
 public:
  using Clock = std::chrono::steady_clock;
  // Opens (creates) `path`; throws std::runtime_error naming the path and the reason when it
  // cannot be opened. Ignores SIGXFSZ for the process, so that a file size limit gives EFBIG.
  OutputFile(std::string path, OutputFileOptions options = {});
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }
  // Size of the file when it was opened (0: new or empty), and its last byte then.
  std::uint64_t size_at_open() const { return size_at_open_; }
  // What the file held when opened (for a header to read back), at most `max_bytes`.
  std::string read_existing(std::size_t max_bytes) const;

  // One record (whole lines); written at once unless a failure is being waited out.
  void write(std::string record);
  // Retries what waits and syncs when due; the owner calls it at least once a second.
  void poll();
  // Writes what waits and syncs, once, now (the end of a run).
  void flush();

  const OutputFileStats& stats() const { return stats_; }
  // "write failed: ..." at the first failure of a streak, "writing again ..." when it ends.
  std::vector<std::string> take_events();

 private:
  void try_write(Clock::time_point now);
  void sync(Clock::time_point now, bool force);
  void fail(const char* what, int err, Clock::time_point now);

  std::string path_;
  OutputFileOptions options_;
  int fd_ = -1;
  std::uint64_t size_at_open_ = 0;
  bool regular_ = false;
  std::string pending_;
  bool dirty_ = false;
  Clock::time_point last_sync_, retry_at_;
  std::uint64_t failures_in_streak_ = 0;
  OutputFileStats stats_;
  std::vector<std::string> events_;
};

}  // namespace coopnav::services
