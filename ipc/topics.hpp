#pragma once
// The topics of the flight stack, in one table. A topic is iceoryx's service description (service, instance,
// event: at most 100 characters each) bound to the message type it carries, so that a publisher and a subscriber
// of different types do not compile against the same Topic constant.
//
// service "agi" for all of ours; instance: the vehicle ("agi0" by default; a second stack on one machine uses
// another, withInstance()); event: what flows. One publisher per topic and instance (a subscriber's lost-sample
// count follows one publisher's sequence numbers; see subscriber.hpp).
//
// | topic (event)    | message       | publisher                           | subscribers                        |
// |------------------|---------------|-------------------------------------|------------------------------------|
// | imu              | ImuBatch      | executive (sensors, every tick)     | `agi estimator`                    |
// | pose             | PoseSample    | executive (motion capture)          | `agi estimator`                    |
// | rotor_speeds     | RotorSpeeds   | executive (ESC telemetry)           | `agi estimator` (model-based EKF)  |
// | command          | CommandMsg    | executive (the command sent)        | `agi estimator` (model-based EKF)  |
// | state_estimate   | StateEstimate | `agi estimator`                     | executive (IPC estimator module)   |
// | telemetry        | Telemetry     | executive (every tick)              | monitors, loggers                  |
// | camera           | CameraFrame   | `agi camera`                        | `agi perception`                   |
// | detections       | DetectionList | `agi perception`                    | executive                          |
#include "ipc/messages.hpp"

namespace agi::ipc {

inline constexpr const char* kService = "agi";
inline constexpr const char* kDefaultInstance = "agi0";

template <IpcMessage T>
struct Topic {
  using Message = T;
  const char* service{kService};
  const char* instance{kDefaultInstance};
  const char* event{""};

  /// The same topic for another vehicle (the strings must outlive the ports made from it).
  constexpr Topic withInstance(const char* other) const { return Topic{service, other, event}; }
};

namespace topics {
inline constexpr Topic<ImuBatch> kImu{kService, kDefaultInstance, "imu"};
inline constexpr Topic<PoseSample> kPose{kService, kDefaultInstance, "pose"};
inline constexpr Topic<RotorSpeeds> kRotorSpeeds{kService, kDefaultInstance, "rotor_speeds"};
inline constexpr Topic<CommandMsg> kCommand{kService, kDefaultInstance, "command"};
inline constexpr Topic<StateEstimate> kStateEstimate{kService, kDefaultInstance, "state_estimate"};
inline constexpr Topic<Telemetry> kTelemetry{kService, kDefaultInstance, "telemetry"};
inline constexpr Topic<CameraFrame> kCamera{kService, kDefaultInstance, "camera"};
inline constexpr Topic<DetectionList> kDetections{kService, kDefaultInstance, "detections"};
}  // namespace topics

}  // namespace agi::ipc
