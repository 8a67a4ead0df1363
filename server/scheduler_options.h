// What the rig server's scheduler is configured with, and who submits to it.
#pragma once

#include <string>

#include "conelab/v1/rig_service.pb.h"
#include "rig/campaign.h"

namespace conelab::server {

struct SchedulerOptions {
  std::string rig_id;
  std::string device_serial;  // the inclinometer mounted (RigConfig.device_serial)
  v1::Pacing default_pacing = v1::PACING_REALTIME;
  int trace_decimation = 10;     // platform trace: every Nth servo cycle
  int dds_decimation = 1;        // pose/legs on DDS in realtime pacing: every Nth servo cycle
  int fast_dds_decimation = 10;  // ... in fast pacing (hundreds of times real time)
  bool publish_raw_imu = false;  // raw accelerometer/gyro samples on conelab_imu
  int realtime_priority = 40;  // SCHED_FIFO priority of realtime campaigns' servo loop; 0 = off
  // The rig's safety bounds (RigConfig.safety); bounds.servo_rate_hz is the rig's.
  rig::RigBounds bounds;
  // The crash journal (server/crash_journal.h): "" = none.
  std::string crash_journal;
  // The longest a submission's plan check may take [s].
  double plan_budget_s = 60.0;
};

// Who submits: the token's name, whether it is an admin (the top of the priority range, no queue
// limit), and how many campaigns it may have queued or running (0: no limit).
struct Submitter {
  std::string name;
  bool admin = false;
  int max_active = 0;
};

// Priorities a campaign may ask for; above kMaxOperatorPriority needs the admin role.
inline constexpr int kMinPriority = -100;
inline constexpr int kMaxPriority = 100;
inline constexpr int kMaxOperatorPriority = 50;

}  // namespace conelab::server
