// The launcher's POSIX layer on real processes (GIVEN/WHEN/THEN): a child's output prefixed
// line by line, its exit status and signals; the run loop executing the supervisor's decisions
// (a crash restarted, a stop); the control FIFO. The children are /bin/sh scripts.
#include "coopnav/services/launch/processes.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace coopnav::launch {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A FILE* whose text can be read back.
struct Capture {
  std::FILE* f = std::tmpfile();
  ~Capture() { std::fclose(f); }
  std::string text() const {
    std::fflush(f);
    std::rewind(f);
    std::string out;
    for (int c; (c = std::fgetc(f)) != EOF;) out.push_back(static_cast<char>(c));
    return out;
  }
};

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (auto p = text.find(part); p != std::string::npos; p = text.find(part, p + 1)) ++n;
  return n;
}

ExitStatus wait_for_end(ChildProcess& c, std::FILE* out) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    c.drain(out, false);
    if (const auto s = c.reap(out)) return *s;
    std::this_thread::sleep_for(5ms);
  }
  ADD_FAILURE() << "the child did not end";
  c.signal(SIGKILL);
  return {};
}

TEST(ChildProcess, OutputIsPrefixedLineByLineAndTheLastPartialLineFlushedAtTheEnd) {
  // GIVEN a child that writes two lines on stdout and stderr and a last line without newline
  Capture out;
  ChildProcess c("deputy1/gnss");
  c.start({"/bin/sh", "-c", "echo one; echo two >&2; printf three; exit 3"});
  // WHEN it ends
  const ExitStatus s = wait_for_end(c, out.f);
  // THEN every line carries the label, and the status is its exit code
  EXPECT_EQ(out.text(), "[deputy1/gnss] one\n[deputy1/gnss] two\n[deputy1/gnss] three\n");
  EXPECT_EQ(s.code, 3);
  EXPECT_EQ(s.signal, 0);
}

TEST(ChildProcess, ASignalledChildReportsTheSignalAndAMissingProgramExits127) {
  // GIVEN a sleeping child and a child whose program does not exist
  Capture out;
  ChildProcess sleeper("chief/vision"), missing("chief/sensors");
  sleeper.start({"/bin/sh", "-c", "exec sleep 30"});
  missing.start({"/nonexistent/coopnav", "sensors"});
  // WHEN the first gets SIGTERM (at once: before or after its exec, SIGTERM ends it)
  sleeper.signal(SIGTERM);
  // THEN it ended by that signal; the second exited 127 saying why
  const ExitStatus s = wait_for_end(sleeper, out.f);
  EXPECT_EQ(s.signal, SIGTERM);
  EXPECT_EQ(describe(s), "killed by Terminated");
  EXPECT_EQ(wait_for_end(missing, out.f).code, 127);
  EXPECT_NE(out.text().find("[chief/sensors] exec /nonexistent/coopnav: No such file or directory"),
            std::string::npos)
      << out.text();
}

