#pragma once
// The measurements of a vehicle that lives elsewhere, for the tick (MeasurementSource): the serial link's
// feedback (IMU, rotor speeds, battery, the FC's control mode) and the vehicle process's motion-capture
// datagrams (pose; truth for judging only).
//
// Clocks: feedback is stamped in host CLOCK_MONOTONIC by the link's time sync; the executive's t = 0 is the host
// time of the first poll minus that poll's t (epoch). A mocap datagram's t_vehicle [s] is the vehicle's clock,
// which is the flight controller's (the vehicle process runs one clock for both): it is mapped to host time with
// the newest synced feedback's offset (host_ns - fc_ns); before the first synced feedback datagrams are
// dropped (counted). `mocap_stamp: sent` stamps them with their sent_ns instead (no latency correction).
// Truth: each datagram carries the truth at the moment it was sent (truth_t, the vehicle's clock, mapped as
// t_vehicle is; under `mocap_stamp: sent`, sent_ns), kept in a short history and interpolated to the tick's time
// (linear in p, v, w; slerp in q); past the newest (the remainder of one mocap period) extrapolated by up to
// 0.1 s: p with v and a (a from the last two points), q with the body rates w.
// Without feedback (feedback: none) the mocap datagrams are what shows the vehicle alive: their arrival times
// stand in for the feedback's below.
// Link loss: no feedback for link_timeout [s] after the first one -> the link is lost (latched): the status the
// serial bridges read says so, and the detection time (executive time and host ns) is kept for the summary.
#include <array>
#include <atomic>
#include <cstdint>

#include "executive/links/mocap_receiver.hpp"
#include "executive/links/serial_link.hpp"
#include "executive/runtime/measurement_source.hpp"
#include "modules/bridges/serial_vehicle_status.hpp"

namespace agi {

inline constexpr double kMaxTruthExtrapolation = 0.1;  ///< [s] the truth is held beyond this past the newest datagram

struct VehicleSourceParams {
  double link_timeout{0.1};   ///< [s] no feedback this long: link lost
  bool mocap_stamp_sent{false};
  /// false: no FEEDBACK comes over the line (SBUS, offboard): the link is lost when mocap datagrams stop.
  bool feedback{true};
};

struct VehicleLinkLoss {
  bool lost{false};
  double detected_t{NAN};            ///< executive time of the tick that saw it [s]
  double last_feedback_t{NAN};       ///< executive time the last feedback was read [s]
  std::int64_t detected_host_ns{0};  ///< host CLOCK_MONOTONIC of the detection
};

class VehicleSource final : public MeasurementSource {
 public:
  VehicleSource(VehicleSourceParams params, links::SerialLink& link, links::MocapReceiver* mocap,
                SerialVehicleStatus& status);
  void poll(double t, MeasurementSink& sink) noexcept override;

  /// Any thread.
  VehicleLinkLoss linkLoss() const;
  std::uint64_t posesFed() const { return poses_.load(std::memory_order_relaxed); }
  std::uint64_t imuFed() const { return imus_.load(std::memory_order_relaxed); }
  std::uint64_t mocapUnsynced() const { return mocap_unsynced_.load(std::memory_order_relaxed); }
  /// Host ns of executive time 0 (0 before the first poll).
  std::int64_t epochNs() const { return epoch_ns_.load(std::memory_order_relaxed); }

 private:
  struct TruthPoint {
    double t{NAN};
    QuadState state;
  };
  void addTruth(double t, const bridges::MocapPacket& p);
  QuadState truthAt(double t) const;

  VehicleSourceParams params_;
  links::SerialLink& link_;
  links::MocapReceiver* mocap_;
  SerialVehicleStatus& status_;
  std::int64_t timeout_ns_;
  std::atomic<std::int64_t> epoch_ns_{0};
  bool have_feedback_{false};
  std::int64_t last_rx_ns_{0};
  bool have_offset_{false};
  std::int64_t fc_to_host_ns_{0};  ///< host_ns - fc_ns of the newest synced feedback
  Vector4 last_speeds_{Vector4::Zero()};
  std::array<TruthPoint, 64> truth_{};
  std::size_t truth_count_{0};
  std::size_t truth_head_{0};  ///< next slot
  // Read by other threads.
  std::atomic<bool> lost_{false};
  std::atomic<double> lost_t_{NAN};
  std::atomic<double> last_feedback_t_{NAN};
  std::atomic<std::int64_t> lost_host_ns_{0};
  std::atomic<std::uint64_t> poses_{0}, imus_{0}, mocap_unsynced_{0};
};

}  // namespace agi
