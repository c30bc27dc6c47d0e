#pragma once
// Untyped ports over iceoryx's UntypedPublisher / UntypedSubscriber (internal to ipc: Publisher<T> and
// Subscriber<T> are the API). They keep iceoryx's headers out of everything that includes ipc.
//
// Queue policies, set explicitly: the publisher's subscriberTooSlowPolicy and each subscriber's queueFullPolicy
// are both DISCARD_OLDEST_DATA. iceoryx blocks a publisher only when both say WAIT_FOR_CONSUMER / BLOCK_PRODUCER,
// so a full subscriber queue drops its oldest sample and the publisher goes on (the drop sets the queue's
// "has lost chunks" flag; Subscriber counts the losses from sequence gaps).
#include <cstdint>
#include <memory>

#include "ipc/ipc_error.hpp"

namespace iox::popo {
class UntypedPublisher;
class UntypedSubscriber;
}  // namespace iox::popo

namespace agi::ipc::detail {

struct TopicName {
  const char* service;
  const char* instance;
  const char* event;
};

class PublisherPort {
 public:
  /// Offers the topic. Throws IpcError when Runtime::init has not succeeded (iceoryx would abort).
  PublisherPort(const TopicName& topic, std::uint64_t history);
  ~PublisherPort();
  PublisherPort(const PublisherPort&) = delete;
  PublisherPort& operator=(const PublisherPort&) = delete;

  /// A chunk of at least `size` bytes, `align`-aligned, or nullptr (pool empty, 8 loans already out).
  void* loan(std::uint32_t size, std::uint32_t align) noexcept;
  void publish(void* payload) noexcept;
  void release(void* payload) noexcept;
  bool hasSubscribers() const noexcept;

 private:
  std::unique_ptr<iox::popo::UntypedPublisher> port_;
};

enum class TakeResult : std::uint8_t { kSample, kEmpty, kTooManyHeld };

class SubscriberPort {
 public:
  /// Subscribes (connects when a publisher offers; discovery runs every 100 ms in RouDi). Throws IpcError when
  /// Runtime::init has not succeeded or queue_capacity is outside [1, 256].
  SubscriberPort(const TopicName& topic, std::uint64_t queue_capacity, std::uint64_t history_request);
  ~SubscriberPort();
  SubscriberPort(const SubscriberPort&) = delete;
  SubscriberPort& operator=(const SubscriberPort&) = delete;

  /// The oldest queued sample and its payload size; never blocks.
  TakeResult take(const void** payload, std::uint32_t* size) noexcept;
  void release(const void* payload) noexcept;
  /// Subscribed to an offering publisher (iceoryx SubscribeState::SUBSCRIBED).
  bool connected() const noexcept;
  /// iceoryx's flag: the queue dropped a sample since the last call.
  bool hasMissedData() noexcept;
  std::uint64_t queueCapacity() const noexcept { return queue_capacity_; }
  iox::popo::UntypedSubscriber& native() noexcept { return *port_; }

 private:
  std::unique_ptr<iox::popo::UntypedSubscriber> port_;
  std::uint64_t queue_capacity_;
};

}  // namespace agi::ipc::detail
