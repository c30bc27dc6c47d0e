#include "executive/links/mocap_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "modules/bridges/serial_bridge.hpp"

namespace agi::links {

bool MocapReceiver::open(std::uint16_t port, std::string* error) {
  close();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    *error = std::string("mocap: socket: ") + std::strerror(errno);
    return false;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    *error = "mocap: bind 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  stop_.store(false);
  thread_ = std::thread([this] { loop(); });
  return true;
}

void MocapReceiver::close() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void MocapReceiver::loop() {
  std::array<std::uint8_t, 512> buf{};
  while (!stop_.load(std::memory_order_acquire)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 5) <= 0) continue;
    for (;;) {
      const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n < 0) break;
      if (cut_.load(std::memory_order_acquire)) continue;
      MocapDatagram d;
      d.rx_ns = hostMonotonicNs();
      const bridges::MocapDecodeStatus status =
          bridges::decode_mocap_packet(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)), d.packet);
      if (status != bridges::MocapDecodeStatus::kOk) {
        last_bad_.store(status, std::memory_order_relaxed);
        bad_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      packets_.fetch_add(1, std::memory_order_relaxed);
      ring_.tryPush(d);
    }
  }
}

MocapReceiverCounters MocapReceiver::counters() const {
  MocapReceiverCounters c;
  c.packets = packets_.load(std::memory_order_relaxed);
  c.bad = bad_.load(std::memory_order_relaxed);
  c.last_bad = last_bad_.load(std::memory_order_relaxed);
  c.dropped = ring_.dropped();
  return c;
}

}  // namespace agi::links
