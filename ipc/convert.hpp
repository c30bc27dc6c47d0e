#pragma once
// Conversions between the ipc messages (messages.hpp) and the in-process types of modules/core. Plain field
// copies, no allocation: RT-safe, so the executive may convert on its loop thread into a loaned sample.
// Quaternions: Eigen keeps x, y, z, w; messages carry w, x, y, z (math.hpp quatFromWxyz/quatToWxyz).
// Fields a message does not carry come back as the in-process type's defaults (zero, identity); header stamps are
// left alone (Publisher writes them).
#include "ipc/messages.hpp"
#include "modules/core/command.hpp"
#include "modules/core/sensors.hpp"
#include "modules/core/state.hpp"

namespace agi::ipc {

/// t, p, q, v, w, a, bw, ba, fd of the state; status and covariance are the caller's.
void toIpc(const QuadState& x, StateEstimate& out) noexcept;
/// The estimate as a QuadState (tau, j, s, f zero).
QuadState fromIpc(const StateEstimate& m) noexcept;

ImuReading toIpc(const ImuSample& s) noexcept;
ImuSample fromIpc(const ImuReading& r) noexcept;

void toIpc(const Pose& pose, PoseSample& out) noexcept;
Pose fromIpc(const PoseSample& m) noexcept;

void toIpc(const RotorSpeedSample& s, RotorSpeeds& out) noexcept;
RotorSpeedSample fromIpc(const RotorSpeeds& m) noexcept;

void toIpc(const Command& c, CommandMsg& out) noexcept;
/// An unknown mode number becomes CommandMode::kNone (Command::valid() is then false).
Command fromIpc(const CommandMsg& m) noexcept;

}  // namespace agi::ipc
