#include "executive/executive.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>

namespace agi {
namespace {

long long monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace

ExecutiveParams ExecutiveParams::fromParams(const ParamNode& node) {
  ExecutiveParams p;
  p.rate_hz = node.get<double>("rate_hz", p.rate_hz);
  node.require(p.rate_hz >= 10.0 && p.rate_hz <= 10000.0, "rate_hz", "a rate in [10, 10000] Hz");
  p.realtime = node.get<bool>("realtime", p.realtime);
  node.finish();
  return p;
}

Executive::Executive(ExecutiveParams params, std::unique_ptr<Simulator> simulator, std::unique_ptr<Pilot> pilot)
    : params_(params), simulator_(std::move(simulator)), pilot_(std::move(pilot)), period_(1.0 / params.rate_hz) {}

void Executive::pace() {
  if (wall_start_ns_ < 0) wall_start_ns_ = monotonicNs();
  const long long deadline = wall_start_ns_ + std::llround(static_cast<double>(ticks_) * period_ * 1e9);
  if (monotonicNs() > deadline + std::llround(period_ * 1e9)) ++late_ticks_;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

bool Executive::tick() {
  if (params_.realtime) pace();
  const double t = time();
  if (simulator_) pilot_->pipeline().estimator().addState(simulator_->state());
  pilot_->tick(t);
  ++ticks_;
  if (simulator_) {
    simulator_->advanceTo(time());
    if (simulator_->crashed()) return false;
  }
  return true;
}

}  // namespace agi