// A service stand-in: prints its vehicle, fails once for deputy1 (a marker file remembers), else
// exits 0, or sleeps when asked to.
fs::path write_script(const std::string& name, const std::string& body) {
  const fs::path path = fs::temp_directory_path() / (std::to_string(getpid()) + "-" + name);
  std::ofstream(path) << "#!/bin/sh\n" << body;
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

Manifest two_deputies() {
  Manifest m;
  m.name = "process-test";
  m.scenario = "/unused.yaml";
  m.restart_delay_s = 0.1;
  m.monitor = false;
  m.services = {{"deputy1", "gnss", "cyclone", false, 0.0, -1.0, {}},
                {"deputy2", "gnss", "cyclone", false, 0.0, -1.0, {}}};
  return m;
}

TEST(RunProcesses, ACrashIsRestartedByPolicyAndTheSummaryCountsIt) {
  // GIVEN two deputies whose deputy1 fails on its first run
  const fs::path marker = fs::temp_directory_path() / ("launch-marker-" + std::to_string(getpid()));
  fs::remove(marker);
  RunPlan plan;
  plan.exe = write_script("launch-crash-once.sh", "echo \"$3 up\"\nif [ \"$3\" = deputy1 ] && [ ! -e " +
                                                      marker.string() + " ]; then touch " + marker.string() +
                                                      "; exit 4; fi\nexit 0\n")
                 .string();
  plan.duration_s = 100.0;
  Supervisor s(two_deputies(), plan);
  Capture out;
  // WHEN the loop runs them at t = 0
  const int code = run_processes(s, nullptr, {[] { return 0.0; }, [] { return false; }}, out.f);
  // THEN deputy1 ran twice, its crash reported and restarted, and the launcher exits 0
  const std::string text = out.text();
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(count(text, "[deputy1/gnss] deputy1 up\n"), 2u) << text;
  EXPECT_EQ(count(text, "launch: deputy1/gnss ended: exit 4\n"), 1u) << text;
  EXPECT_EQ(count(text, "launch: restarting deputy1/gnss in 0.1 s (crash 1 of at most 3)\n"), 1u) << text;
  EXPECT_EQ(count(text, "launch: started deputy1/gnss (pid "), 2u) << text;
  EXPECT_EQ(count(text, ") again\n"), 1u) << text;
  EXPECT_EQ(count(text, "launch:   deputy1/gnss           starts 2 crashes 1 last exit 0\n"), 1u) << text;
  EXPECT_EQ(count(text, "launch:   deputy2/gnss           starts 1 crashes 0 last exit 0\n"), 1u) << text;
  fs::remove(marker);
  fs::remove(plan.exe);
}

TEST(RunProcesses, AStopTerminatesTheRunningProcessesAndIsNoFailure) {
  // GIVEN two deputies that run until stopped
  RunPlan plan;
  plan.exe = write_script("launch-sleep.sh", "echo \"$3 up\"\nexec sleep 30\n").string();
  plan.duration_s = 100.0;
  Supervisor s(two_deputies(), plan);
  Capture out;
  // WHEN a stop is requested after a few rounds of the loop (both started at its first round)
  int polls = 0;
  const auto stop = [&] { return ++polls > 10; };
  const int code = run_processes(s, nullptr, {[] { return 0.0; }, stop}, out.f);
  // THEN both end by SIGTERM, the launcher exits 0
  const std::string text = out.text();
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(count(text, "launch: stopping every process\n"), 1u) << text;
  EXPECT_EQ(count(text, "ended: killed by Terminated\n"), 2u) << text;
  fs::remove(plan.exe);
}

TEST(ControlFifo, ALineSentReachesTheListenerAndNoListenerIsAnError) {
  // GIVEN a listening FIFO
  const std::string path =
      (fs::temp_directory_path() / ("launch-test-" + std::to_string(getpid()) + ".ctl")).string();
  std::string after;
  {
    ControlFifo fifo(path);
    ASSERT_TRUE(fifo.ok()) << fifo.error();
    // WHEN two requests are sent
    EXPECT_EQ(send_control_line(path, "add deputy3 fastdds"), "");
    EXPECT_EQ(send_control_line(path, "remove deputy3"), "");
    std::size_t overflows = 9;
    const auto lines = fifo.read_lines(overflows);
    // THEN the listener reads both, in order
    EXPECT_EQ(lines, (std::vector<std::string>{"add deputy3 fastdds", "remove deputy3"}));
    EXPECT_EQ(overflows, 0u);
  }
  // AND once it is gone the FIFO is removed and a request fails with the reason
  EXPECT_FALSE(fs::exists(path));
  after = send_control_line(path, "remove deputy3");
  EXPECT_EQ(after.rfind("no launcher is listening on " + path, 0), 0u) << after;
}

TEST(ControlFifo, AFileThatIsNoFifoIsLeftAlone) {
  // GIVEN a regular file where the FIFO would go
  const fs::path path = fs::temp_directory_path() / ("launch-file-" + std::to_string(getpid()) + ".ctl");
  std::ofstream(path) << "keep me\n";
  // WHEN a launcher would listen there
  {
    const ControlFifo fifo(path.string());
    // THEN it does not, says why, and the file stays
    EXPECT_FALSE(fifo.ok());
    EXPECT_EQ(fifo.error(), "a file that is no FIFO is there");
  }
  EXPECT_TRUE(fs::is_regular_file(path));
  fs::remove(path);
}

}  // namespace
}  // namespace coopnav::launch
