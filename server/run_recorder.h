// Turns a run's samples into the store's trace rows: the platform trace (every Nth servo cycle:
// commanded tilt, actual pose, commanded and measured legs) and the tilt trace (every reading of
// the device), in degrees and metres as the `traces` columns say. Rows stream to the store a
// chunk at a time while the run goes on (CampaignStore::QueueTraceChunk), so memory stays one
// chunk whatever the run's length; what is left at the end goes with the run (RunRecord).
//
// Not thread-safe: one run, one thread.
#pragma once

#include <string>
#include <vector>

#include "rig/point_runner.h"
#include "storage/campaign_store.h"

namespace conelab::server {

// The traces' columns (the `traces` view and `conelab campaign trace` name them).
extern const std::vector<std::string> kPlatformColumns;
extern const std::vector<std::string> kTiltColumns;

// One trace streamed to the store.
class TraceStream {
 public:
  TraceStream(storage::CampaignStore* store, std::string campaign_id, int point, int replicate,
              std::string stream, const std::vector<std::string>& columns);
  void Add(const double* values, size_t count);
  // The rows not yet streamed, and where they start.
  storage::TraceData Rest();

 private:
  size_t Capacity() const;
  void Flush();

  storage::CampaignStore* store_;
  std::string campaign_id_;
  int point_, replicate_;
  std::string stream_;
  const std::vector<std::string>& columns_;
  std::vector<double> rows_;
  int chunk_ = 0;
};

class RunRecorder {
 public:
  RunRecorder(storage::CampaignStore* store, const std::string& campaign_id, int point,
              int replicate, int platform_decimation);
  void AddCycle(const rig::CycleSample& sample);
  void AddTilt(const TiltReading& reading);
  // Both traces' rest, for the run's record.
  std::vector<storage::TraceData> Finish();

 private:
  TraceStream platform_, tilt_;
  int decimation_;
  long cycle_ = 0;
};

}  // namespace conelab::server
