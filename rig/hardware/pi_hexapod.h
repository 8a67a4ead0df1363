// A PI hexapod controller of the C-887 class, driven over TCP in GCS 2.0 (rig/hardware/gcs.h):
// identity, referencing, servo, velocity, pivot point, reachability, motion, position, stops
// and the error queue, each a typed call. Every set command is followed by ERR? (as PI's own
// libraries do by default), so a refused command is a Status naming it and the controller's
// code, never silently ignored; every wait is bounded by the timeout.
//
// Units at this interface are GCS's: X Y Z [mm], U V W [deg], pivot R S T [mm]; the conversion
// to conelab's poses is gcs::PoseOfGcs / GcsOfPose.
//
// Not thread-safe: one owner sends its commands in order.
#pragma once

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "rig/hardware/gcs.h"
#include "rig/hardware/tcp_link.h"

namespace conelab::rig {

struct PiHexapodOptions {
  std::string endpoint;        // HOST:PORT, default port gcs::kDefaultPort
  double timeout_s = 2.0;      // each answer
  double reference_timeout_s = 120.0;  // FRF: the reference move of a real hexapod takes a while
};

class PiHexapod {
 public:
  static StatusOr<std::unique_ptr<PiHexapod>> Connect(const PiHexapodOptions& options);

  // *IDN?: the controller's identification line.
  StatusOr<std::string> Identify();
  // FRF?: true when every axis is referenced.
  StatusOr<bool> Referenced();
  // FRF X (the hexapod references all its axes together), then waits until the controller is
  // ready (#7) and checks FRF?.
  Status Reference();
  Status SetServo(bool on);
  StatusOr<bool> ServoOn();
  // VLS: the platform's system velocity [mm/s, deg/s]; VLS?.
  Status SetVelocity(double velocity);
  StatusOr<double> Velocity();
  // SPI R S T [mm] (only while U = V = W = 0); SPI?.
  Status SetPivot(const Eigen::Vector3d& pivot_mm);
  StatusOr<Eigen::Vector3d> Pivot();
  // VMO?: true when the controller could move to the pose (its workspace and limits).
  StatusOr<bool> Reachable(const gcs::GcsPose& pose);
  // MOV: an absolute move of all six axes together.
  Status Move(const gcs::GcsPose& pose);
  // POS?: the measured pose; ONT?: every axis on target.
  StatusOr<gcs::GcsPose> Position();
  StatusOr<bool> OnTarget();
  // #5: a bit mask of the moving axes (bit 0 = X); #7: ready for a command.
  StatusOr<uint32_t> MovingAxes();
  StatusOr<bool> Ready();
  // HLT (smooth) and STP (abrupt); both leave error 10 behind, which they read and clear.
  Status Halt();
  Status Stop();
  // ERR?: the last error code (0: none); reading it clears it.
  StatusOr<int> LastError();

  // The trajectory at the servo rate (docs/hardware.md): wave table g (1..6) holds axis g's
  // absolute positions, one a servo cycle; generator g plays table g.
  // WAV in chunks of `kWaveChunk` points (X for the first, & for the rest); WMS? its capacity.
  static constexpr size_t kWaveChunk = 50;
  Status UploadWave(int axis, const std::vector<double>& points);
  StatusOr<long> WaveCapacity();
  // WSL g g, WGC g cycles, WGO g 1 for the six axes together; WGO g 0 stops them (the platform
  // holds where they were).
  Status StartWaves(int cycles);
  Status StopWaves();
  // The data recorder: tables 1..6 record axes X..W measured (option 2), tables 7..12 commanded
  // (option 1), every `rate_cycles` servo cycles from the next wave start (DRT 0 9 0).
  Status ConfigureRecorder(int rate_cycles);
  // DRL?: points recorded so far (table 1).
  StatusOr<long> RecordedPoints();
  // DRR? of `n` points from `offset` (1-based) of tables 1..12: measured and commanded poses,
  // and the sample time [s] the controller states.
  struct Recording {
    std::vector<gcs::GcsPose> measured, commanded;
    double sample_time_s = 0.0;
  };
  StatusOr<Recording> ReadRecording(long offset, long n);

  // The controller's answer to one query line ("POS?", "WMS?"): its text, for commands this
  // class does not wrap.
  StatusOr<std::string> Query(const std::string& line);
  // One set command line, then ERR?.
  Status Command(const std::string& line);
  const std::string& endpoint() const { return link_.endpoint(); }
  // The last query's round trip [s] (command sent to answer complete).
  double last_round_trip_s() const { return last_round_trip_s_; }

 private:
  PiHexapod(TcpLink link, PiHexapodOptions options) : link_(std::move(link)), options_(std::move(options)) {}
  StatusOr<std::string> Ask(const std::string& bytes, std::string_view what, double timeout_s);
  StatusOr<std::map<std::string, double>> AxisValues(const std::string& line);
  // True when the query's answer has all six axes at 1 (FRF?, SVO?, ONT?).
  StatusOr<bool> AllAxes(const std::string& query);
  Status StopWith(const std::string& line);
  TcpLink link_;
  PiHexapodOptions options_;
  double last_round_trip_s_ = 0.0;
};

}  // namespace conelab::rig
