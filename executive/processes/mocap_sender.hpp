#pragma once
// What a vehicle process's motion-capture system sees, as UDP datagrams to the host on 127.0.0.1
// (modules/bridges/mocap_packet.hpp): each pose of the sensor suite with its measurement time, and the
// simulator's truth at the moment of sending (for judging only).
//
// send() does one non-blocking sendto and no allocation: it runs inside the vehicle's 1 kHz loop.
#include <netinet/in.h>

#include <cstdint>
#include <string>

#include "modules/core/sensors.hpp"
#include "modules/core/state.hpp"

namespace agi {

class MocapSender {
 public:
  MocapSender() = default;
  ~MocapSender();
  MocapSender(const MocapSender&) = delete;
  MocapSender& operator=(const MocapSender&) = delete;

  /// A UDP socket to 127.0.0.1:port (port 0: no sender, send() does nothing). Empty on success, else the error.
  std::string open(int port);
  /// One datagram: the pose (measured at pose.t, vehicle time [s]) and the truth `now` (its t the vehicle time now).
  void send(const Pose& pose, const QuadState& now);

  int port() const { return port_; }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t errors() const { return errors_; }

 private:
  int fd_{-1};
  int port_{0};
  sockaddr_in addr_{};
  std::uint64_t sequence_{0};
  std::uint64_t sent_{0};
  std::uint64_t errors_{0};
};

}  // namespace agi
