#include "ipc/port.hpp"

#include "iceoryx_posh/mepoo/chunk_header.hpp"
#include "iceoryx_posh/popo/untyped_publisher.hpp"
#include "iceoryx_posh/popo/untyped_subscriber.hpp"
#include "ipc/ipc_error.hpp"
#include "ipc/runtime.hpp"

namespace agi::ipc::detail {
namespace {

iox::capro::ServiceDescription describe(const TopicName& t) {
  using Id = iox::capro::IdString_t;
  return {Id(iox::cxx::TruncateToCapacity, t.service), Id(iox::cxx::TruncateToCapacity, t.instance),
          Id(iox::cxx::TruncateToCapacity, t.event)};
}

void requireRuntime(const TopicName& t) {
  if (!Runtime::initialized()) {
    throw IpcError(std::string("ipc: a port for topic ") + t.service + "/" + t.instance + "/" + t.event +
                   " needs ipc::Runtime::init() first");
  }
}

}  // namespace

PublisherPort::PublisherPort(const TopicName& topic, std::uint64_t history) {
  requireRuntime(topic);
  if (history > iox::MAX_PUBLISHER_HISTORY) {
    throw IpcError("ipc: publisher history " + std::to_string(history) + " exceeds iceoryx's maximum " +
                   std::to_string(iox::MAX_PUBLISHER_HISTORY));
  }
  iox::popo::PublisherOptions options;
  options.historyCapacity = history;
  options.subscriberTooSlowPolicy = iox::popo::ConsumerTooSlowPolicy::DISCARD_OLDEST_DATA;
  port_ = std::make_unique<iox::popo::UntypedPublisher>(describe(topic), options);
  portCreated();
}

PublisherPort::~PublisherPort() {
  port_.reset();
  portDestroyed();
}

void* PublisherPort::loan(std::uint32_t size, std::uint32_t align) noexcept {
  auto result = port_->loan(size, align);
  return result.has_error() ? nullptr : result.value();
}

void PublisherPort::publish(void* payload) noexcept { port_->publish(payload); }
void PublisherPort::release(void* payload) noexcept { port_->release(payload); }
bool PublisherPort::hasSubscribers() const noexcept { return port_->hasSubscribers(); }

SubscriberPort::SubscriberPort(const TopicName& topic, std::uint64_t queue_capacity, std::uint64_t history_request)
    : queue_capacity_(queue_capacity) {
  requireRuntime(topic);
  if (queue_capacity < 1 || queue_capacity > iox::MAX_SUBSCRIBER_QUEUE_CAPACITY) {
    throw IpcError("ipc: subscriber queue capacity " + std::to_string(queue_capacity) + " outside [1, " +
                   std::to_string(iox::MAX_SUBSCRIBER_QUEUE_CAPACITY) + "]");
  }
  iox::popo::SubscriberOptions options;
  options.queueCapacity = queue_capacity;
  options.historyRequest = history_request;
  options.queueFullPolicy = iox::popo::QueueFullPolicy::DISCARD_OLDEST_DATA;
  options.requiresPublisherHistorySupport = false;
  port_ = std::make_unique<iox::popo::UntypedSubscriber>(describe(topic), options);
  portCreated();
}

SubscriberPort::~SubscriberPort() {
  port_.reset();
  portDestroyed();
}

TakeResult SubscriberPort::take(const void** payload, std::uint32_t* size) noexcept {
  auto result = port_->take();
  if (result.has_error()) {
    return result.get_error() == iox::popo::ChunkReceiveResult::TOO_MANY_CHUNKS_HELD_IN_PARALLEL
               ? TakeResult::kTooManyHeld
               : TakeResult::kEmpty;
  }
  *payload = result.value();
  *size = iox::mepoo::ChunkHeader::fromUserPayload(*payload)->userPayloadSize();
  return TakeResult::kSample;
}

void SubscriberPort::release(const void* payload) noexcept { port_->release(payload); }

bool SubscriberPort::connected() const noexcept {
  return port_->getSubscriptionState() == iox::SubscribeState::SUBSCRIBED;
}

bool SubscriberPort::hasMissedData() noexcept { return port_->hasMissedData(); }

}  // namespace agi::ipc::detail
