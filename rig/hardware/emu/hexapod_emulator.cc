#include "rig/hardware/emu/hexapod_emulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/common/format.h"
#include "core/kinematics/stewart_kinematics.h"
#include "rig/hardware/emu/emulator_support.h"
#include "rig/twin/simulated_rig.h"

namespace conelab::rig {
namespace {

constexpr double kOnTargetMm = 1e-3;  // ONT? tolerance: 1 um, and 1e-3 deg for U V W
constexpr int kWaveTables = 6;        // wave tables and generators 1..6, generator g drives axis g
constexpr int kRecordTables = 16;
constexpr size_t kTablePoints = 262144;  // each wave and record table

int AxisIndex(std::string_view name) {
  for (size_t i = 0; i < gcs::kAxes.size(); ++i) {
    if (name == gcs::kAxes[i]) return static_cast<int>(i);
  }
  return -1;
}

std::string Fixed(double v) { return FormatFixed(v, 6); }

}  // namespace

StatusOr<EmulatorFault> ParseEmulatorFault(std::string_view text) {
  const std::string kinds = "error:CODE, unreachable, following-error, stall, disconnect";
  StatusOr<FaultSpec> spec = SplitFault(text, kinds);
  if (!spec.ok()) return spec.status();
  EmulatorFault f;
  f.at_s = spec->at_s;
  const std::string& kind = spec->kind;
  if (kind.rfind("error:", 0) == 0) {
    f.kind = EmulatorFaultKind::kError;
    f.code = std::atoi(kind.c_str() + 6);
    if (f.code <= 0) return InvalidArgument("--fault error:CODE needs a GCS error code > 0, got " + QuoteForMessage(kind));
  } else if (kind == "unreachable") {
    f.kind = EmulatorFaultKind::kUnreachable;
  } else if (kind == "following-error") {
    f.kind = EmulatorFaultKind::kFollowingError;
  } else if (kind == "stall") {
    f.kind = EmulatorFaultKind::kStall;
  } else if (kind == "disconnect") {
    f.kind = EmulatorFaultKind::kDisconnect;
  } else {
    return InvalidArgument("--fault: unknown kind " + QuoteForMessage(kind) + " (" + kinds + ")");
  }
  return f;
}

class HexapodEmulator::State {
 public:
  explicit State(HexapodEmulatorOptions options)
      : options_(std::move(options)), dt_(1.0 / options_.servo_rate_hz), twin_(TwinConfig(options_)),
        velocity_(options_.velocity) {
    (void)twin_.platform().BringUp();
    actual_ = options_.geometry.HomePose();
    last_setpoint_ = InverseKinematics(options_.geometry, actual_);
  }

