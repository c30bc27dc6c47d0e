#pragma once
// Subscriber<T>: take samples a Publisher<T> of another (or this) process published, without waiting.
//
//   ipc::Subscriber<ipc::StateEstimate> sub(ipc::topics::kStateEstimate);  // set-up: after Runtime::init
//   ipc::StateEstimate est;
//   if (sub.takeNewest(&est)) { ... }                                     // RT: copies the newest, drops older
//   if (sub.ageNs(ipc::monotonicNowNs()) > max_age_ns) { ... }              // staleness
//
//   ipc::Subscriber<ipc::CameraFrame> cam(ipc::topics::kCamera, {.queue_capacity = 2});
//   if (auto frame = cam.takeNewestView()) { use(frame->data, frame->payload_bytes); }  // zero-copy; the chunk
//                                                                          // is held until `frame` goes away
//
// takeNewest / takeNewestView drain the queue: every queued sample is taken, all but the newest are released
// (counted as skipped) and the newest is returned. takeNext / takeNextView return the oldest queued sample (for
// consumers that need every sample, e.g. IMU batches). All four return false / an empty view when nothing new
// came, and never block.
//
// What is counted (stats()):
//   received   samples taken from the queue, of the right type
//   skipped    taken by takeNewest* and released unseen because a newer one was queued behind them
//   lost       gaps in the publisher's sequence numbers: samples iceoryx's queue dropped when it was full
//              (DISCARD_OLDEST_DATA: the publisher is never blocked). Counted from the first sample received and
//              against one publisher (pid): a new pid starts a new count (publisher_changes + 1), so a crashed and
//              restarted publisher is one change, not a gap. A failed loan is never published nor numbered.
//   rejected   samples of another type id or size (a process built from other headers); released unread
//   too_many_held  takes refused because this subscriber holds too many views (iceoryx's limit: 256)
// lastHeader() is the header of the newest sample returned; sequence 0 before the first.
//
// iceoryx shows no error when a publisher dies: connected() stays true until RouDi has noticed (1.5 s without
// keep-alives), and then the subscriber waits for a new offer. Staleness is the stamps' business.
//
// RT: the takes do not allocate and take no lock: iceoryx's take pops from the subscriber queue lock-free and
// records the chunk in the port's used-chunk list; release decrements the chunk's reference count and, for the
// last reference, pushes the chunk back to the mempool's lock-free free list. A drain takes at most
// queue-capacity samples. One thread per Subscriber at a time; views must not outlive their Subscriber.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "ipc/message_header.hpp"
#include "ipc/port.hpp"
#include "ipc/topics.hpp"

namespace agi::ipc {

struct SubscriberOptions {
  /// Samples queued for this subscriber before the oldest is dropped, in [1, 256]. Each is a chunk held.
  std::uint64_t queue_capacity{4};
  /// Samples of the publisher's history delivered on connecting (0: only new ones).
  std::uint64_t history_request{1};
};

struct SubscriberStats {
  std::uint64_t received{0};
  std::uint64_t skipped{0};
  std::uint64_t lost{0};
  std::uint64_t rejected{0};
  std::uint64_t publisher_changes{0};
  std::uint64_t too_many_held{0};
};

template <IpcMessage T>
class Subscriber {
  static_assert(offsetof(T, header) == 0, "a message starts with its MessageHeader");

 public:
  /// A sample held in shared memory (zero-copy); move-only; releases its chunk when destroyed or release()d.
  class View {
   public:
    View() = default;
    View(View&& o) noexcept : port_(std::exchange(o.port_, nullptr)), value_(std::exchange(o.value_, nullptr)) {}
    View& operator=(View&& o) noexcept {
      if (this != &o) {
        release();
        port_ = std::exchange(o.port_, nullptr);
        value_ = std::exchange(o.value_, nullptr);
      }
      return *this;
    }
    View(const View&) = delete;
    View& operator=(const View&) = delete;
    ~View() { release(); }

    explicit operator bool() const noexcept { return value_ != nullptr; }
    const T* get() const noexcept { return value_; }
    const T* operator->() const noexcept { return value_; }
    const T& operator*() const noexcept { return *value_; }
    void release() noexcept {
      if (value_ != nullptr) port_->release(value_);
      port_ = nullptr;
      value_ = nullptr;
    }

