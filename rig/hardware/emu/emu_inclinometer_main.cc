// conelab-emu-inclinometer — an emulated BW-VG-class inclinometer on a pseudo-terminal, its
// readings from the twin's device model on a motion (docs/hardware.md).
//
//   conelab-emu-inclinometer --protocol bw-vg [--rate HZ] [--device PROFILE] [--cone DEG@HZ]
//                            [--address-bytes 1|2|4] [--angle-bytes 3|4] [--seed N]
//                            [--fault KIND@T]... [--version]
//
// Prints "pty /dev/pts/N" once the pseudo-terminal is open; SIGTERM or SIGINT stop it. Exit
// status: 0 after a stop, 2 bad arguments, 1 a failure to start.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/math/units.h"
#include "rig/hardware/emu/emulator_support.h"
#include "rig/hardware/emu/inclinometer_emulator.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace {

const char* kUsage =
    "usage: conelab-emu-inclinometer --protocol bw-vg [--rate HZ] [--device PROFILE] [--cone DEG@HZ]\n"
    "                                [--address-bytes 1|2|4] [--angle-bytes 3|4] [--seed N] [--fault KIND@T]...\n"
    "  --protocol P        bw-vg: the 0x77 binary frames (the ascii line protocol is not emulated yet)\n"
    "  --rate HZ           automatic output from the start (5, 10, 20, 25, 50, 100, 200, 500; default:\n"
    "                      none until the host sets one with 0x0C)\n"
    "  --device PROFILE    the device model the readings come from, default bw-vg500 (see conelab simulate --help)\n"
    "  --cone DEG@HZ       the sensor rides a classical cone of DEG half-angle at HZ (default: at rest, level)\n"
    "  --address-bytes N   the frames' address width, default 1\n"
    "  --angle-bytes N     3 (SXXX.YY, default) or 4 (SXXX.YYY0)\n"
    "  --seed N            the device model's noise seed, default 1\n"
    "  --fault KIND@T      from T s (repeatable): corrupt | noise | drop | stall | disconnect\n";

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "conelab-emu-inclinometer: %s\n", message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  const sigset_t signals = conelab::rig::BlockStopSignals();
  conelab::rig::InclinometerEmulatorOptions options;
  std::string protocol;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (arg == "--version") {
      std::printf("conelab-emu-inclinometer %s\n", CONELAB_VERSION);
      return 0;
    }
    if (i + 1 >= argc) return Fail(2, arg + " needs a value (see --help)");
    const std::string value = argv[++i];
    char* end = nullptr;
    if (arg == "--protocol") {
      protocol = value;
    } else if (arg == "--rate") {
      options.initial_rate_hz = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !conelab::rig::bwvg::RateCode(options.initial_rate_hz) || options.initial_rate_hz <= 0) {
        return Fail(2, "--rate must be one of 5, 10, 20, 25, 50, 100, 200, 500 Hz, got '" + value + "'");
      }
    } else if (arg == "--device") {
      options.device = value;
    } else if (arg == "--cone") {
      const size_t at = value.find('@');
      const double deg = std::strtod(value.c_str(), &end);
      const double hz = at == std::string::npos ? 0.0 : std::strtod(value.c_str() + at + 1, nullptr);
      if (at == std::string::npos || end != value.c_str() + at || !(deg > 0 && deg <= 45) || !(hz > 0 && hz <= 10)) {
        return Fail(2, "--cone must be DEG@HZ with DEG in (0, 45] and HZ in (0, 10], got '" + value + "'");
      }
      options.motion = conelab::ClassicalCone{conelab::DegToRad(deg), hz, false};
    } else if (arg == "--address-bytes") {
      options.format.address_bytes = std::atoi(value.c_str());
    } else if (arg == "--angle-bytes") {
      options.format.angle_bytes = std::atoi(value.c_str());
    } else if (arg == "--seed") {
      options.seed = std::strtoull(value.c_str(), &end, 10);
      if (*end != '\0') return Fail(2, "--seed must be a whole number, got '" + value + "'");
    } else if (arg == "--fault") {
      conelab::StatusOr<conelab::rig::InclinometerFault> f = conelab::rig::ParseInclinometerFault(value);
      if (!f.ok()) return Fail(2, f.status().message());
      options.faults.push_back(*f);
    } else {
      return Fail(2, "unknown option " + arg + " (see --help)");
    }
  }
  if (protocol != "bw-vg") {
    return Fail(2, protocol.empty() ? "--protocol is required (see --help)"
                                    : protocol == "ascii" ? "--protocol ascii is not emulated yet (bw-vg is)"
                                                          : "--protocol must be bw-vg or ascii, got '" + protocol + "'");
  }
  conelab::StatusOr<std::unique_ptr<conelab::rig::InclinometerEmulator>> emulator =
      conelab::rig::InclinometerEmulator::Start(options);
  if (!emulator.ok()) {
    return Fail(emulator.status().code() == conelab::StatusCode::kInvalidArgument ? 2 : 1, emulator.status().message());
  }
  std::printf("pty %s\n", (*emulator)->path().c_str());
  std::fflush(stdout);
  conelab::rig::WaitForStopSignal(signals);
  return 0;
}
