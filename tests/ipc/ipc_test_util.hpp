#pragma once
// Small helpers shared by the ipc tests.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <thread>

#include "ipc/message_header.hpp"
#include "ipc/roudi.hpp"

namespace agi::ipc::test {

/// How long a test waits for another RouDi of ours (another test program, another work tree) to stop.
inline constexpr double kLockWaitS = 300.0;

inline RouDiOptions testRouDi() {
  RouDiOptions o;
  o.lock_wait_s = kLockWaitS;
  return o;
}

/// Polls `done` every millisecond until it holds or timeout_s passed (set-up waits: discovery takes ~100 ms).
template <class F>
bool eventually(F done, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

/// The bytes of a message after its header.
template <class T>
unsigned char* body(T* m) {
  return reinterpret_cast<unsigned char*>(m) + sizeof(MessageHeader);
}
template <class T>
const unsigned char* body(const T* m) {
  return reinterpret_cast<const unsigned char*>(m) + sizeof(MessageHeader);
}
template <class T>
constexpr std::size_t bodySize() {
  return sizeof(T) - sizeof(MessageHeader);
}

/// A pattern no two seeds share, written over the whole body (every field, padding and payload byte).
template <class T>
void fillBody(T* m, std::uint32_t seed) {
  unsigned char* b = body(m);
  std::uint32_t x = seed * 2654435761u + 1u;
  for (std::size_t i = 0; i < bodySize<T>(); ++i) {
    x = x * 1664525u + 1013904223u;
    b[i] = static_cast<unsigned char>(x >> 24);
  }
}

}  // namespace agi::ipc::test
