// The launcher's decisions without processes. Given the manifest, the run's clocks and what
// happened (a process ended with a status, a control request came, a stop was asked for), the
// Supervisor says what to do: start a process (again), ask it to stop (SIGTERM), kill it, and
// what to report. processes.hpp executes those actions on real processes; the tests feed it
// events directly.
//
// Rules, per process:
//   - a scheduled vehicle (start_s) starts half a wall second of simulated time before start_s
//     (the services need that to join on time) and is asked to stop at stop_s ("leaves at");
//     one whose window has passed without a start (stop_s, or the run's end) never starts;
//   - when it ends on its own before the run's end it is started again after restart_delay_s
//     (wall) if the policy says so: always, or on-failure when it failed (exit status not 0, or
//     killed); a failure counts as a crash, and more than max_restarts crashes end the restarts;
//   - a stop it was asked for (stop_s, a remove, the launcher's own stop) is no failure;
//   - on stop() every running process gets SIGTERM, and SIGKILL after kill_after_s (wall).
// The run is done when nothing runs and nothing waits to start (or a stop was asked for).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "coopnav/services/launch/control.hpp"
#include "coopnav/services/launch/manifest.hpp"

namespace coopnav::launch {

// How a process ended: an exit code, or the signal that killed it.
struct ExitStatus {
  int code = 0;
  int signal = 0;  // not 0: killed by this signal
  static ExitStatus exited(int code) { return {code, 0}; }
  static ExitStatus killed(int signal) { return {0, signal}; }
  bool success() const { return signal == 0 && code == 0; }
};
std::string describe(ExitStatus s);  // "exit 3", "killed by Killed"

// The two clocks of a decision: the run's simulated time (seconds from the scenario's start,
// negative before it) for the schedule and the run's end, a wall clock (any monotonic origin)
// for restart delays and the kill deadline.
struct Now {
  double run_s = 0.0;
  std::int64_t wall_ns = 0;
};

// A vehicle of the run's scenario: those --add may start.
struct ScenarioVehicle {
  std::string id;
  bool chief = false;
};

// What the manifest leaves to the launcher's command line and the scenario.
struct RunPlan {
  std::string exe = "coopnav";  // the binary every process runs
  std::string clock;            // the --clock every process gets
  double duration_s = 0.0;      // simulated run length (run_duration_s)
  std::string dds_override;     // not empty: every vehicle on this vendor
  bool json_monitor = false;    // the monitor prints JSON lines
  std::string record_path;  // not empty: a recorder (`coopnav record`) writes the flight to this MCAP file
  std::string scenario_name;
  std::vector<ScenarioVehicle> vehicles;
  double kill_after_s = 5.0;  // wall seconds from SIGTERM to SIGKILL on stop()
};

// The command line of a service process, of the ground station's monitor, and of the recorder.
std::vector<std::string> service_command(const ServiceSpec& s, const Manifest& m, const RunPlan& plan);
std::vector<std::string> monitor_command(const Manifest& m, const RunPlan& plan);
std::vector<std::string> record_command(const Manifest& m, const RunPlan& plan);

struct Action {
  enum class Kind {
    report,     // print `text` (a launcher line, without the "launch: " prefix)
    start,      // start process `process` (its starts count is already up)
    terminate,  // SIGTERM
    kill,       // SIGKILL
  };
  Kind kind = Kind::report;
  std::size_t process = 0;
  std::string text;
};

// One process as the supervisor sees it.
struct Process {
  std::string label;  // vehicle/service
  ServiceSpec spec;
  std::vector<std::string> argv;
  bool running = false;
  int starts = 0, crashes = 0;
  ExitStatus last;
  bool finished = false;    // ended for good (or never to start)
  bool stop_asked = false;  // stop_s reached or removed: its end is no failure
  bool killed = false;      // SIGKILL sent
  bool restart_pending = false;
  std::int64_t restart_at_wall_ns = 0;
};

class Supervisor {
 public:
  Supervisor(Manifest m, RunPlan plan);

  // Scheduled starts and stops, restarts that are due, SIGKILL past the stop deadline.
  std::vector<Action> tick(const Now& now);
  // Process `p` ended with `s`: the report and, by the policy, a restart later.
  std::vector<Action> exited(std::size_t p, ExitStatus s, const Now& now);
  // A control line: add a deputy of the scenario (its gnss service, started at once) or remove a
  // running vehicle; a rejected line is reported with the reason and counted.
  std::vector<Action> control(std::string_view line, const Now& now);
  // A control line beyond the FIFO's length limit, dropped (counted as rejected).
  std::vector<Action> control_overflow();
  // SIGINT/SIGTERM to the launcher: SIGTERM to every running process (once).
  std::vector<Action> stop(const Now& now);

  bool done() const;
  bool stopping() const { return stopping_; }
  const std::vector<Process>& processes() const { return processes_; }
  const Manifest& manifest() const { return m_; }
  const RunPlan& plan() const { return plan_; }
  std::uint64_t control_rejected() const { return control_rejected_; }

  // The closing lines (without the "launch: " prefix): one per process with its starts, crashes
  // and last status, and the rejected control requests.
  std::vector<std::string> summary() const;
  // 0, or 1 when a process's last end was a failure that nobody asked for (no stop_s, remove or
  // launcher stop). A process that never started is no failure.
  int exit_code() const;

 private:
  bool vehicle_active(const std::string& id) const;
  Action start(std::size_t p);
  Action reject(std::string_view line, const std::string& why);

  Manifest m_;
  RunPlan plan_;
  std::vector<Process> processes_;
  bool stopping_ = false;
  std::int64_t kill_at_wall_ns_ = 0;
  std::uint64_t control_rejected_ = 0;
};

}  // namespace coopnav::launch
