#pragma once
// A byte stream cut back into fixed-size frames that carry no length or framing byte of their own (SBUS's 25
// bytes, the offboard packet's 43), for the receiving end of a serial line.
//
// Why: a receiver joins a line mid-frame, and a line drops or corrupts bytes; it must find the frame boundary
// again from the bytes alone. The rule: the oldest N bytes buffered are a frame when `valid` accepts them (start and
// end bytes for SBUS, the CRC for the offboard packet); else the oldest byte is dropped (counted as garbage) and
// the next offset is tried. Once aligned, a clean stream is consumed frame by frame without a drop. A validator
// with a weak check (SBUS: two fixed bytes) can lock onto a false boundary inside garbage; the next real frame
// ends it, because a false frame's successor fails the check.
// Fixed buffer of 2 N bytes, no allocation, no exceptions: real-time safe.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace agi {

struct FixedFrameStreamCounters {
  unsigned long long bytes{0};          ///< every byte pushed
  unsigned long long frames{0};         ///< frames handed on
  unsigned long long garbage_bytes{0};  ///< bytes dropped while looking for a boundary
};

template <std::size_t N>
class FixedFrameStream {
 public:
  /// Pushes bytes; calls on_frame(std::span<const std::uint8_t, N>) for each frame `valid` accepts, in order.
  template <typename Valid, typename OnFrame>
  void push(std::span<const std::uint8_t> bytes, Valid&& valid, OnFrame&& on_frame) {
    counters_.bytes += bytes.size();
    for (std::uint8_t b : bytes) {
      buffer_[size_++] = b;
      if (size_ < N) continue;
      const std::span<const std::uint8_t, N> frame(buffer_.data(), N);
      if (valid(frame)) {
        ++counters_.frames;
        on_frame(frame);
        size_ = 0;
      } else {
        ++counters_.garbage_bytes;
        std::memmove(buffer_.data(), buffer_.data() + 1, N - 1);
        size_ = N - 1;
      }
    }
  }
  /// Forgets a partial frame (a line that was cut and comes back).
  void reset() { size_ = 0; }
  const FixedFrameStreamCounters& counters() const { return counters_; }
  std::size_t buffered() const { return size_; }

 private:
  std::array<std::uint8_t, N> buffer_{};
  std::size_t size_{0};
  FixedFrameStreamCounters counters_;
};

}  // namespace agi
