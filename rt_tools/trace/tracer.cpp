#include "rt_tools/trace/tracer.hpp"

#include <stdexcept>

namespace agi::trace {

namespace {
std::size_t roundUpPow2(std::size_t n) {
  std::size_t c = 1;
  while (c < n) c <<= 1;
  return c;
}
}  // namespace

ThreadRing::ThreadRing(std::uint16_t index, std::string name, std::size_t capacity)
    : index_(index),
      name_(std::move(name)),
      capacity_(roundUpPow2(capacity < 2 ? 2 : capacity)),
      mask_(capacity_ - 1),
      slots_(std::make_unique<Record[]>(capacity_)) {}

std::size_t ThreadRing::pop(Record* out, std::size_t max) noexcept {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  std::size_t n = static_cast<std::size_t>(head - tail);
  if (n > max) n = max;
  for (std::size_t i = 0; i < n; ++i) out[i] = slots_[(tail + i) & mask_];
  tail_.store(tail + n, std::memory_order_release);
  return n;
}

Tracer::Tracer() : scratch_(4096) {}

Tracer& Tracer::instance() {
  static Tracer tracer;
  return tracer;
}

ThreadRing& Tracer::attachThisThread(const std::string& name, std::size_t capacity) {
  if (detail::t_ring != nullptr && !detail::t_ring->retired()) return *detail::t_ring;
  std::lock_guard<std::mutex> lock(mutex_);
  if (rings_.size() >= 0xFFFF) throw std::length_error("Tracer: more than 65535 traced threads");
  rings_.push_back(std::make_unique<ThreadRing>(static_cast<std::uint16_t>(rings_.size()), name, capacity));
  detail::t_ring = rings_.back().get();
  return *detail::t_ring;
}

void Tracer::detachThisThread() noexcept { detail::t_ring = nullptr; }

void Tracer::resetForTest() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& ring : rings_) {
    ring->retire();
    retired_.push_back(std::move(ring));
  }
  rings_.clear();
  detail::t_ring = nullptr;
}

}  // namespace agi::trace
