#pragma once
// The motion-capture datagrams of the vehicle process (modules/bridges/mocap_packet.hpp: measured pose and, for
// judging only, the truth), received on a UDP socket bound to 127.0.0.1:port by a thread of its own and handed
// to the tick through an SPSC ring. The tick's side (drain, counters) never blocks, allocates or locks.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "executive/loop/rt_queues.hpp"
#include "modules/bridges/mocap_packet.hpp"

namespace agi::links {

struct MocapDatagram {
  bridges::MocapPacket packet;
  std::int64_t rx_ns{0};  ///< host CLOCK_MONOTONIC when it was read [ns]
};

struct MocapReceiverCounters {
  std::uint64_t packets{0};    ///< decoded
  std::uint64_t bad{0};        ///< short, bad magic, version or CRC
  /// Why the newest bad datagram was refused (kOk while none was): the summary names it, so that a vehicle
  /// process of an older packet version shows as such rather than as "no poses".
  bridges::MocapDecodeStatus last_bad{bridges::MocapDecodeStatus::kOk};
  std::uint64_t dropped{0};    ///< the tick's ring was full
};

class MocapReceiver {
 public:
  explicit MocapReceiver(std::size_t capacity = 1024) : ring_(capacity) {}
  ~MocapReceiver() { close(); }
  MocapReceiver(const MocapReceiver&) = delete;
  MocapReceiver& operator=(const MocapReceiver&) = delete;

  /// Binds 127.0.0.1:port (0: any free port, see port()) and starts the thread. False with `error`.
  bool open(std::uint16_t port, std::string* error);
  void close();
  std::uint16_t port() const { return port_; }
  /// From now on datagrams are read and thrown away (a cut link).
  void cut() { cut_.store(true, std::memory_order_release); }

  template <class F>
  std::size_t drain(F&& f) noexcept {
    MocapDatagram d;
    std::size_t n = 0;
    while (ring_.tryPop(&d)) {
      f(d);
      ++n;
    }
    return n;
  }
  MocapReceiverCounters counters() const;

 private:
  void loop();
  int fd_{-1};
  std::uint16_t port_{0};
  SpscRing<MocapDatagram> ring_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> cut_{false};
  std::atomic<std::uint64_t> packets_{0}, bad_{0};
  std::atomic<bridges::MocapDecodeStatus> last_bad_{bridges::MocapDecodeStatus::kOk};
  std::thread thread_;
};

}  // namespace agi::links
