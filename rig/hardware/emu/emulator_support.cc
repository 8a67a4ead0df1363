#include "rig/hardware/emu/emulator_support.h"

#include <cmath>
#include <cstdlib>

#include "core/common/format.h"

namespace conelab::rig {

StatusOr<FaultSpec> SplitFault(std::string_view text, std::string_view kinds) {
  const size_t at = text.rfind('@');
  if (at == std::string_view::npos) {
    return InvalidArgument("--fault must be KIND@SECONDS (" + std::string(kinds) + "), got " +
                           QuoteForMessage(std::string(text)));
  }
  FaultSpec f;
  f.kind = std::string(text.substr(0, at));
  const std::string when(text.substr(at + 1));
  char* end = nullptr;
  f.at_s = std::strtod(when.c_str(), &end);
  if (when.empty() || *end != '\0' || !std::isfinite(f.at_s) || f.at_s < 0) {
    return InvalidArgument("--fault: the time after @ must be seconds >= 0, got " + QuoteForMessage(when));
  }
  return f;
}

sigset_t BlockStopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

void WaitForStopSignal(const sigset_t& signals) {
  int signal_number = 0;
  sigwait(&signals, &signal_number);
}

}  // namespace conelab::rig
