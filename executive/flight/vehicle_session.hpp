#pragma once
// A flight's vehicle that lives in another process behind a serial line (the `vehicle:` section): the process
// is started with the flight and stopped with it, the serial link and the motion-capture receiver are opened
// for it, and the tick reads them through a VehicleSource (vehicle_source.hpp). Set-up and tear-down block
// (non-RT); nothing here runs in the tick.
//
// YAML (the flight's `vehicle:` section; paths resolve against the configuration's folder):
//   args: [firmware, firmware/vehicle.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}"]
//                          # an `agi` command line; placeholders: {pty} the pty's path, {mocap_port} the UDP port,
//                          #   {start} "x,y,z,yaw" where the vehicle stands at the start [m, rad], {dir} the
//                          #   private temp folder; an arg naming a file next to the configuration is made absolute
//   pty_owner: vehicle     # vehicle: the process creates the pty at {pty} (a link to its slave side) and the host
//                          #   waits up to start_timeout for it; host: the host opens a pty pair and passes the
//                          #   slave's path as {pty}
//   baud: 1000000          # termios rate of the host's side (a pty ignores it; the vehicle emulates the link)
//   link_timeout: 0.1      # [s] no feedback this long: link lost (latched; the estimate goes stale)
//   mocap_port: 45454      # UDP port on 127.0.0.1 the host listens on (0: any free port, passed as {mocap_port})
//   feedback: serial       # serial: the flight controller streams FEEDBACK (our firmware); none: nothing comes back
//                          #   over the line (SBUS, an offboard radio): the vehicle is there when its first mocap
//                          #   datagram arrives, and the link is lost when they stop for link_timeout
//   mocap_stamp: vehicle_clock   # vehicle_clock: t_vehicle through the serial time sync; sent: the datagram's sent_ns
//                          #   less its age at sending (truth_t - t_vehicle: the mocap latency); the default with
//                          #   feedback: none (there is no time sync then)
//   start_timeout: 10      # [s] for the pty to appear and the first feedback to arrive
//   cut_link_at: -1        # [s] executive time at which the host stops reading and writing (< 0: never)
//   stop_grace: 3          # [s] after SIGTERM before SIGKILL
//   linger: 0.5            # [s] the tick keeps running after the mission ended (a failsafe, a cut link), so that
//                          #   the link loss and the flight controller's own failsafe are seen before the stop
// The pty lives in a private temp folder removed with the session.
#include <memory>
#include <string>
#include <vector>

#include "executive/flight/vehicle_source.hpp"
#include "modules/core/params.hpp"
#include "modules/core/state.hpp"
#include "rt_tools/child_process.hpp"

namespace agi {

struct VehicleParams {
  std::vector<std::string> args;
  bool pty_by_host{false};
  int baud{1000000};
  double link_timeout{0.1};
  int mocap_port{45454};
  bool mocap_stamp_sent{false};
  bool feedback{true};  ///< feedback: serial
  double start_timeout{10.0};
  double cut_link_at{-1.0};
  double stop_grace{3.0};
  double linger{0.5};

  static VehicleParams fromParams(const ParamNode& node);
};

class VehicleSession {
 public:
  explicit VehicleSession(VehicleParams params);
  ~VehicleSession();
  VehicleSession(const VehicleSession&) = delete;
  VehicleSession& operator=(const VehicleSession&) = delete;

  /// The serial bridges' sink and status (exist from construction; the link opens in start()).
  links::SerialLink& link() { return *link_; }
  SerialVehicleStatus& status() { return status_; }
  VehicleSource& source() { return *source_; }
  const VehicleParams& params() const { return params_; }

  /// Binds the mocap port, starts the process (logs in log_dir/vehicle.{out,err}.log), waits for its pty and
  /// opens the link, then waits for the first feedback. Throws std::runtime_error naming what failed.
  void start(const std::string& log_dir, const QuadState& start_state);
  /// Non-RT, often, with the executive time: the host-side cut at cut_link_at.
  void poll(double t);
  /// Stops the process (SIGTERM, stop_grace, SIGKILL), then the link. Idempotent.
  void stop();

  /// "exit code 0", "killed by signal 9 (Killed)", "running" or "" before start.
  std::string exitDescription() const { return exit_; }
  /// The process's last lines of stdout (its exit report), at most 2000 characters.
  const std::string& report() const { return report_; }
  bool cutByHost() const { return cut_done_; }
  links::MocapReceiverCounters mocapCounters() const { return mocap_->counters(); }
  double cutAt() const { return cut_t_; }

 private:
  std::string expand(const std::string& arg, const QuadState& start_state) const;

  VehicleParams params_;
  rt::TempDir dir_{"agi_vehicle"};
  std::string pty_path_;
  int host_master_{-1};
  int host_slave_{-1};
  std::unique_ptr<links::SerialLink> link_;
  std::unique_ptr<links::MocapReceiver> mocap_;
  SerialVehicleStatus status_;
  std::unique_ptr<VehicleSource> source_;
  std::unique_ptr<rt::ChildProcess> process_;
  std::string stdout_path_;
  std::string exit_;
  std::string report_;
  bool cut_done_{false};
  double cut_t_{NAN};
};

}  // namespace agi
