#include "executive/links/serial_link.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>

#include "hardware/serial_port.hpp"
#include "modules/bridges/serial_bridge.hpp"
#include "rt_tools/trace/tracer.hpp"

namespace agi::links {

namespace proto = firmware::protocol;

SerialLink::SerialLink(SerialLinkParams params)
    : params_(std::move(params)), tx_(params_.tx_frames), rx_(params_.rx_feedback) {}

SerialLink::~SerialLink() { close(); }

bool SerialLink::open(std::string* error) {
  const hardware::PortResult port = hardware::openSerialPort(params_.port, params_.baud, 2);  // the link's 8N2
  if (!port.ok()) {
    *error = port.error;
    return false;
  }
  adopt(port.fd);
  return true;
}

void SerialLink::adopt(int fd) {
  close();
  fd_ = fd;
  stop_.store(false);
  reader_ = std::thread([this] { readerLoop(); });
  writer_ = std::thread([this] { writerLoop(); });
}

void SerialLink::close() {
  stop_.store(true, std::memory_order_release);
  if (reader_.joinable()) reader_.join();
  if (writer_.joinable()) writer_.join();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialLink::write(std::span<const std::uint8_t> frame, std::uint64_t command_id) noexcept {
  if (frame.size() > proto::kMaxFrameSize) return false;
  TxFrame f;
  f.size = static_cast<std::uint16_t>(frame.size());
  f.command_id = command_id;
  for (std::size_t i = 0; i < frame.size(); ++i) f.bytes[i] = frame[i];
  if (!tx_.tryPush(f)) return false;  // full: counted by the ring
  if (command_id != 0) trace::point(trace::Event::kFrameQueued, command_id, 0, f.size);
  return true;
}

void SerialLink::writerLoop() {
  TxFrame f;
  bool traced = false;
  while (!stop_.load(std::memory_order_acquire)) {
    if (!traced && trace::Tracer::instance().enabled()) {
      // A ring of its own (allocates: this thread is not the tick's); 16 Ki records are 30 s of 500 Hz commands
      // between two drains, which come every few ms.
      trace::Tracer::instance().attachThisThread("serial_writer", std::size_t{1} << 14);
      traced = true;
    }
    if (!tx_.tryPop(&f)) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      continue;
    }
    if (cut_.load(std::memory_order_acquire)) continue;  // the wire is cut: frames vanish
    std::size_t done = 0;
    while (done < f.size && !stop_.load(std::memory_order_acquire)) {
      const ssize_t n = ::write(fd_, f.bytes.data() + done, f.size - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) {
        tx_write_errors_.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      // The other side is not reading fast enough: wait for room (only this thread waits, never the tick).
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 5);
    }
    if (done == f.size) {
      if (f.command_id != 0) trace::point(trace::Event::kFrameWritten, f.command_id, 0, f.size);
      tx_frames_.fetch_add(1, std::memory_order_relaxed);
      tx_bytes_.fetch_add(done, std::memory_order_relaxed);
    }
  }
}

void SerialLink::readerLoop() {
  std::array<std::uint8_t, 1024> buf{};
  std::array<proto::Container, 8> out{};
  while (!stop_.load(std::memory_order_acquire)) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 5);
    if (r <= 0) continue;
    if ((p.revents & (POLLHUP | POLLERR)) != 0 && (p.revents & POLLIN) == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // the other side is gone (pty hang-up)
      continue;
    }
    const ssize_t n = ::read(fd_, buf.data(), buf.size());
    if (n <= 0) continue;
    if (cut_.load(std::memory_order_acquire)) continue;
    const std::int64_t rx_ns = hostMonotonicNs();
    rx_bytes_.fetch_add(static_cast<std::uint64_t>(n), std::memory_order_relaxed);
    std::span<const std::uint8_t> rest(buf.data(), static_cast<std::size_t>(n));
    while (!rest.empty()) {
      const proto::FeedResult fr = decoder_.feed(rest, out);
      for (std::size_t i = 0; i < fr.containers_written; ++i) {
        feedback_.decode(out[i], rx_ns, [this](const SerialFeedback& fb) { rx_.tryPush(fb); });
      }
      rx_frames_.fetch_add(fr.containers_written, std::memory_order_relaxed);
      rest = rest.subspan(fr.bytes_consumed);
      if (fr.status == proto::FeedStatus::kOk) break;
    }
    const proto::FrameDecoderCounters& c = decoder_.counters();
    rx_corrupt_.store(c.frames_rejected(), std::memory_order_relaxed);
    rx_garbage_.store(c.bytes_dropped, std::memory_order_relaxed);
    feedback_count_.store(feedback_.counters().feedback, std::memory_order_relaxed);
    unsynced_.store(feedback_.counters().unsynced, std::memory_order_relaxed);
    echoes_.store(feedback_.counters().timesync_echoes, std::memory_order_relaxed);
  }
}

SerialLinkCounters SerialLink::counters() const {
  SerialLinkCounters c;
  c.tx_bytes = tx_bytes_.load(std::memory_order_relaxed);
  c.tx_frames = tx_frames_.load(std::memory_order_relaxed);
  c.tx_dropped = tx_.dropped();
  c.tx_write_errors = tx_write_errors_.load(std::memory_order_relaxed);
  c.rx_bytes = rx_bytes_.load(std::memory_order_relaxed);
  c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  c.rx_dropped = rx_.dropped();
  c.rx_corrupt = rx_corrupt_.load(std::memory_order_relaxed);
  c.rx_garbage_bytes = rx_garbage_.load(std::memory_order_relaxed);
  c.feedback = feedback_count_.load(std::memory_order_relaxed);
  c.unsynced = unsynced_.load(std::memory_order_relaxed);
  c.timesync_echoes = echoes_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace agi::links
