// Results as wire messages: one run's axes (rig::AxisResult <-> conelab.v1.AxisResult, degrees at
// this edge), the point header, and replicate statistics — computed once, in SI, by
// rig::Summarize, and converted here.
// The server stores and serves these; the CLI prints `sweep` and `campaign results` from the
// same messages, so both have one JSON shape.
#pragma once

#include <string>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "core/motion/motion.h"
#include "rig/campaign.h"
#include "rig/point_runner.h"

namespace conelab {

v1::AxisResult AxisResultMessage(const std::string& axis, int replicate, const rig::AxisResult& a);
rig::AxisResult AxisResultFromMessage(const v1::AxisResult& m);
// A point's header: motion, frequencies, amplitude, and the drift protocol it runs (settle and
// window from its timeline).
v1::PointResult PointHeaderMessage(int point_index, const rig::TestPointSpec& point);
// rig::Summarize's statistics of one axis as the wire carries them.
v1::AxisStatistics AxisStatisticsMessage(const std::string& axis, const rig::AxisStatistics& s);
// Statistics per axis of every run in `point` (replacing point->stats).
void SummarizePoint(v1::PointResult* point);

// The lower-case word for a campaign state, as the CLI, the log and the SQL views print it
// (CAMPAIGN_STATE_FINISHED: "finished").
std::string CampaignStateWord(v1::CampaignState state);

}  // namespace conelab
