// Records the storage tests write: a running campaign "cmp-1" and a run of point 0 whose platform
// trace is a sine, `samples` long (two columns: t_s, x).
#pragma once

#include <cmath>

#include "storage/campaign_store.h"

namespace conelab::storage::testing {

inline v1::Campaign RunningCampaign(int runs_total, int runs_done) {
  v1::Campaign c;
  c.set_campaign_id("cmp-1");
  c.set_rig_id("rig");
  c.set_state(v1::CAMPAIGN_STATE_RUNNING);
  c.set_runs_total(runs_total);
  c.set_runs_done(runs_done);
  c.set_pacing(v1::PACING_FAST);
  return c;
}

inline RunRecord SineRun(int replicate, int samples) {
  RunRecord run;
  run.campaign_id = "cmp-1";
  run.point.set_point_index(0);
  run.point.set_motion("classical");
  run.replicate = replicate;
  v1::AxisResult a;
  a.set_axis("roll");
  a.set_sensitivity_db(-0.01 * replicate);
  run.axes.push_back(a);
  TraceData t{"platform", {"t_s", "x"}, {}};
  for (int k = 0; k < samples; ++k) {
    t.row_major.insert(t.row_major.end(), {k * 1e-3, std::sin(k * 0.37 + replicate)});
  }
  run.traces.push_back(std::move(t));
  return run;
}

}  // namespace conelab::storage::testing
