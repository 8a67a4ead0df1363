#include "rig/hardware/emu/inclinometer_emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <random>

#include "core/common/format.h"
#include "core/math/units.h"
#include "core/sensor/inclinometer_model.h"
#include "rig/hardware/emu/emulator_support.h"

namespace conelab::rig {
namespace {

constexpr double kPhysicsHz = 1000.0;

// The sensor's truth on a rotation about itself: its orientation, rate and the specific force
// of gravity (no acceleration at the centre of rotation).
SensorTruth TruthOf(const RotationSample& r, double t_s) {
  SensorTruth truth;
  truth.t_s = t_s;
  truth.q_WS = r.q_WB;
  truth.rate_S = r.q_WB.conjugate() * r.w_WB_W;
  truth.specific_force_S = r.q_WB.conjugate() * Eigen::Vector3d(0, 0, kStandardGravity_m_s2);
  return truth;
}

}  // namespace

StatusOr<InclinometerFault> ParseInclinometerFault(std::string_view text) {
  const std::string kinds = "corrupt, noise, drop, stall, disconnect";
  StatusOr<FaultSpec> spec = SplitFault(text, kinds);
  if (!spec.ok()) return spec.status();
  InclinometerFault f;
  f.at_s = spec->at_s;
  const std::string& kind = spec->kind;
  if (kind == "corrupt") {
    f.kind = InclinometerFaultKind::kCorrupt;
  } else if (kind == "noise") {
    f.kind = InclinometerFaultKind::kNoise;
  } else if (kind == "drop") {
    f.kind = InclinometerFaultKind::kDrop;
  } else if (kind == "stall") {
    f.kind = InclinometerFaultKind::kStall;
  } else if (kind == "disconnect") {
    f.kind = InclinometerFaultKind::kDisconnect;
  } else {
    return InvalidArgument("--fault: unknown kind " + QuoteForMessage(kind) + " (" + kinds + ")");
  }
  return f;
}

StatusOr<std::unique_ptr<InclinometerEmulator>> InclinometerEmulator::Start(InclinometerEmulatorOptions options) {
  CONELAB_RETURN_IF_ERROR(bwvg::ValidateFormat(options.format));
  StatusOr<DeviceProfile> profile = ParseDeviceProfile(options.device);
  if (!profile.ok()) return profile.status();
  if (options.motion) CONELAB_RETURN_IF_ERROR(ValidateMotion(*options.motion));
  std::unique_ptr<InclinometerEmulator> e(new InclinometerEmulator());
  e->options_ = std::move(options);
  e->master_ = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (e->master_ < 0 || grantpt(e->master_) != 0 || unlockpt(e->master_) != 0) {
    return Status(StatusCode::kUnavailable, "cannot open a pseudo-terminal");
  }
  e->path_ = ptsname(e->master_);
  // Never blocked by a host that does not read: a serial line drops what nobody takes.
  fcntl(e->master_, F_SETFL, fcntl(e->master_, F_GETFL) | O_NONBLOCK);
  // Raw on the master side as well: the line discipline must not touch the frames' bytes.
  termios t{};
  tcgetattr(e->master_, &t);
  cfmakeraw(&t);
  tcsetattr(e->master_, TCSANOW, &t);
  e->thread_ = std::thread([raw = e.get()] { raw->Run(); });
  return e;
}

InclinometerEmulator::~InclinometerEmulator() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) close(master_);
}

void InclinometerEmulator::Run() {
  using Clock = std::chrono::steady_clock;
  const DeviceProfile profile = *ParseDeviceProfile(options_.device);
  InclinometerModel model(profile, kPhysicsHz, options_.seed);
  const bwvg::FrameFormat& f = options_.format;
  bwvg::StreamParser commands(f);
  std::mt19937 noise(static_cast<uint32_t>(options_.seed));
  double rate_hz = options_.initial_rate_hz, next_frame_s = 0.0;
  double roll_deg = 0.0, pitch_deg = 0.0;
  bool corrupt = false, noisy = false, drop = false, stall = false;
  int64_t frame_count = 0;
  std::vector<TiltReading> readings;
  const auto start = Clock::now();
  for (long cycle = 0; !stopping_; ++cycle) {
    const double t = static_cast<double>(cycle) / kPhysicsHz;
    for (InclinometerFault& fault : options_.faults) {
      if (fault.at_s < 0.0 || t < fault.at_s) continue;
      switch (fault.kind) {
        case InclinometerFaultKind::kCorrupt: corrupt = true; break;
        case InclinometerFaultKind::kNoise: noisy = true; break;
        case InclinometerFaultKind::kDrop: drop = true; break;
        case InclinometerFaultKind::kStall: stall = true; break;
        case InclinometerFaultKind::kDisconnect:
          close(master_);
          master_ = -1;
          return;
      }
      fault.at_s = -1.0;
    }
    // The device model on its motion.
    const RotationSample r = options_.motion ? EvaluateMotion(*options_.motion, t) : RotationSample{};
    model.Step(TruthOf(r, t));
    readings.clear();
    model.Drain(t, &readings);
    if (!readings.empty()) {
      roll_deg = RadToDeg(readings.back().roll_rad);
      pitch_deg = RadToDeg(readings.back().pitch_rad);
    }
    // The host's commands: the output rate, a read.
    std::string out;
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, 0) == 1) {
      char buf[256];
      const ssize_t n = read(master_, buf, sizeof buf);
      if (n > 0) commands.Feed(std::string_view(buf, static_cast<size_t>(n)));
    }
    const auto angles = [&] {
      const double resolution = bwvg::AngleResolution(f.angle_bytes);
      auto one = [&](double v) { return *bwvg::EncodeAngle(std::round(v / resolution) * resolution, f.angle_bytes); };
      return one(pitch_deg) + one(roll_deg) + one(0.0);  // X pitch, Y roll, Z reserved
    };
    while (std::optional<bwvg::Frame> c = commands.Next()) {
      if (c->command == bwvg::kSetOutputRate && c->data.size() == 1) {
        const double asked = bwvg::RateOfCode(static_cast<unsigned char>(c->data[0]));
        const bool ok = asked >= 0.0;
        if (ok) {
          rate_hz = asked;
          next_frame_s = t;
        }
        out += bwvg::EncodeFrame(f, c->address, bwvg::kSetOutputRateReply, std::string(1, ok ? '\0' : '\xff'));
      } else if (c->command == bwvg::kReadAngles) {
        out += bwvg::EncodeFrame(f, c->address, bwvg::kAnglesReply, angles());
      }
    }
    // The automatic output.
    if (rate_hz > 0.0 && t >= next_frame_s) {
      next_frame_s += 1.0 / rate_hz;
      ++frame_count;
      std::string frame = bwvg::EncodeFrame(f, 0, bwvg::kAnglesReply, angles());
      if (corrupt && frame_count % 10 == 0) frame[4] = static_cast<char>(frame[4] ^ 0x04);
      if (noisy) {
        for (int k = 0; k < 3; ++k) out.push_back(static_cast<char>(noise() % 256));
      }
      if (!(drop && frame_count % 2 == 0) && !stall) {
        out += frame;
        ++frames_sent_;
      }
    }
    if (!out.empty() && !stall) (void)!write(master_, out.data(), out.size());
    std::this_thread::sleep_until(start + std::chrono::microseconds(static_cast<long>(static_cast<double>(cycle + 1) * 1e6 / kPhysicsHz)));
  }
}

}  // namespace conelab::rig
