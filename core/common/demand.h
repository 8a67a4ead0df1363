// CONELAB_DEMAND(condition): an invariant that must hold in every build type. When it does not,
// the program prints the condition and its location and aborts — loudly, as Drake's DRAKE_DEMAND.
// Use it for programming errors only; expected failures return a conelab::Status.
#pragma once

namespace conelab::internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line);
}  // namespace conelab::internal

#define CONELAB_DEMAND(condition)                                                    \
  do {                                                                               \
    if (!(condition)) ::conelab::internal::DemandFailed(#condition, __FILE__, __LINE__); \
  } while (false)
