// conelab-emu-hexapod — an emulated C-887-class hexapod controller (GCS 2.0 over TCP) with the
// digital twin's legs and kinematics behind it, for drivers and rigs without hardware.
//
//   conelab-emu-hexapod --listen 127.0.0.1:0 [--fault KIND@T]... [--servo-rate HZ]
//                       [--reference-s S] [--version]
//
// Prints "listening on 127.0.0.1:PORT" once it serves; SIGTERM or SIGINT stop it. Exit status:
// 0 after a stop, 2 bad arguments, 1 a failure to start.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rig/hardware/emu/emulator_support.h"
#include "rig/hardware/emu/gcs_server.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace {

const char* kUsage =
    "usage: conelab-emu-hexapod --listen 127.0.0.1:PORT [--fault KIND@T]... [--servo-rate HZ] [--reference-s S]\n"
    "  --listen ADDR       loopback address to serve GCS on (port 0: pick one; PI's is 50000)\n"
    "  --fault KIND@T      inject a fault T s after start (repeatable): error:CODE (the next set\n"
    "                      command fails with GCS error CODE) | unreachable (VMO? 0, MOV error 7) |\n"
    "                      following-error (a moving platform stops, error 1024, servo off) |\n"
    "                      stall (nothing is answered) | disconnect (clients dropped, new refused)\n"
    "  --servo-rate HZ     the emulated servo cycle, default 1000\n"
    "  --reference-s S     how long FRF keeps the controller busy, default 0.5\n";

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "conelab-emu-hexapod: %s\n", message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  const sigset_t signals = conelab::rig::BlockStopSignals();
  std::string listen;
  conelab::rig::HexapodEmulatorOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (arg == "--version") {
      std::printf("conelab-emu-hexapod %s\n", CONELAB_VERSION);
      return 0;
    }
    if (i + 1 >= argc) return Fail(2, arg + " needs a value (see --help)");
    const std::string value = argv[++i];
    char* end = nullptr;
    if (arg == "--listen") {
      listen = value;
    } else if (arg == "--fault") {
      conelab::StatusOr<conelab::rig::EmulatorFault> f = conelab::rig::ParseEmulatorFault(value);
      if (!f.ok()) return Fail(2, f.status().message());
      options.faults.push_back(*f);
    } else if (arg == "--servo-rate") {
      options.servo_rate_hz = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !(options.servo_rate_hz >= 100 && options.servo_rate_hz <= 10000)) {
        return Fail(2, "--servo-rate must be in [100, 10000] Hz, got '" + value + "'");
      }
    } else if (arg == "--reference-s") {
      options.reference_s = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !(options.reference_s >= 0 && options.reference_s <= 600)) {
        return Fail(2, "--reference-s must be in [0, 600] s, got '" + value + "'");
      }
    } else {
      return Fail(2, "unknown option " + arg + " (see --help)");
    }
  }
  if (listen.empty()) return Fail(2, "--listen is required (see --help)");
  conelab::StatusOr<std::unique_ptr<conelab::rig::GcsServer>> server =
      conelab::rig::GcsServer::Start(listen, options);
  if (!server.ok()) return Fail(server.status().code() == conelab::StatusCode::kInvalidArgument ? 2 : 1,
                                server.status().message());
  std::printf("listening on %s:%d\n", listen.substr(0, listen.rfind(':')).c_str(), (*server)->port());
  std::fflush(stdout);
  conelab::rig::WaitForStopSignal(signals);
  return 0;
}
