// libFuzzer: a campaign file (JSON of conelab.v1.CampaignSpec) through the parser with line
// locations and the whole validation a submission gets. Any input: a Status, never a crash,
// a hang or undefined behaviour.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "conelab/v1/campaign.pb.h"
#include "rig/plan.h"
#include "fuzz_bounds.h"
#include "proto/convert/json_message.h"
#include "rig/twin/twin_rig.h"

// The rig every input is planned for: the twin on the default platform.
static const conelab::rig::RigCapabilities kRig = conelab::rig::TwinCapabilities();

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  conelab::v1::CampaignSpec spec;
  if (!conelab::ParseJsonMessage(json, "campaign", &spec).ok()) return 0;
  if (spec.points_size() > conelab::kFuzzMaxPoints) return 0;
  (void)conelab::PlanCampaign(spec, kRig, conelab::FuzzBounds());
  return 0;
}
