// Writes the binary seeds of the fuzz corpus (trace BLOBs, SubmitCampaignRequest bytes) from
// real encoders: seed_writer DIR.
#include <fstream>
#include <string>

#include "conelab/v1/rig_service.pb.h"
#include "rig/plan.h"
#include "storage/trace_codec.h"

namespace {
void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  conelab::storage::TraceChunk chunk;
  chunk.columns = 3;
  chunk.samples = 50;
  for (int k = 0; k < 150; ++k) chunk.row_major.push_back(0.001 * k + (k % 3));
  Write(dir + "/trace_blob/small.bin", conelab::storage::EncodeTraceChunk(chunk));
  chunk = {};
  Write(dir + "/trace_blob/empty.bin", conelab::storage::EncodeTraceChunk(chunk));
  for (const std::string& name : conelab::PresetNames()) {
    conelab::v1::SubmitCampaignRequest request;
    *request.mutable_spec() = *conelab::PresetCampaign(name);
    request.add_freqs_hz(1.0);
    request.set_replicates(2);
    Write(dir + "/campaign_proto/" + name + ".bin", request.SerializeAsString());
  }
  return 0;
}
