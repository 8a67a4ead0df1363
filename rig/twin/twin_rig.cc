#include "rig/twin/twin_rig.h"

#include <algorithm>
#include <thread>

namespace conelab::rig {

TwinRig::TwinRig(TwinOptions options) : options_(std::move(options)) {
  capabilities_.kind = "twin";
  capabilities_.geometry = options_.geometry;
  capabilities_.servo_rate_hz = options_.servo_rate_hz;
  capabilities_.has_turntable = true;
  capabilities_.device_profiles = DeviceProfileNames();
  capabilities_.envelope = ClassicalEnvelope(options_.geometry);
  capabilities_.max_parallel_runs =
      options_.max_parallel_runs > 0
          ? options_.max_parallel_runs
          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

StatusOr<PointResult> TwinRig::RunPoint(const PlannedPoint& planned, const PointObserver& observer,
                                        const StopToken& stop) {
  SimulatedPoint s;
  s.point = planned.point;
  s.device = planned.device.profile;
  s.seed = planned.seed;
  s.geometry = options_.geometry;
  s.sensor_offset_P = planned.sensor_offset_P;
  s.servo_rate_hz = options_.servo_rate_hz;
  s.check_envelope = false;  // planning checked every command against the limits
  s.platform_fault = options_.platform_fault;
  PointObserver run_observer = observer;
  run_observer.stop = stop.flag();
  return RunSimulatedPoint(s, &run_observer);
}

}  // namespace conelab::rig
