// libFuzzer: a SubmitCampaignRequest as gRPC delivers it (protobuf bytes), through the
// frequency filter and the campaign validation of a submission.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "proto/convert/campaign_convert.h"
#include "fuzz_bounds.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  conelab::v1::SubmitCampaignRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  conelab::v1::CampaignSpec spec = request.spec();
  if (request.freqs_hz_size() > 0) {
    const std::vector<double> freqs(request.freqs_hz().begin(), request.freqs_hz().end());
    if (!conelab::FilterCampaignFrequencies(freqs, &spec).ok()) return 0;
  }
  if (request.replicates() != 0) spec.set_replicates(request.replicates());
  if (spec.points_size() > conelab::kFuzzMaxPoints) return 0;
  (void)conelab::PlanCampaign(spec, conelab::DefaultGeometry(), conelab::FuzzBounds());
  return 0;
}
