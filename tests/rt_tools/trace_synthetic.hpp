#pragma once
// A synthetic flight trace with known truth, for the trace tests, the trace CLI test and the export benchmark.
// It follows the id scheme of trace_event.hpp and the order in which the executive writes (one thread, lockstep):
// tick k (command id k + 1, simulated time k T) begins; the samples delivered since the last tick arrive; the
// stages run one after another; the bridge sends; the simulator advances over [k T, (k + 1) T) and reports the
// simulated events that fall in that interval (low-level controller receive, motor command, thrust reached of
// earlier commands); the tick ends.
// Truth: every command reaches the low-level controller link_delay_ns after its send, its motors motor_delay_ns
// later and its thrust thrust_delay_ns after that; IMU samples are imu_age_ns[j] old at use; stage durations
// follow stageNs().
#include <algorithm>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rt_tools/trace/trace_event.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi::trace::test {

struct SyntheticFlight {
  int ticks{1000};
  std::int64_t period_ns{2'000'000};      ///< simulated tick period T
  std::int64_t wall_start_ns{1'000'000'000};
  std::int64_t wall_tick_ns{150'000};     ///< wall time between tick begins (lockstep: compute speed)
  std::int64_t link_delay_ns{35'000'000}; ///< send -> low-level controller receive [sim]
  std::int64_t motor_delay_ns{1'000'000}; ///< receive -> motor command [sim]
  std::int64_t thrust_delay_ns{28'000'000};  ///< motor command -> thrust reached [sim]
  std::vector<std::int64_t> imu_age_ns{500'000, 1'500'000};  ///< per tick, one IMU sample of each age
  int pose_every{5};                      ///< a pose sample every n-th tick, 3 ms old
  std::uint16_t thread{0};

  /// Duration of stage s (0 tick, 1 estimate, ... 5 inner) in tick k [ns]; the tick's is the sum plus margins.
  static std::int64_t stageNs(int s, int k) {
    static constexpr std::int64_t base[6] = {0, 12'000, 2'000, 5'000, 40'000, 8'000};
    return base[s] + static_cast<std::int64_t>((k * (s + 3)) % 11) * 1'000;
  }
  /// The tick's own duration in tick k: the stages plus 1 us before each and 20 us for send and simulator.
  static std::int64_t tickNs(int k) {
    std::int64_t t = 0;
    for (int s = 1; s <= 5; ++s) t += 1'000 + stageNs(s, k);
    return t + 20'000;
  }
  std::int64_t commandToThrustNs() const { return link_delay_ns + motor_delay_ns + thrust_delay_ns; }
};

inline std::vector<Record> syntheticRecords(const SyntheticFlight& f) {
  std::vector<Record> out;
  const std::uint16_t th = f.thread;
  const auto rec = [&out, th](std::int64_t t, Event e, std::uint64_t id, std::int64_t sim, std::uint32_t arg = 0) {
    out.push_back(Record{t, sim, id, static_cast<std::uint16_t>(e), th, arg});
  };
  // Simulated events yet to happen: (sim time, order, event, command id).
  std::multimap<std::pair<std::int64_t, int>, std::pair<Event, std::uint64_t>> future;
  std::uint64_t imu_seq = 0;
  std::uint64_t pose_seq = 0;
  for (int k = 0; k < f.ticks; ++k) {
    const std::uint64_t id = static_cast<std::uint64_t>(k) + 1;
    const std::int64_t sim = static_cast<std::int64_t>(k) * f.period_ns;
    std::int64_t t = f.wall_start_ns + static_cast<std::int64_t>(k) * f.wall_tick_ns;
    rec(t, Event::kTickBegin, id, sim);
    for (const std::int64_t age : f.imu_age_ns) {
      rec(t + 200, Event::kSensorIn, sampleId(SampleKind::kImu, imu_seq++), sim - age,
          static_cast<std::uint32_t>(SampleKind::kImu));
    }
    if (f.pose_every > 0 && k % f.pose_every == 0) {
      rec(t + 300, Event::kSensorIn, sampleId(SampleKind::kPose, pose_seq++), sim - 3'000'000,
          static_cast<std::uint32_t>(SampleKind::kPose));
    }
    const std::int64_t tick_begin = t;
    for (int s = 1; s <= 5; ++s) {
      t += 1'000;
      rec(t, static_cast<Event>(2 * s), id, sim);
      t += SyntheticFlight::stageNs(s, k);
      rec(t, static_cast<Event>(2 * s + 1), id, sim);
    }
    rec(t + 1'000, Event::kBridgeSend, id, sim, 1);
    future.emplace(std::make_pair(sim + f.link_delay_ns, 0), std::make_pair(Event::kLlcReceive, id));
    future.emplace(std::make_pair(sim + f.link_delay_ns + f.motor_delay_ns, 1),
                   std::make_pair(Event::kMotorCommand, id));
    future.emplace(std::make_pair(sim + f.commandToThrustNs(), 2), std::make_pair(Event::kThrustReached, id));
    // The simulator advances over [sim, sim + T).
    std::int64_t ts = t + 2'000;
    while (!future.empty() && future.begin()->first.first < sim + f.period_ns) {
      const auto& [key, what] = *future.begin();
      rec(ts, what.first, what.second, key.first, what.first == Event::kThrustReached ? 500u : 0u);
      ts += 100;
      future.erase(future.begin());
    }
    rec(tick_begin + SyntheticFlight::tickNs(k), Event::kTickEnd, id, sim);
  }
  return out;
}

/// Writes the synthetic flight as a complete trace file (one thread "executive"); returns false with `error`.
inline bool writeSyntheticTrace(const std::string& path, const SyntheticFlight& f,
                                const std::vector<std::pair<std::string, std::string>>& metadata,
                                std::string& error) {
  const std::vector<Record> records = syntheticRecords(f);
  TraceEncoder enc;
  if (!enc.open(path, f.wall_start_ns, 1'700'000'000'000'000'000, 20'000)) {
    error = enc.error();
    return false;
  }
  enc.thread(f.thread, 1u << 16, "executive");
  for (const auto& [k, v] : metadata) enc.metadata(k, v);
  for (std::size_t i = 0; i < records.size(); i += 4096) {
    enc.records(records.data() + i, std::min<std::size_t>(4096, records.size() - i));
  }
  enc.footer(records.empty() ? f.wall_start_ns : records.back().t_ns,
             {{f.thread, records.size(), records.size(), 0}});
  if (!enc.close()) {
    error = enc.error();
    return false;
  }
  return true;
}

}  // namespace agi::trace::test
