# `agi estimator configs/estimators/ekf_imu.yaml`: the IMU-driven error-state EKF of the flights with sensors
# (common/ekf_nmpc_indi_pipeline.yaml, common/ekf_dfbc_pipeline.yaml: the same section, every parameter at its
# default, consistent with common/sensors.yaml's IMU and motion capture), in its own process on the executive's
# topics imu and pose, publishing state_estimate after every IMU batch. Keys: executive/estimator_process.hpp;
# the EKF's own: modules/estimators/ekf_imu.hpp. Paths resolve against this folder.
quadrotor: ../../hardware/quads/kingfisher.yaml
estimator: {type: ekf_imu}
publish: on_imu
# An estimate whose newest IMU batch was published longer ago than this is fused but not sent (a backlog after a
# stall): the executive would find it stale.
max_batch_age: 0.05
# Samples held between two wake-ups: 32 are 64 ms of the 500 Hz tick (RouDi's 2 KiB pool has 256 chunks).
queues: {imu: 32, pose: 32, rotor_speeds: 32, command: 32}
progress_period: 2.0
