#pragma once
// Publisher<T>: loan a sample in shared memory, fill it in place, publish it. Nothing is copied or serialised: the
// subscribers read the very bytes written here.
//
//   ipc::Publisher<ipc::StateEstimate> pub(ipc::topics::kStateEstimate);   // set-up: after Runtime::init
//   auto sample = pub.loan();                                              // RT: a chunk, or empty
//   if (sample) {
//     ipc::toIpc(state, *sample);
//     sample->header.source_stamp_ns = imu_stamp_ns;                       // optional, else = stamp_ns
//     sample.publish();                                                    // stamps and hands it over
//   }
//
// publish() writes the header: sequence (+1 per sample, from 1), stamp_ns (CLOCK_MONOTONIC now), publisher_pid,
// type_id; source_stamp_ns is the producer's, and becomes stamp_ns when left 0.
//
// Failure is a value, never a block: loan() is empty when the sample's mempool is exhausted or this publisher
// already has 8 loans out (iceoryx's MAX_CHUNKS_ALLOCATED_PER_PUBLISHER_SIMULTANEOUSLY); loanFailures() counts.
// A Sample that is destroyed unpublished returns its chunk. A slow subscriber never blocks publish(): both queue
// policies are DISCARD_OLDEST_DATA (port.hpp).
//
// RT: loan() and publish() do not allocate and take no lock of ours. Inside iceoryx, loan() pops a chunk from the
// mempool's lock-free free list; publish() locks the publisher port's process-shared mutex (iceoryx's
// ThreadSafePolicy, shared with RouDi when it connects or removes a subscriber) and, per subscriber, that queue's
// mutex to wake a waiting WaitSet, and pushes into each queue lock-free. Uncontended these are futex-free atomic
// operations; they can wait only while RouDi changes this port's connections (a subscriber coming or going).
// One thread per Publisher at a time (iceoryx ports are not thread-safe).
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>

#include <unistd.h>

#include "ipc/message_header.hpp"
#include "ipc/port.hpp"
#include "ipc/topics.hpp"

namespace agi::ipc {

struct PublisherOptions {
  /// Samples kept for subscribers that connect later (they get up to their history_request of them). Costs
  /// `history` chunks of the pool while the publisher lives.
  std::uint64_t history{1};
};

template <IpcMessage T>
class Publisher {
  static_assert(offsetof(T, header) == 0, "a message starts with its MessageHeader");

 public:
  /// A loaned chunk holding a default-constructed T; move-only.
  class Sample {
   public:
    Sample() = default;
    Sample(Sample&& o) noexcept : owner_(std::exchange(o.owner_, nullptr)), value_(std::exchange(o.value_, nullptr)) {}
    Sample& operator=(Sample&& o) noexcept {
      if (this != &o) {
        reset();
        owner_ = std::exchange(o.owner_, nullptr);
        value_ = std::exchange(o.value_, nullptr);
      }
      return *this;
    }
    Sample(const Sample&) = delete;
    Sample& operator=(const Sample&) = delete;
    ~Sample() { reset(); }

    explicit operator bool() const noexcept { return value_ != nullptr; }
    T* get() const noexcept { return value_; }
    T* operator->() const noexcept { return value_; }
    T& operator*() const noexcept { return *value_; }

    /// Stamps the header and publishes; the sample is empty afterwards. False when it was empty.
    bool publish() noexcept {
      if (value_ == nullptr) return false;
      owner_->publishLoaned(value_);
      owner_ = nullptr;
      value_ = nullptr;
      return true;
    }
    /// Gives the chunk back unpublished.
    void reset() noexcept {
      if (value_ != nullptr) owner_->port_.release(value_);
      owner_ = nullptr;
      value_ = nullptr;
    }

   private:
    friend class Publisher;
    Sample(Publisher* owner, T* value) : owner_(owner), value_(value) {}
    Publisher* owner_{nullptr};
    T* value_{nullptr};
  };

  /// Set-up (allocates, talks to RouDi): offers the topic. Throws IpcError without a Runtime.
  explicit Publisher(const Topic<T>& topic, const PublisherOptions& options = {})
      : port_(detail::TopicName{topic.service, topic.instance, topic.event}, options.history),
        pid_(static_cast<std::uint32_t>(::getpid())) {}
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// RT: a chunk with a default-initialised T (`new (chunk) T`: fields with initializers are set, a payload
  /// array without one, CameraFrame::data, is not touched), or an empty Sample.
  Sample loan() noexcept {
    void* chunk = port_.loan(static_cast<std::uint32_t>(sizeof(T)), static_cast<std::uint32_t>(alignof(T)));
    if (chunk == nullptr) {
      ++loan_failures_;
      return {};
    }
    return Sample(this, ::new (chunk) T);
  }

  /// RT: loan, copy `value` into the chunk, publish (for small messages). False when the loan failed.
  bool publishCopy(const T& value) noexcept {
    Sample s = loan();
    if (!s) return false;
    *s = value;
    return s.publish();
  }

  /// Whether a subscriber is connected (RouDi's discovery connects them within about 100 ms).
  bool hasSubscribers() const noexcept { return port_.hasSubscribers(); }
  /// Samples published; the sequence number of the last one.
  std::uint64_t published() const noexcept { return sequence_; }
  std::uint64_t loanFailures() const noexcept { return loan_failures_; }

 private:
  void publishLoaned(T* value) noexcept {
    MessageHeader& h = value->header;
    h.sequence = ++sequence_;
    h.stamp_ns = monotonicNowNs();
    if (h.source_stamp_ns == 0) h.source_stamp_ns = h.stamp_ns;
    h.publisher_pid = pid_;
    h.type_id = T::kTypeId;
    port_.publish(value);
  }

  detail::PublisherPort port_;
  std::uint32_t pid_;
  std::uint64_t sequence_{0};
  std::uint64_t loan_failures_{0};
};

}  // namespace agi::ipc
