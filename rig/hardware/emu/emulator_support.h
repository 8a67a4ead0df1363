// What the emulators share: a fault's "KIND@SECONDS" split and checked, and the signal handling
// of their processes.
#pragma once

#include <signal.h>

#include <string>
#include <string_view>

#include "core/common/status.h"

namespace conelab::rig {

struct FaultSpec {
  std::string kind;
  double at_s = 0.0;
};
// "KIND@SECONDS" with SECONDS >= 0: INVALID_ARGUMENT naming `kinds` (the allowed ones) otherwise.
StatusOr<FaultSpec> SplitFault(std::string_view text, std::string_view kinds);

// SIGTERM and SIGINT blocked (call first in main), then waited for.
sigset_t BlockStopSignals();
void WaitForStopSignal(const sigset_t& signals);

}  // namespace conelab::rig
