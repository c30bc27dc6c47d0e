#pragma once
// Waiter: sleep until one of some subscribers has a sample, for processes that wait on their input (an external
// estimator on IMU batches, perception on camera frames, ipc-bench). Never in the RT loop, which only takes.
//
// It is iceoryx's WaitSet with each subscriber attached by its HAS_DATA state: wait() returns at once while any
// attached queue holds a sample, else sleeps on a semaphore in shared memory that the publisher posts (a futex
// wake-up, the same kind of kernel wake-up as a blocking read() on a socket). Drain the subscribers after each
// wake-up (takeNewest or takeNext until false).
#include <cstdint>
#include <memory>

#include "ipc/subscriber.hpp"

namespace agi::ipc {

class Waiter {
 public:
  /// Set-up: needs Runtime::init (a WaitSet takes a condition variable from RouDi); throws IpcError otherwise.
  Waiter();
  ~Waiter();
  Waiter(const Waiter&) = delete;
  Waiter& operator=(const Waiter&) = delete;

  /// Wakes wait() while `s` has data. The subscriber must outlive the Waiter or be destroyed after detaching
  /// (iceoryx detaches a destroyed subscriber itself). Throws IpcError when the WaitSet is full (128).
  template <IpcMessage T>
  void attach(Subscriber<T>& s) {
    attachPort(s.port());
  }

  /// Blocks until an attached subscriber has data or timeout_s passed; true when there is data.
  bool wait(double timeout_s);

 private:
  void attachPort(detail::SubscriberPort& port);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace agi::ipc