   private:
    friend class Subscriber;
    View(detail::SubscriberPort* port, const T* value) : port_(port), value_(value) {}
    detail::SubscriberPort* port_{nullptr};
    const T* value_{nullptr};
  };

  /// Set-up (allocates, talks to RouDi): subscribes. Throws IpcError without a Runtime or with a bad capacity.
  explicit Subscriber(const Topic<T>& topic, const SubscriberOptions& options = {})
      : port_(detail::TopicName{topic.service, topic.instance, topic.event}, options.queue_capacity,
              options.history_request) {}
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  /// RT: copies the newest sample into *out and returns true; false (and *out untouched) when none came.
  bool takeNewest(T* out) noexcept {
    const T* newest = drain();
    if (newest == nullptr) return false;
    std::memcpy(static_cast<void*>(out), newest, sizeof(T));
    port_.release(newest);
    return true;
  }
  /// RT: the newest sample, held (zero-copy); empty when none came.
  View takeNewestView() noexcept {
    const T* newest = drain();
    return newest == nullptr ? View() : View(&port_, newest);
  }
  /// RT: copies the oldest queued sample into *out; false when the queue is empty.
  bool takeNext(T* out) noexcept {
    const T* next = takeOne();
    if (next == nullptr) return false;
    std::memcpy(static_cast<void*>(out), next, sizeof(T));
    port_.release(next);
    return true;
  }
  /// RT: the oldest queued sample, held; empty when the queue is empty.
  View takeNextView() noexcept {
    const T* next = takeOne();
    return next == nullptr ? View() : View(&port_, next);
  }

  /// Subscribed to an offering publisher (RouDi's discovery connects within about 100 ms of both existing).
  bool connected() const noexcept { return port_.connected(); }
  const SubscriberStats& stats() const noexcept { return stats_; }
  const MessageHeader& lastHeader() const noexcept { return last_; }
  /// Age at now_ns (monotonicNowNs()) of the newest sample taken so far, from its publish stamp [ns]; INT64_MAX
  /// before the first. The staleness check of a consumer: ageNs(now) > bound.
  std::int64_t ageNs(std::int64_t now_ns) const noexcept {
    return last_.sequence == 0 ? std::numeric_limits<std::int64_t>::max() : now_ns - last_.stamp_ns;
  }
  /// iceoryx's own flag: its queue dropped a sample since the last call (lost counts them).
  bool hasMissedData() noexcept { return port_.hasMissedData(); }
  detail::SubscriberPort& port() noexcept { return port_; }

 private:
  /// The next valid sample from the queue (rejecting and counting others), or nullptr.
  const T* takeOne() noexcept {
    for (std::uint64_t i = 0; i <= port_.queueCapacity(); ++i) {
      const void* payload = nullptr;
      std::uint32_t size = 0;
      const detail::TakeResult r = port_.take(&payload, &size);
      if (r == detail::TakeResult::kEmpty) return nullptr;
      if (r == detail::TakeResult::kTooManyHeld) {
        ++stats_.too_many_held;
        return nullptr;
      }
      const T* sample = static_cast<const T*>(payload);
      if (size != sizeof(T) || sample->header.type_id != T::kTypeId) {
        ++stats_.rejected;
        port_.release(payload);
        continue;
      }
      account(sample->header);
      return sample;
    }
    return nullptr;
  }

  /// Takes everything queued (up to the queue capacity), keeps the newest, releases the rest.
  const T* drain() noexcept {
    const T* newest = nullptr;
    for (std::uint64_t i = 0; i < port_.queueCapacity(); ++i) {
      const T* next = takeOne();
      if (next == nullptr) break;
      if (newest != nullptr) {
        ++stats_.skipped;
        port_.release(newest);
      }
      newest = next;
    }
    return newest;  // account() left last_ at its header
  }

  void account(const MessageHeader& h) noexcept {
    ++stats_.received;
    if (tracked_pid_ != h.publisher_pid || h.sequence <= tracked_sequence_) {
      if (tracked_pid_ != 0) ++stats_.publisher_changes;
      tracked_pid_ = h.publisher_pid;
    } else {
      stats_.lost += h.sequence - tracked_sequence_ - 1;
    }
    tracked_sequence_ = h.sequence;
    last_ = h;
  }

  detail::SubscriberPort port_;
  SubscriberStats stats_;
  MessageHeader last_{};
  std::uint32_t tracked_pid_{0};
  std::uint64_t tracked_sequence_{0};
};

}  // namespace agi::ipc
