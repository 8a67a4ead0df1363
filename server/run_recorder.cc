#include "server/run_recorder.h"

#include <iterator>

#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::server {

const std::vector<std::string> kPlatformColumns = {
    "t_s", "cmd_roll_deg", "cmd_pitch_deg", "act_x_m", "act_y_m", "act_z_m", "act_roll_deg",
    "act_pitch_deg", "act_yaw_deg", "cmd_leg1_m", "cmd_leg2_m", "cmd_leg3_m", "cmd_leg4_m",
    "cmd_leg5_m", "cmd_leg6_m", "leg1_m", "leg2_m", "leg3_m", "leg4_m", "leg5_m", "leg6_m"};
const std::vector<std::string> kTiltColumns = {"t_s", "roll_deg", "pitch_deg"};

TraceStream::TraceStream(storage::CampaignStore* store, std::string campaign_id, int point,
                         int replicate, std::string stream, const std::vector<std::string>& columns)
    : store_(store), campaign_id_(std::move(campaign_id)), point_(point), replicate_(replicate),
      stream_(std::move(stream)), columns_(columns) {
  rows_.reserve(Capacity());
}

void TraceStream::Add(const double* values, size_t count) {
  rows_.insert(rows_.end(), values, values + count);
  if (rows_.size() >= Capacity()) Flush();
}

storage::TraceData TraceStream::Rest() {
  storage::TraceData data{stream_, columns_, std::move(rows_)};
  data.first_chunk = chunk_;
  return data;
}

size_t TraceStream::Capacity() const {
  return static_cast<size_t>(storage::kTraceChunkSamples) * columns_.size();
}

void TraceStream::Flush() {
  std::vector<double> full;
  full.reserve(Capacity());
  full.swap(rows_);
  store_->QueueTraceChunk(campaign_id_, point_, replicate_, stream_, chunk_++, columns_,
                          std::move(full));
}

RunRecorder::RunRecorder(storage::CampaignStore* store, const std::string& campaign_id, int point,
                         int replicate, int platform_decimation)
    : platform_(store, campaign_id, point, replicate, "platform", kPlatformColumns),
      tilt_(store, campaign_id, point, replicate, "tilt", kTiltColumns),
      decimation_(platform_decimation) {}

void RunRecorder::AddCycle(const rig::CycleSample& s) {
  if (cycle_++ % decimation_ != 0) return;
  const TiltEstimate cmd = TiltOf(s.commanded.q_BP);
  const EulerZyx act = EulerZyxFromQuaternion(s.actual.q_BP);
  const double head[] = {s.t_s, RadToDeg(cmd.roll_rad), RadToDeg(cmd.pitch_rad),
                         s.actual.p_BP_B.x(), s.actual.p_BP_B.y(), s.actual.p_BP_B.z(),
                         RadToDeg(act.roll_rad), RadToDeg(act.pitch_rad), RadToDeg(act.yaw_rad)};
  double row[std::size(head) + 2 * kLegCount];
  std::copy(std::begin(head), std::end(head), row);
  for (int k = 0; k < kLegCount; ++k) {
    row[std::size(head) + static_cast<size_t>(k)] = s.commanded_legs_m[k];
    row[std::size(head) + kLegCount + static_cast<size_t>(k)] = s.measured_legs_m[k];
  }
  platform_.Add(row, std::size(row));
}

void RunRecorder::AddTilt(const TiltReading& t) {
  const double row[] = {t.t_s, RadToDeg(t.roll_rad), RadToDeg(t.pitch_rad)};
  tilt_.Add(row, std::size(row));
}

std::vector<storage::TraceData> RunRecorder::Finish() { return {platform_.Rest(), tilt_.Rest()}; }

}  // namespace conelab::server