  std::string Execute(std::string_view line) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stalled_) return "";
    const gcs::CommandLine c = gcs::SplitCommand(line);
    if (c.mnemonic.empty()) return "";
    const std::string& m = c.mnemonic;
    // Queries and the few commands a busy controller still takes.
    if (m == "ERR?") {
      const int code = error_;
      error_ = gcs::kNoError;
      return std::to_string(code) + "\n";
    }
    if (m == "*IDN?") return options_.identity + "\n";
    if (busy()) return Refuse(gcs::kControllerBusy);
    if (m == "POS?") return AxisAnswer(c.args, [&](int i) { return Fixed(MeasuredGcs()[static_cast<size_t>(i)]); });
    if (m == "MOV?") return AxisAnswer(c.args, [&](int i) { return Fixed(target_[static_cast<size_t>(i)]); });
    if (m == "ONT?") return AxisAnswer(c.args, [&](int i) { return OnTarget(i) ? "1" : "0"; });
    if (m == "SVO?") return AxisAnswer(c.args, [&](int) { return servo_ ? "1" : "0"; });
    if (m == "FRF?") return AxisAnswer(c.args, [&](int) { return referenced_ ? "1" : "0"; });
    if (m == "VLS?") return Fixed(velocity_) + "\n";
    if (m == "SPI?") {
      return "R=" + Fixed(pivot_mm_.x()) + " \nS=" + Fixed(pivot_mm_.y()) + " \nT=" + Fixed(pivot_mm_.z()) + "\n";
    }
    if (m == "VMO?") {
      gcs::GcsPose pose{};
      if (const int e = ParsePose(c.args, &pose); e != gcs::kNoError) return Refuse(e);
      return Reachable(pose) ? "1\n" : "0\n";
    }
    if (m == "WMS?") {
      std::string out;
      for (int t = 1; t <= kWaveTables; ++t) out += std::to_string(t) + "=" + std::to_string(kTablePoints) + (t < kWaveTables ? " \n" : "\n");
      return out;
    }
    if (m == "TNR?") return std::to_string(kRecordTables) + "\n";
    if (m == "RTR?") return std::to_string(record_rate_) + "\n";
    if (m == "DRL?") {
      std::string out;
      for (int t = 1; t <= kRecordTables; ++t) {
        out += std::to_string(t) + "=" + std::to_string(records_[static_cast<size_t>(t)].data.size()) + (t < kRecordTables ? " \n" : "\n");
      }
      return out;
    }
    if (m == "DRR?") return ReadRecord(c.args);
    if (!m.empty() && m.back() == '?') return Refuse(gcs::kUnknownCommand);
    // Set commands: never answered.
    if (pending_error_ != 0) {
      const int e = pending_error_;
      pending_error_ = 0;
      error_ = e;
      return "";
    }
    error_ = SetCommand(c);
    return "";
  }

  std::string ExecuteByte(char command) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stalled_) return "";
    if (command == gcs::kReady) return std::string(1, static_cast<char>(busy() ? gcs::kBusyByte : gcs::kReadyByte));
    if (command == gcs::kMotionStatus) return moving() ? "3F\n" : "0\n";
    if (command == gcs::kStopAll) {
      Stop();
      return "";
    }
    error_ = gcs::kUnknownCommand;
    return "";
  }

  void Tick() {
    std::lock_guard<std::mutex> lock(mutex_);
    t_ += dt_;
    ApplyFaults();
    if (busy_until_ > 0.0 && t_ >= busy_until_) {
      busy_until_ = 0.0;
      referenced_ = true;
    }
    // The wave generators: each running one sets its axis to its table's next point.
    if (waves_running_) StepWaves();
    // The commanded pose: along the straight line of the move at the system velocity.
    if (move_duration_s_ > 0.0) {
      const double s = std::min(1.0, (t_ - move_start_t_) / move_duration_s_);
      for (size_t i = 0; i < 6; ++i) commanded_[i] = move_start_[i] + s * (target_[i] - move_start_[i]);
      if (s >= 1.0) move_duration_s_ = 0.0;
    }
    // The twin's legs follow the commanded pose's inverse kinematics; the measured pose is the
    // forward kinematics of their encoders.
    const LegVector setpoint = InverseKinematics(options_.geometry, gcs::PoseOfGcs(options_.geometry, commanded_, pivot_mm_));
    const LegVector rates = (setpoint - last_setpoint_) / dt_;
    last_setpoint_ = setpoint;
    if (servo_ && twin_.platform().Command(setpoint, rates).ok()) {
      double t = 0.0;
      LegVector measured;
      if (twin_.platform().ReadLegs(&measured, &t).ok()) {
        const FkResult fk = ForwardKinematics(options_.geometry, measured, actual_);
        if (fk.ok()) actual_ = fk.pose;
      }
    }
    if (recording_ && record_cycle_++ % record_rate_ == 0) Record();
  }

  double time_s() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return t_;
  }
  bool stalled() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stalled_;
  }
  bool disconnected() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return disconnected_;
  }

 private:
  static StewartTwinConfig TwinConfig(const HexapodEmulatorOptions& o) {
    StewartTwinConfig c;
    c.geometry = o.geometry;
    c.servo_rate_hz = o.servo_rate_hz;
    c.device_warmup_s = 0.0;
    return c;
  }

  bool busy() const { return busy_until_ > 0.0; }
  bool moving() const {
    if (move_duration_s_ > 0.0 || waves_running_) return true;
    for (int i = 0; i < 6; ++i) {
      if (!OnTarget(i)) return true;
    }
    return false;
  }
  gcs::GcsPose MeasuredGcs() const { return gcs::GcsOfPose(options_.geometry, actual_, pivot_mm_); }
  bool OnTarget(int i) const {
    return move_duration_s_ == 0.0 && std::abs(MeasuredGcs()[static_cast<size_t>(i)] - target_[static_cast<size_t>(i)]) < kOnTargetMm;
  }
  bool Reachable(const gcs::GcsPose& pose) const {
    if (unreachable_) return false;
    return CheckWorkspace(options_.geometry, gcs::PoseOfGcs(options_.geometry, pose, pivot_mm_)).ok();
  }

  std::string Refuse(int code) {
    error_ = code;
    return "";
  }

  // "ITEM=VALUE" lines for the asked axes (none: all six); an unknown axis refuses the query.
  template <typename F>
  std::string AxisAnswer(const std::vector<std::string>& args, F value) {
    std::vector<int> axes;
    for (const std::string& a : args) {
      const int i = AxisIndex(a);
      if (i < 0) return Refuse(gcs::kInvalidAxis);
      axes.push_back(i);
    }
    if (axes.empty()) axes = {0, 1, 2, 3, 4, 5};
    std::string out;
    for (size_t k = 0; k < axes.size(); ++k) {
      out += std::string(gcs::kAxes[static_cast<size_t>(axes[k])]) + "=" + value(axes[k]) + (k + 1 < axes.size() ? " \n" : "\n");
    }
    return out;
  }

  // "X v Y v ..." over the commanded pose (axes not named keep their target).
  int ParsePose(const std::vector<std::string>& args, gcs::GcsPose* pose) const {
    if (args.empty() || args.size() % 2 != 0) return gcs::kWrongParameterCount;
    *pose = target_;
    for (size_t k = 0; k < args.size(); k += 2) {
      const int i = AxisIndex(args[k]);
      if (i < 0) return gcs::kInvalidAxis;
      StatusOr<double> v = gcs::ParseNumber(args[k + 1], "value");
      if (!v.ok()) return gcs::kInvalidNumber;
      (*pose)[static_cast<size_t>(i)] = *v;
    }
    return gcs::kNoError;
  }

  int SetCommand(const gcs::CommandLine& c) {
    const std::string& m = c.mnemonic;
    if (m == "MOV") {
      gcs::GcsPose pose{};
      if (const int e = ParsePose(c.args, &pose); e != gcs::kNoError) return e;
      if (!referenced_ || !servo_) return gcs::kMoveWithoutReferenceOrServo;
      if (waves_running_) return gcs::kWaveGeneratorActive;
      if (!Reachable(pose)) return gcs::kPositionOutOfLimits;
      if (trigger_ == 1) StartRecording();
      move_start_ = commanded_;
      target_ = pose;
      move_start_t_ = t_;
      double longest = 0.0;
      for (size_t i = 0; i < 6; ++i) longest = std::max(longest, std::abs(target_[i] - move_start_[i]));
      move_duration_s_ = std::max(dt_, longest / velocity_);
      return gcs::kNoError;
    }
    if (m == "SVO") {
      if (c.args.empty() || c.args.size() % 2 != 0) return gcs::kWrongParameterCount;
      bool on = servo_;
      for (size_t k = 0; k < c.args.size(); k += 2) {
        if (AxisIndex(c.args[k]) < 0) return gcs::kInvalidAxis;
        if (c.args[k + 1] != "0" && c.args[k + 1] != "1") return gcs::kParameterSyntax;
        on = c.args[k + 1] == "1";  // the hexapod's axes switch together
      }
      if (!on) Freeze();
      servo_ = on;
      return gcs::kNoError;
    }
    if (m == "FRF") {
      for (const std::string& a : c.args) {
        if (AxisIndex(a) < 0) return gcs::kInvalidAxis;
      }
      if (!servo_) return gcs::kMoveWithoutReferenceOrServo;
      busy_until_ = t_ + options_.reference_s;
      return gcs::kNoError;
    }
    if (m == "VLS") {
      if (c.args.size() != 1) return gcs::kWrongParameterCount;
      StatusOr<double> v = gcs::ParseNumber(c.args[0], "VLS");
      if (!v.ok()) return gcs::kInvalidNumber;
      if (moving()) return gcs::kNotAllowedWhileMoving;
      if (*v <= 0.0 || *v > options_.max_velocity) return gcs::kVelocityOutOfLimits;
      velocity_ = *v;
      return gcs::kNoError;
    }
    if (m == "SPI") {
      if (c.args.empty() || c.args.size() % 2 != 0) return gcs::kWrongParameterCount;
      if (commanded_[3] != 0.0 || commanded_[4] != 0.0 || commanded_[5] != 0.0) return gcs::kPivotNotSettable;
      Eigen::Vector3d pivot = pivot_mm_;
      for (size_t k = 0; k < c.args.size(); k += 2) {
        // R S T, as the hexapod names its pivot coordinates; X Y Z too (sources differ).
        const std::string& a = c.args[k];
        const int i = a == "R" || a == "X" ? 0 : a == "S" || a == "Y" ? 1 : a == "T" || a == "Z" ? 2 : -1;
        if (i < 0) return gcs::kInvalidAxis;
        StatusOr<double> v = gcs::ParseNumber(c.args[k + 1], "SPI");
        if (!v.ok()) return gcs::kInvalidNumber;
        pivot[i] = *v;
      }
      // The platform stays where it is: its pose is re-expressed about the new pivot.
      const Pose now = gcs::PoseOfGcs(options_.geometry, commanded_, pivot_mm_);
      pivot_mm_ = pivot;
      commanded_ = target_ = move_start_ = gcs::GcsOfPose(options_.geometry, now, pivot_mm_);
      return gcs::kNoError;
    }
    if (m == "STP" || m == "HLT") {
      Stop();
      return gcs::kStopped;
    }
    if (m == "WAV") return SetWave(c.args);
    if (m == "WSL" || m == "WGC" || m == "WGO") return SetGenerators(m, c.args);
    if (m == "DRC") {
      if (c.args.size() != 3) return gcs::kWrongParameterCount;
      const int t = std::atoi(c.args[0].c_str());
      if (t < 1 || t > kRecordTables) return gcs::kRecordTableMissing;
      const int axis = AxisIndex(c.args[1]);
      const int option = std::atoi(c.args[2].c_str());
      if (option != 0 && (axis < 0 || (option != 1 && option != 2))) return gcs::kBadRecordOption;
      records_[static_cast<size_t>(t)] = {option == 0 ? -1 : axis, option, {}};
      return gcs::kNoError;
    }
    if (m == "RTR") {
      if (c.args.size() != 1) return gcs::kWrongParameterCount;
      const int n = std::atoi(c.args[0].c_str());
      if (n < 1 || n > 10000) return gcs::kParameterOutOfRange;
      record_rate_ = n;
      return gcs::kNoError;
    }
    if (m == "DRT") {
      // DRT <table> <trigger> <value>: the same trigger for every table (table 0: all). Triggers:
      // 1 the next position-changing command (MOV, WGO), 4 now, 9 a wave generator's start.
      if (c.args.size() != 3) return gcs::kWrongParameterCount;
      const int t = std::atoi(c.args[0].c_str()), trigger = std::atoi(c.args[1].c_str());
      if (t < 0 || t > kRecordTables) return gcs::kRecordTableMissing;
      if (trigger != 1 && trigger != 4 && trigger != 9) return gcs::kParameterOutOfRange;
      trigger_ = trigger;
      if (trigger == 4) StartRecording();
      return gcs::kNoError;
    }
    return gcs::kUnknownCommand;
  }

  // The commanded pose holds where it is now.
  void Freeze() {
    target_ = commanded_;
    move_duration_s_ = 0.0;
  }
  void Stop() {
    Freeze();
    waves_running_ = false;
    error_ = gcs::kStopped;
  }

  // WAV <table> X|& PNT <start> <n> <values...>: X starts the table anew, & appends.
  int SetWave(const std::vector<std::string>& a) {
    if (a.size() < 5) return gcs::kWrongParameterCount;
    const int t = std::atoi(a[0].c_str());
    if (t < 1 || t > kWaveTables) return gcs::kParameterOutOfRange;
    if ((a[1] != "X" && a[1] != "&") || a[2] != "PNT") return gcs::kParameterSyntax;
    const long n = std::atol(a[4].c_str());
    if (n < 1 || static_cast<size_t>(n) != a.size() - 5) return gcs::kWrongParameterCount;
    if (waves_running_) return gcs::kWaveGeneratorActive;
    std::vector<double>& table = waves_[static_cast<size_t>(t)];
    if (a[1] == "X") table.clear();
    if (table.size() + static_cast<size_t>(n) > kTablePoints) return gcs::kParameterOutOfRange;
    for (size_t k = 5; k < a.size(); ++k) {
      StatusOr<double> v = gcs::ParseNumber(a[k], "WAV");
      if (!v.ok()) return gcs::kInvalidNumber;
      table.push_back(*v);
    }
    return gcs::kNoError;
  }

  // WSL <gen> <table>, WGC <gen> <cycles>, WGO <gen> <0|1>: pairs for generators 1..6.
  int SetGenerators(const std::string& m, const std::vector<std::string>& a) {
    if (a.empty() || a.size() % 2 != 0) return gcs::kWrongParameterCount;
    for (size_t k = 0; k < a.size(); k += 2) {
      const int g = std::atoi(a[k].c_str()), v = std::atoi(a[k + 1].c_str());
      if (g < 1 || g > kWaveTables) return gcs::kParameterOutOfRange;
      const size_t gi = static_cast<size_t>(g);
      if (m == "WSL") {
        if (v < 0 || v > kWaveTables) return gcs::kParameterOutOfRange;
        table_of_[gi] = v;
      } else if (m == "WGC") {
        if (v < 0) return gcs::kParameterOutOfRange;
        cycles_[gi] = v;
      } else if (v == 1) {
        if (!referenced_ || !servo_) return gcs::kMoveWithoutReferenceOrServo;
        if (table_of_[gi] == 0 || waves_[static_cast<size_t>(table_of_[gi])].empty()) return gcs::kParameterOutOfRange;
        running_[gi] = true;
      } else if (v == 0) {
        running_[gi] = false;
      } else {
        return gcs::kParameterOutOfRange;
      }
    }
    if (m == "WGO") {
      const bool any = std::any_of(running_.begin(), running_.end(), [](bool r) { return r; });
      if (any && !waves_running_) {
        // All started generators begin together, on the next servo cycle.
        Freeze();
        wave_index_ = 0;
        if (trigger_ == 9 || trigger_ == 1) StartRecording();
      }
      waves_running_ = any;
    }
    return gcs::kNoError;
  }

  void StepWaves() {
    bool any = false;
    for (int g = 1; g <= kWaveTables; ++g) {
      const size_t gi = static_cast<size_t>(g);
      if (!running_[gi]) continue;
      const std::vector<double>& table = waves_[static_cast<size_t>(table_of_[gi])];
      if (cycles_[gi] > 0 && wave_index_ >= table.size() * static_cast<size_t>(cycles_[gi])) {
        running_[gi] = false;  // done: the axis holds its last point
        continue;
      }
      commanded_[gi - 1] = target_[gi - 1] = table[wave_index_ % table.size()];
      any = true;
    }
    ++wave_index_;
    waves_running_ = any;
  }

  void StartRecording() {
    for (RecordTable& r : records_) r.data.clear();
    recording_ = true;
    record_cycle_ = 0;
  }

  void Record() {
    const gcs::GcsPose measured = MeasuredGcs();
    bool full = false;
    for (RecordTable& r : records_) {
      if (r.option == 0 || r.axis < 0) continue;
      if (r.data.size() >= kTablePoints) {
        full = true;
        continue;
      }
      r.data.push_back(r.option == 2 ? measured[static_cast<size_t>(r.axis)] : commanded_[static_cast<size_t>(r.axis)]);
    }
    if (full) recording_ = false;
  }

  // DRR? <offset> <n> <tables...>: offset 1-based.
  std::string ReadRecord(const std::vector<std::string>& a) {
    if (a.size() < 3) return Refuse(gcs::kWrongParameterCount);
    const long offset = std::atol(a[0].c_str()), n = std::atol(a[1].c_str());
    if (offset < 1 || n < 1) return Refuse(gcs::kParameterOutOfRange);
    std::vector<size_t> tables;
    std::vector<std::pair<std::string, std::string>> header = {
        {"REM", "conelab-emu-hexapod data recorder"}, {"VERSION", "1"}, {"TYPE", "1"}, {"SEPARATOR", "32"},
        {"DIM", std::to_string(a.size() - 2)},
        {"SAMPLE_TIME", FormatNumber(dt_ * record_rate_)}, {"NDATA", std::to_string(n)}};
    for (size_t k = 2; k < a.size(); ++k) {
      const int t = std::atoi(a[k].c_str());
      if (t < 1 || t > kRecordTables || records_[static_cast<size_t>(t)].option == 0) return Refuse(gcs::kRecordTableMissing);
      const RecordTable& r = records_[static_cast<size_t>(t)];
      if (r.data.size() < static_cast<size_t>(offset - 1 + n)) return Refuse(gcs::kNotEnoughRecordedData);
      header.emplace_back("NAME" + std::to_string(k - 2), std::string(gcs::kAxes[static_cast<size_t>(r.axis)]) +
                                                              (r.option == 2 ? " actual position" : " commanded position"));
      tables.push_back(static_cast<size_t>(t));
    }
    std::vector<std::vector<double>> rows(static_cast<size_t>(n));
    for (long i = 0; i < n; ++i) {
      for (const size_t t : tables) rows[static_cast<size_t>(i)].push_back(records_[t].data[static_cast<size_t>(offset - 1 + i)]);
    }
    return gcs::FormatGcsArray(header, rows, 6);
  }

  void ApplyFaults() {
    for (EmulatorFault& f : options_.faults) {
      if (f.at_s < 0.0 || t_ < f.at_s) continue;
      switch (f.kind) {
        case EmulatorFaultKind::kError: pending_error_ = f.code; break;
        case EmulatorFaultKind::kUnreachable: unreachable_ = true; break;
        case EmulatorFaultKind::kStall: stalled_ = true; break;
        case EmulatorFaultKind::kDisconnect: disconnected_ = true; break;
        case EmulatorFaultKind::kFollowingError:
          if (!moving()) continue;  // it strikes a moving platform
          Freeze();
          servo_ = false;
          error_ = gcs::kMotionError;
          break;
      }
      f.at_s = -1.0;  // once
    }
  }

  mutable std::mutex mutex_;
  HexapodEmulatorOptions options_;
  const double dt_;
  SimulatedStewartRig twin_;
  double t_ = 0.0;
  int error_ = gcs::kNoError;
  int pending_error_ = 0;
  bool referenced_ = false;
  bool servo_ = false;
  bool unreachable_ = false;
  bool stalled_ = false;
  bool disconnected_ = false;
  double busy_until_ = 0.0;
  double velocity_;
  Eigen::Vector3d pivot_mm_ = Eigen::Vector3d::Zero();
  gcs::GcsPose commanded_{}, target_{}, move_start_{};
  double move_start_t_ = 0.0, move_duration_s_ = 0.0;
  // Wave generators (index 1..6; generator g drives axis g) and their tables.
  std::array<std::vector<double>, kWaveTables + 1> waves_;
  std::array<int, kWaveTables + 1> table_of_{};
  std::array<int, kWaveTables + 1> cycles_ = {1, 1, 1, 1, 1, 1, 1};
  std::array<bool, kWaveTables + 1> running_{};
  bool waves_running_ = false;
  size_t wave_index_ = 0;
  // The data recorder: tables 1..16, each an axis and an option (1 commanded, 2 measured).
  struct RecordTable {
    int axis = -1;
    int option = 0;
    std::vector<double> data;
  };
  std::array<RecordTable, kRecordTables + 1> records_;
  int record_rate_ = 1;
  int trigger_ = 9;
  bool recording_ = false;
  long record_cycle_ = 0;
  Pose actual_;
  LegVector last_setpoint_ = LegVector::Zero();
};

HexapodEmulator::HexapodEmulator(HexapodEmulatorOptions options)
    : state_(std::make_unique<State>(std::move(options))) {}
HexapodEmulator::~HexapodEmulator() = default;
std::string HexapodEmulator::Execute(std::string_view line) { return state_->Execute(line); }
std::string HexapodEmulator::ExecuteByte(char command) { return state_->ExecuteByte(command); }
void HexapodEmulator::Tick() { state_->Tick(); }
double HexapodEmulator::time_s() const { return state_->time_s(); }
bool HexapodEmulator::stalled() const { return state_->stalled(); }
bool HexapodEmulator::disconnected() const { return state_->disconnected(); }

}  // namespace conelab::rig
