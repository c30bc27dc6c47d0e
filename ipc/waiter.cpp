#include "ipc/waiter.hpp"

#include <cmath>

#include "iceoryx_posh/popo/untyped_subscriber.hpp"
#include "iceoryx_posh/popo/wait_set.hpp"
#include "ipc/ipc_error.hpp"
#include "ipc/runtime.hpp"

namespace agi::ipc {

struct Waiter::Impl {
  iox::popo::WaitSet<> waitset;
};

Waiter::Waiter() {
  if (!Runtime::initialized()) throw IpcError("ipc: a Waiter needs ipc::Runtime::init() first");
  impl_ = std::make_unique<Impl>();
  detail::portCreated();
}

Waiter::~Waiter() {
  impl_.reset();
  detail::portDestroyed();
}

void Waiter::attachPort(detail::SubscriberPort& port) {
  auto result = impl_->waitset.attachState(port.native(), iox::popo::SubscriberState::HAS_DATA);
  if (result.has_error()) {
    throw IpcError("ipc: cannot attach a subscriber to the Waiter (iceoryx WaitSetError " +
                   std::to_string(static_cast<int>(result.get_error())) + ")");
  }
}

bool Waiter::wait(double timeout_s) {
  const double clamped = std::isfinite(timeout_s) && timeout_s > 0.0 ? timeout_s : 0.0;
  const auto ns = static_cast<unsigned long long>(clamped * 1e9);
  const auto notifications = impl_->waitset.timedWait(iox::units::Duration::fromNanoseconds(ns));
  return !notifications.empty();
}

}  // namespace agi::ipc
