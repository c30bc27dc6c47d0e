#include "executive/flight/vehicle_source.hpp"

#include <algorithm>
#include <cmath>

#include "modules/bridges/serial_bridge.hpp"
#include "modules/core/math.hpp"

namespace agi {

VehicleSource::VehicleSource(VehicleSourceParams params, links::SerialLink& link, links::MocapReceiver* mocap,
                             SerialVehicleStatus& status)
    : params_(params),
      link_(link),
      mocap_(mocap),
      status_(status),
      timeout_ns_(static_cast<std::int64_t>(std::llround(params.link_timeout * 1e9))) {}

void VehicleSource::addTruth(double t, const bridges::MocapPacket& p) {
  TruthPoint& slot = truth_[truth_head_];
  slot.t = t;
  QuadState& s = slot.state;
  s.t = t;
  s.p = Vector3(p.truth_p[0], p.truth_p[1], p.truth_p[2]);
  s.q = Quaternion(p.truth_q[0], p.truth_q[1], p.truth_q[2], p.truth_q[3]).normalized();
  s.v = Vector3(p.truth_v[0], p.truth_v[1], p.truth_v[2]);
  s.w = Vector3(p.truth_w[0], p.truth_w[1], p.truth_w[2]);
  s.f = Vector4(p.truth_f[0], p.truth_f[1], p.truth_f[2], p.truth_f[3]);
  // The acceleration from the previous point (the datagram carries none).
  if (truth_count_ > 0) {
    const TruthPoint& prev = truth_[(truth_head_ + truth_.size() - 1) % truth_.size()];
    const double dt = t - prev.t;
    if (dt > 1e-6) s.a = (s.v - prev.state.v) / dt;
  }
  truth_head_ = (truth_head_ + 1) % truth_.size();
  truth_count_ = std::min(truth_count_ + 1, truth_.size());
}

QuadState VehicleSource::truthAt(double t) const {
  if (truth_count_ == 0) return QuadState{};
  const std::size_t n = truth_.size();
  const TruthPoint& newest = truth_[(truth_head_ + n - 1) % n];
  if (t >= newest.t) {
    // Past the newest datagram (at most one mocap period plus the datagram's way here): p on v and a, q on the
    // body rates, so that a vehicle turning at 10 rad/s is not judged against an attitude held for 2.5 ms.
    QuadState s = newest.state;
    const double dt = std::min(t - newest.t, kMaxTruthExtrapolation);
    s.p += s.v * dt + 0.5 * dt * dt * s.a;
    s.v += s.a * dt;
    s.q = (s.q * quatExp(s.w * dt)).normalized();
    s.t = t;
    return s;
  }
  // Walk back to the pair around t (datagrams arrive in order).
  for (std::size_t k = 1; k < truth_count_; ++k) {
    const TruthPoint& b = truth_[(truth_head_ + n - k) % n];
    const TruthPoint& a = truth_[(truth_head_ + n - k - 1) % n];
    if (a.t <= t && t <= b.t) {
      const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
      QuadState s = b.state;
      s.t = t;
      s.p = a.state.p + u * (b.state.p - a.state.p);
      s.v = a.state.v + u * (b.state.v - a.state.v);
      s.w = a.state.w + u * (b.state.w - a.state.w);
      s.f = a.state.f + u * (b.state.f - a.state.f);
      s.q = a.state.q.slerp(u, b.state.q);
      return s;
    }
  }
  QuadState s = truth_[(truth_head_ + n - truth_count_) % n].state;  // older than the history: the oldest
  s.t = t;
  return s;
}

void VehicleSource::poll(double t, MeasurementSink& sink) noexcept {
  const std::int64_t now_ns = hostMonotonicNs();
  std::int64_t epoch = epoch_ns_.load(std::memory_order_relaxed);
  if (epoch == 0) {
    epoch = now_ns - static_cast<std::int64_t>(std::llround(t * 1e9));
    epoch_ns_.store(epoch, std::memory_order_relaxed);
  }
  link_.drain([&](const SerialFeedback& fb) {
    have_feedback_ = true;
    last_rx_ns_ = std::max(last_rx_ns_, fb.rx_ns);
    status_.control_mode = fb.payload.control_mode;
    if (!fb.synced) return;
    fc_to_host_ns_ = fb.host_ns - static_cast<std::int64_t>(fb.fc_ns);
    have_offset_ = true;
    const SerialFeedbackSamples s = toSamples(fb, epoch);
    if (s.imu.valid()) {
      sink.imu(s.imu);
      imus_.fetch_add(1, std::memory_order_relaxed);
    }
    if (s.speeds.valid()) {
      sink.rotorSpeeds(s.speeds);
      last_speeds_ = s.speeds.speeds;
    }
    if (s.battery.valid()) sink.battery(s.battery);
  });
  if (mocap_) {
    mocap_->drain([&](const links::MocapDatagram& d) {
      if (!params_.feedback) {  // the datagrams are the vehicle's sign of life
        have_feedback_ = true;
        last_rx_ns_ = std::max(last_rx_ns_, d.rx_ns);
      }
      double tm = NAN;
      if (params_.mocap_stamp_sent) {
        // Sent now, measured its age earlier (the vehicle's clock between the two: the mocap latency).
        const double age = std::max(0.0, d.packet.truth_t - d.packet.t_vehicle);
        tm = static_cast<double>(d.packet.sent_ns - epoch) * 1e-9 - age;
      } else if (have_offset_) {
        const auto fc_ns = static_cast<std::int64_t>(std::llround(d.packet.t_vehicle * 1e9));
        tm = static_cast<double>(fc_ns + fc_to_host_ns_ - epoch) * 1e-9;
      } else {
        mocap_unsynced_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      // The truth is the sending moment's (truth_t, on the vehicle's clock like t_vehicle), not the pose's.
      const double truth_tm =
          params_.mocap_stamp_sent
              ? static_cast<double>(d.packet.sent_ns - epoch) * 1e-9  // the truth is the sending moment's
              : static_cast<double>(static_cast<std::int64_t>(std::llround(d.packet.truth_t * 1e9)) + fc_to_host_ns_ -
                                    epoch) * 1e-9;
      addTruth(truth_tm, d.packet);
      if (!d.packet.measured_valid()) return;
      Pose pose;
      pose.t = tm;
      pose.p = Vector3(d.packet.measured_p[0], d.packet.measured_p[1], d.packet.measured_p[2]);
      pose.q = Quaternion(d.packet.measured_q[0], d.packet.measured_q[1], d.packet.measured_q[2],
                          d.packet.measured_q[3]).normalized();
      sink.pose(pose);
      poses_.fetch_add(1, std::memory_order_relaxed);
    });
  }
  if (truth_count_ > 0) sink.truth(truthAt(t), last_speeds_);

  const bool fresh = have_feedback_ && now_ns - last_rx_ns_ <= timeout_ns_;
  status_.feedback_fresh = fresh;
  if (have_feedback_) last_feedback_t_.store(static_cast<double>(last_rx_ns_ - epoch) * 1e-9, std::memory_order_relaxed);
  if (have_feedback_ && !fresh && !status_.link_lost) {
    status_.link_lost = true;
    lost_t_.store(t, std::memory_order_relaxed);
    lost_host_ns_.store(now_ns, std::memory_order_relaxed);
    lost_.store(true, std::memory_order_release);
  }
}

VehicleLinkLoss VehicleSource::linkLoss() const {
  VehicleLinkLoss l;
  l.lost = lost_.load(std::memory_order_acquire);
  l.detected_t = lost_t_.load(std::memory_order_relaxed);
  l.detected_host_ns = lost_host_ns_.load(std::memory_order_relaxed);
  l.last_feedback_t = last_feedback_t_.load(std::memory_order_relaxed);
  return l;
}

}  // namespace agi
