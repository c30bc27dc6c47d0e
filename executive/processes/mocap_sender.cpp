#include "executive/processes/mocap_sender.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "hardware/serial_port.hpp"
#include "modules/bridges/mocap_packet.hpp"

namespace agi {
namespace {

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

MocapSender::~MocapSender() { hardware::closeFd(fd_); }

std::string MocapSender::open(int port) {
  port_ = port;
  if (port <= 0) return {};
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return std::string("mocap socket: ") + std::strerror(errno);
  addr_.sin_family = AF_INET;
  addr_.sin_port = htons(static_cast<std::uint16_t>(port));
  addr_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return {};
}

void MocapSender::send(const Pose& pose, const QuadState& x) {
  if (fd_ < 0) return;
  bridges::MocapPacket p;
  p.sequence = sequence_++;
  p.t_vehicle = pose.t;
  p.measured_p = {pose.p.x(), pose.p.y(), pose.p.z()};
  p.measured_q = {pose.q.w(), pose.q.x(), pose.q.y(), pose.q.z()};
  p.flags = pose.valid() ? bridges::kMocapFlagMeasuredValid : 0;
  // The truth now: the host judges at its tick, nearer to this moment than to the pose's (a mocap latency earlier).
  p.truth_t = x.t;
  p.truth_p = {x.p.x(), x.p.y(), x.p.z()};
  p.truth_q = {x.q.w(), x.q.x(), x.q.y(), x.q.z()};
  p.truth_v = {x.v.x(), x.v.y(), x.v.z()};
  p.truth_w = {x.w.x(), x.w.y(), x.w.z()};
  p.truth_f = {x.f(0), x.f(1), x.f(2), x.f(3)};
  p.sent_ns = monotonicNs();
  std::array<std::uint8_t, bridges::kMocapPacketSize> bytes{};
  if (!bridges::encode_mocap_packet(p, bytes)) {
    ++errors_;
    return;
  }
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&addr_),
                             sizeof addr_);
  if (n == static_cast<ssize_t>(bytes.size())) {
    ++sent_;
  } else {
    ++errors_;
  }
}

}  // namespace agi
