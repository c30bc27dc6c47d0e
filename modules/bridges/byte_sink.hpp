#pragma once
// Where a hardware bridge hands its encoded frames: the port I/O behind it (executive/links) implements it.
// write() is called on the tick's thread: it must not block, allocate or lock. A frame that does not fit is
// refused (false) and counted by the sink; the bridge never retries it (the next tick sends a newer command).
#include <cstdint>
#include <span>

namespace agi {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  /// Queues one whole frame for the wire. False when it does not fit (the frame is dropped, not split).
  /// command_id: the Command::id the frame carries (the trace's command id, rt_tools/trace/trace_event.hpp), so
  /// that a traced link can stamp the frame's way to the wire; 0 for a frame of no command (time sync).
  virtual bool write(std::span<const std::uint8_t> frame, std::uint64_t command_id) noexcept = 0;
};

}  // namespace agi
