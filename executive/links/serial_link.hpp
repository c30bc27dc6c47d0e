#pragma once
// The port I/O of the serial bridge (modules/bridges/serial_bridge.hpp): a raw non-blocking serial port (or pty)
// with its own reader and writer threads, so that the tick never touches the fd.
//
//   tick --write(frame)--> SpscRing<TxFrame> --writer thread--> write(fd)        (full ring: counted, refused)
//   fd --reader thread: read, FrameDecoder, SerialFeedbackDecoder (time sync)--> SpscRing<SerialFeedback>
//        --drain() on the tick-->  the feedback, stamped in host CLOCK_MONOTONIC [ns]
// The tick's side (write, drain, counters) never blocks, allocates or locks. The threads wait in poll() with a
// short timeout (reader: 5 ms; writer: sleeps 100 us when its ring is empty), so stop() returns within ~10 ms.
// cut() stops both threads' traffic at once (a host-side link cut for tests and link-loss flights); the fd stays
// open until close().
//
// Trace (rt_tools/trace): a command's frame is `frame_queued` when the tick's write() took it and `frame_written`
// when the writer thread's write() took its last byte (id: the command's; `agi trace report`: stage serial_tx).
// The writer thread attaches to the tracer the first time it finds it enabled (off the tick, so the link may be
// opened before the trace starts); frames of no command (time sync) are not traced.
//
// Counters (atomics, any thread): bytes and frames each way, frames refused because the ring was full (tx) or
// feedback dropped because the tick did not drain (rx), corrupt frames and garbage bytes (the decoder's).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "executive/loop/rt_queues.hpp"
#include "firmware/protocol/frame_decoder.hpp"
#include "modules/bridges/byte_sink.hpp"
#include "modules/bridges/serial_feedback.hpp"

namespace agi::links {

struct SerialLinkParams {
  std::string port;             ///< device or pty path
  int baud{1000000};            ///< termios rate (a pty ignores it)
  std::size_t tx_frames{256};   ///< frames waiting for the writer (0.5 s at 500 Hz)
  std::size_t rx_feedback{1024};///< feedback messages waiting for the tick (2 s at 500 Hz)
};

struct SerialLinkCounters {
  std::uint64_t tx_bytes{0}, tx_frames{0};
  std::uint64_t tx_dropped{0};      ///< frames refused: the writer's ring was full
  std::uint64_t tx_write_errors{0}; ///< write() failures other than EAGAIN
  std::uint64_t rx_bytes{0}, rx_frames{0};  ///< bytes read, good containers decoded
  std::uint64_t rx_dropped{0};      ///< feedback the tick's ring had no room for
  std::uint64_t rx_corrupt{0};      ///< frames rejected by the decoder (COBS, length, CRC, mode, too long)
  std::uint64_t rx_garbage_bytes{0};///< bytes of those frames
  std::uint64_t feedback{0}, unsynced{0}, timesync_echoes{0};
};

class SerialLink final : public ByteSink {
 public:
  /// One frame on the wire (the largest the protocol writes).
  struct TxFrame {
    std::uint16_t size{0};
    std::uint64_t command_id{0};  ///< for the trace; 0: no command
    std::array<std::uint8_t, firmware::protocol::kMaxFrameSize> bytes{};
  };

  explicit SerialLink(SerialLinkParams params);
  ~SerialLink() override;
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  /// Opens the port (hardware::openSerialPort, raw 8N2 at params.baud) and starts the threads. False with `error` (names the port).
  bool open(std::string* error);
  /// Takes an fd opened elsewhere (raw, non-blocking; the link closes it) and starts the threads.
  void adopt(int fd);
  /// Stops the threads and closes the fd.
  void close();
  bool isOpen() const { return fd_ >= 0; }
  /// From now on nothing is written or read (threads keep running, idle).
  void cut() { cut_.store(true, std::memory_order_release); }
  bool isCut() const { return cut_.load(std::memory_order_acquire); }

  /// ByteSink, the tick's thread: queues the frame for the writer. False (counted) when the ring is full.
  bool write(std::span<const std::uint8_t> frame, std::uint64_t command_id) noexcept override;
  /// The tick's thread: pops every feedback received so far into f(const SerialFeedback&); returns how many.
  template <class F>
  std::size_t drain(F&& f) noexcept {
    SerialFeedback fb;
    std::size_t n = 0;
    while (rx_.tryPop(&fb)) {
      f(fb);
      ++n;
    }
    return n;
  }

  SerialLinkCounters counters() const;
  const SerialLinkParams& params() const { return params_; }

 private:
  void readerLoop();
  void writerLoop();

  SerialLinkParams params_;
  int fd_{-1};
  SpscRing<TxFrame> tx_;
  SpscRing<SerialFeedback> rx_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> cut_{false};
  // Reader thread only.
  firmware::protocol::FrameDecoder decoder_;
  SerialFeedbackDecoder feedback_;
  // Counters written by one thread each, read by any.
  std::atomic<std::uint64_t> tx_bytes_{0}, tx_frames_{0}, tx_write_errors_{0};
  std::atomic<std::uint64_t> rx_bytes_{0}, rx_frames_{0}, rx_corrupt_{0}, rx_garbage_{0};
  std::atomic<std::uint64_t> feedback_count_{0}, unsynced_{0}, echoes_{0};
  std::thread reader_;
  std::thread writer_;
};

}  // namespace agi::links
