// libFuzzer: a SubmitCampaignRequest as gRPC delivers it (protobuf bytes), through the
// submission's resolution (preset, overrides) and the campaign validation.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "rig/plan.h"
#include "fuzz_bounds.h"
#include "rig/twin/twin_rig.h"

// The rig every input is planned for: the twin on the default platform.
static const conelab::rig::RigCapabilities kRig = conelab::rig::TwinCapabilities();

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  conelab::v1::SubmitCampaignRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  // As the server resolves a submission: its spec or preset, with its overrides.
  conelab::StatusOr<conelab::v1::CampaignSpec> resolved = conelab::ResolveSubmission(request);
  if (!resolved.ok()) return 0;
  const conelab::v1::CampaignSpec& spec = *resolved;
  if (spec.points_size() > conelab::kFuzzMaxPoints) return 0;
  (void)conelab::PlanCampaign(spec, kRig, conelab::FuzzBounds());
  return 0;
}
