#pragma once
// The tracer: tracepoints into per-thread lock-free rings (DESIGN.md, rt_tools).
//
//   RT thread(s)                          drain thread (non-RT)
//   trace::point(e, id, sim_ns, arg)  ->  ThreadRing (one producer, one consumer)  ->  Tracer::drain(f) -> file
//
// A tracepoint on the real-time path is: one thread-local load (the thread's ring, null when the thread is not
// traced), one relaxed load of the tracer's switch, a vDSO read of CLOCK_MONOTONIC, a 32-byte store and a release
// store of the head. No allocation, no lock, no syscall, never blocks: a full ring drops the record and counts it.
// The producer keeps a cached copy of the consumer's tail, so it reads the consumer's cache line only when the
// ring looks full (the common push touches no shared line but its own head).
//
// Threads attach before their loop starts (attachThisThread allocates the ring). Rings belong to the tracer and
// outlive their threads: a thread that ended leaves its records for the drain. One process-wide tracer, as for
// any tracing framework: tracepoints sit in code that should not carry a tracer handle through every call.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rt_tools/trace/trace_event.hpp"

namespace agi::trace {

/// CLOCK_MONOTONIC [ns] (a vDSO read, no syscall on Linux with a TSC clocksource).
inline std::int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// One thread's ring: single producer (the thread), single consumer (the drain). Capacity a power of two.
class ThreadRing {
 public:
  ThreadRing(std::uint16_t index, std::string name, std::size_t capacity);
  ThreadRing(const ThreadRing&) = delete;
  ThreadRing& operator=(const ThreadRing&) = delete;

  /// Producer. False (and counted) when full.
  bool push(const Record& r) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= capacity_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= capacity_) {
        dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = r;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer: pops up to `max` records into `out`; returns how many.
  std::size_t pop(Record* out, std::size_t max) noexcept;

  std::uint16_t index() const { return index_; }
  const std::string& name() const { return name_; }
  std::size_t capacity() const { return capacity_; }
  /// Records dropped because the ring was full (any thread may read).
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  /// Records accepted so far.
  std::uint64_t written() const { return head_.load(std::memory_order_acquire); }
  /// Set by Tracer::resetForTest: tracepoints of its thread are ignored (see there).
  void retire() noexcept { retired_.store(true, std::memory_order_relaxed); }
  bool retired() const noexcept { return retired_.load(std::memory_order_relaxed); }

 private:
  const std::uint16_t index_;
  const std::string name_;
  const std::size_t capacity_;
  const std::size_t mask_;
  std::unique_ptr<Record[]> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};
  std::uint64_t cached_tail_{0};  // producer's copy of tail_
  std::atomic<std::uint64_t> dropped_{0};  // written by the producer only
  std::atomic<bool> retired_{false};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
};

class Tracer {
 public:
  static Tracer& instance();

  /// Non-RT. Gives the calling thread a ring of at least `capacity` records named `name` (shown in exports);
  /// its tracepoints go there from now on. Attaching again returns the thread's ring unchanged.
  ThreadRing& attachThisThread(const std::string& name, std::size_t capacity = std::size_t{1} << 16);
  /// The calling thread's tracepoints are ignored from now on (its ring stays for the drain).
  static void detachThisThread() noexcept;

  /// The global switch (off at start). Tracepoints of attached threads record only while it is on.
  void setEnabled(bool on) noexcept { enabled_.store(on, std::memory_order_relaxed); }
  bool enabled() const noexcept { return enabled_.load(std::memory_order_relaxed); }

  /// Consumer (one drain thread at a time): pops every ring's records into f(const ThreadRing&, const Record*,
  /// std::size_t n), in chunks of up to `chunk` records. Returns the number of records drained.
  template <class F>
  std::size_t drain(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);  // against attach (non-RT side only)
    std::size_t total = 0;
    for (auto& ring : rings_) {
      std::size_t n;
      while ((n = ring->pop(scratch_.data(), scratch_.size())) > 0) {
        f(static_cast<const ThreadRing&>(*ring), scratch_.data(), n);
        total += n;
      }
    }
    return total;
  }
  /// Every ring so far, in attach order (index = position). For headers and drop counts.
  template <class F>
  void forEachRing(F&& f) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& ring : rings_) f(static_cast<const ThreadRing&>(*ring));
  }
  /// Forgets every ring (tests). Threads attached before are detached in effect: their rings are retired (kept
  /// alive, never drained again) and attachThisThread gives them a new one.
  void resetForTest();

 private:
  Tracer();
  std::atomic<bool> enabled_{false};
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<ThreadRing>> rings_;
  std::vector<std::unique_ptr<ThreadRing>> retired_;  // resetForTest: a stale thread-local may still point here
  std::vector<Record> scratch_;
};

namespace detail {
inline thread_local ThreadRing* t_ring = nullptr;
}  // namespace detail

/// The tracepoint (RT-safe). sim_ns: the executive's time of what it describes (0 when none).
inline void point(Event e, std::uint64_t id = 0, std::int64_t sim_ns = 0, std::uint32_t arg = 0) noexcept {
  ThreadRing* ring = detail::t_ring;
  if (ring == nullptr || !Tracer::instance().enabled()) return;
  ring->push(Record{monotonicNs(), sim_ns, id, static_cast<std::uint16_t>(e), ring->index(), arg});
}
/// The same with a stamp the caller has read already (a stage that times itself reads the clock once).
inline void pointAt(std::int64_t t_ns, Event e, std::uint64_t id = 0, std::int64_t sim_ns = 0,
                    std::uint32_t arg = 0) noexcept {
  ThreadRing* ring = detail::t_ring;
  if (ring == nullptr || !Tracer::instance().enabled()) return;
  ring->push(Record{t_ns, sim_ns, id, static_cast<std::uint16_t>(e), ring->index(), arg});
}
/// Whether the calling thread records now (to skip work that only feeds tracepoints).
inline bool active() noexcept {
  return detail::t_ring != nullptr && Tracer::instance().enabled();
}
/// Seconds of executive time -> trace nanoseconds.
inline std::int64_t simNs(double t) noexcept { return static_cast<std::int64_t>(t * 1e9 + (t >= 0 ? 0.5 : -0.5)); }

}  // namespace agi::trace
