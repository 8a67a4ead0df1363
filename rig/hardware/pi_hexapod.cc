#include "rig/hardware/pi_hexapod.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace conelab::rig {
namespace {

std::string WithoutLineEnd(std::string line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
  return line;
}

// One byte answers (#7).
std::optional<size_t> OneByte(std::string_view buffer) {
  return buffer.empty() ? std::nullopt : std::optional<size_t>(1);
}

}  // namespace

StatusOr<std::unique_ptr<PiHexapod>> PiHexapod::Connect(const PiHexapodOptions& options) {
  PiHexapodOptions o = options;
  if (o.endpoint.find(':') == std::string::npos) o.endpoint += ":" + std::to_string(gcs::kDefaultPort);
  StatusOr<TcpLink> link = TcpLink::Connect(o.endpoint, o.timeout_s);
  if (!link.ok()) return link.status();
  std::unique_ptr<PiHexapod> h(new PiHexapod(*std::move(link), o));
  // Whatever the controller had queued for an earlier client, and an error left from it.
  h->link_.DiscardPending();
  if (StatusOr<int> left = h->LastError(); !left.ok()) return left.status();
  return h;
}

StatusOr<std::string> PiHexapod::Ask(const std::string& bytes, std::string_view what, double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  CONELAB_RETURN_IF_ERROR(link_.Send(bytes));
  StatusOr<std::string> answer = link_.ReadAnswer(gcs::CompleteAnswerLength, timeout_s, what);
  last_round_trip_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return answer;
}

StatusOr<int> PiHexapod::LastError() {
  StatusOr<std::string> answer = Ask("ERR?\n", "ERR?", options_.timeout_s);
  if (!answer.ok()) return answer.status();
  StatusOr<int64_t> code = gcs::ParseInteger(*answer, "ERR? answer");
  if (!code.ok()) return code.status();
  return static_cast<int>(*code);
}

Status PiHexapod::Command(const std::string& line) {
  const std::string text = WithoutLineEnd(line);
  CONELAB_RETURN_IF_ERROR(link_.Send(text + "\n"));
  StatusOr<int> code = LastError();
  if (!code.ok()) return code.status();
  return *code == gcs::kNoError ? Status::Ok() : gcs::ControllerError(text, *code);
}

StatusOr<std::string> PiHexapod::Query(const std::string& line) {
  const std::string text = WithoutLineEnd(line);
  // A refused query gets no answer (its error goes to ERR?): the link then times out and stays
  // failed, so the driver only sends queries it formed itself.
  return Ask(text + "\n", text, options_.timeout_s);
}

StatusOr<std::map<std::string, double>> PiHexapod::AxisValues(const std::string& line) {
  StatusOr<std::string> answer = Query(line);
  if (!answer.ok()) return answer.status();
  StatusOr<std::map<std::string, std::string>> items = gcs::ItemValues(*answer);
  if (!items.ok()) return items.status();
  std::map<std::string, double> out;
  for (const auto& [item, text] : *items) {
    StatusOr<double> v = gcs::ParseNumber(text, line + " " + item);
    if (!v.ok()) return v.status();
    out[item] = *v;
  }
  return out;
}

StatusOr<std::string> PiHexapod::Identify() {
  StatusOr<std::string> answer = Query("*IDN?");
  if (!answer.ok()) return answer.status();
  return WithoutLineEnd(*answer);
}

StatusOr<bool> PiHexapod::AllAxes(const std::string& query) {
  StatusOr<std::map<std::string, double>> v = AxisValues(query);
  if (!v.ok()) return v.status();
  bool all = true;
  for (const char* axis : gcs::kAxes) {
    const auto it = v->find(axis);
    if (it == v->end()) return Status(StatusCode::kDataLoss, "hexapod controller: " + query + " did not name axis " + axis);
    all = all && it->second == 1.0;
  }
  return all;
}

StatusOr<bool> PiHexapod::Referenced() { return AllAxes("FRF?"); }

Status PiHexapod::Reference() {
  CONELAB_RETURN_IF_ERROR(Command("FRF X"));
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(options_.reference_timeout_s));
  while (true) {
    StatusOr<bool> ready = Ready();
    if (!ready.ok()) return ready.status();
    if (*ready) break;
    if (std::chrono::steady_clock::now() > deadline) {
      return Status(StatusCode::kDeadlineExceeded, "hexapod controller: the reference move did not end within " +
                                                       std::to_string(static_cast<int>(options_.reference_timeout_s)) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  StatusOr<bool> done = Referenced();
  if (!done.ok()) return done.status();
  if (!*done) return Status(StatusCode::kAborted, "hexapod controller: the reference move ended unreferenced");
  return Status::Ok();
}

Status PiHexapod::SetServo(bool on) {
  std::string line = "SVO";
  for (const char* axis : gcs::kAxes) line += std::string(" ") + axis + (on ? " 1" : " 0");
  return Command(line);
}

StatusOr<bool> PiHexapod::ServoOn() { return AllAxes("SVO?"); }

Status PiHexapod::SetVelocity(double velocity) { return Command("VLS " + gcs::Number(velocity)); }

StatusOr<double> PiHexapod::Velocity() {
  StatusOr<std::string> answer = Query("VLS?");
  if (!answer.ok()) return answer.status();
  return gcs::ParseNumber(*answer, "VLS? answer");
}

Status PiHexapod::SetPivot(const Eigen::Vector3d& pivot_mm) {
  return Command("SPI R " + gcs::Number(pivot_mm.x()) + " S " + gcs::Number(pivot_mm.y()) + " T " +
                 gcs::Number(pivot_mm.z()));
}

StatusOr<Eigen::Vector3d> PiHexapod::Pivot() {
  StatusOr<std::map<std::string, double>> v = AxisValues("SPI? R S T");
  if (!v.ok()) return v.status();
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    const auto it = v->find(gcs::kPivotAxes[static_cast<size_t>(i)]);
    if (it == v->end()) return Status(StatusCode::kDataLoss, "hexapod controller: SPI? did not name the pivot axes R S T");
    out[i] = it->second;
  }
  return out;
}

StatusOr<bool> PiHexapod::Reachable(const gcs::GcsPose& pose) {
  StatusOr<std::string> answer = Query("VMO? " + gcs::AxisArguments(pose));
  if (!answer.ok()) return answer.status();
  StatusOr<int64_t> v = gcs::ParseInteger(*answer, "VMO? answer");
  if (!v.ok()) return v.status();
  return *v == 1;
}

Status PiHexapod::Move(const gcs::GcsPose& pose) { return Command("MOV " + gcs::AxisArguments(pose)); }

StatusOr<gcs::GcsPose> PiHexapod::Position() {
  StatusOr<std::map<std::string, double>> v = AxisValues("POS?");
  if (!v.ok()) return v.status();
  gcs::GcsPose out{};
  for (size_t i = 0; i < gcs::kAxes.size(); ++i) {
    const auto it = v->find(gcs::kAxes[i]);
    if (it == v->end()) return Status(StatusCode::kDataLoss, std::string("hexapod controller: POS? did not name axis ") + gcs::kAxes[i]);
    out[i] = it->second;
  }
  return out;
}

StatusOr<bool> PiHexapod::OnTarget() { return AllAxes("ONT?"); }

StatusOr<uint32_t> PiHexapod::MovingAxes() {
  StatusOr<std::string> answer = Ask(std::string(1, gcs::kMotionStatus), "#5", options_.timeout_s);
  if (!answer.ok()) return answer.status();
  const std::string hex = WithoutLineEnd(*answer);
  char* end = nullptr;
  const unsigned long v = std::strtoul(hex.c_str(), &end, 16);
  if (hex.empty() || *end != '\0') {
    return Status(StatusCode::kDataLoss, "hexapod controller: #5 answered '" + hex + "', not a hex bit mask");
  }
  return static_cast<uint32_t>(v);
}

StatusOr<bool> PiHexapod::Ready() {
  CONELAB_RETURN_IF_ERROR(link_.Send(std::string(1, gcs::kReady)));
  StatusOr<std::string> answer = link_.ReadAnswer(OneByte, options_.timeout_s, "#7");
  if (!answer.ok()) return answer.status();
  const auto byte = static_cast<unsigned char>((*answer)[0]);
  if (byte != gcs::kReadyByte && byte != gcs::kBusyByte) {
    return Status(StatusCode::kDataLoss, "hexapod controller: #7 answered byte " + std::to_string(byte) +
                                             ", not 0xB1 (ready) or 0xB0 (busy)");
  }
  return byte == gcs::kReadyByte;
}

Status PiHexapod::StopWith(const std::string& line) {
  CONELAB_RETURN_IF_ERROR(link_.Send(line + "\n"));
  StatusOr<int> code = LastError();  // a stop sets error 10: expected, read and cleared
  if (!code.ok()) return code.status();
  if (*code != gcs::kNoError && *code != gcs::kStopped) return gcs::ControllerError(line, *code);
  return Status::Ok();
}

Status PiHexapod::UploadWave(int axis, const std::vector<double>& points) {
  if (axis < 0 || axis >= 6 || points.empty()) return InvalidArgument("UploadWave: axis 0..5 and at least one point");
  const std::string table = std::to_string(axis + 1);
  for (size_t start = 0; start < points.size(); start += kWaveChunk) {
    const size_t n = std::min(kWaveChunk, points.size() - start);
    std::string line = "WAV " + table + (start == 0 ? " X" : " &") + " PNT " + std::to_string(start + 1) + " " +
                       std::to_string(n);
    for (size_t k = 0; k < n; ++k) line += " " + gcs::Number(points[start + k]);
    CONELAB_RETURN_IF_ERROR(Command(line));
  }
  return Status::Ok();
}

StatusOr<long> PiHexapod::WaveCapacity() {
  StatusOr<std::map<std::string, double>> v = AxisValues("WMS?");
  if (!v.ok()) return v.status();
  long least = -1;
  for (int t = 1; t <= 6; ++t) {
    const auto it = v->find(std::to_string(t));
    if (it == v->end()) return Status(StatusCode::kDataLoss, "hexapod controller: WMS? did not name table " + std::to_string(t));
    least = least < 0 ? static_cast<long>(it->second) : std::min(least, static_cast<long>(it->second));
  }
  return least;
}

Status PiHexapod::StartWaves(int cycles) {
  std::string wsl = "WSL", wgc = "WGC", wgo = "WGO";
  for (int g = 1; g <= 6; ++g) {
    const std::string id = " " + std::to_string(g);
    wsl += id + id;
    wgc += id + " " + std::to_string(cycles);
    wgo += id + " 1";
  }
  CONELAB_RETURN_IF_ERROR(Command(wsl));
  CONELAB_RETURN_IF_ERROR(Command(wgc));
  return Command(wgo);
}

Status PiHexapod::StopWaves() {
  std::string wgo = "WGO";
  for (int g = 1; g <= 6; ++g) wgo += " " + std::to_string(g) + " 0";
  return Command(wgo);
}

Status PiHexapod::ConfigureRecorder(int rate_cycles) {
  for (int axis = 0; axis < 6; ++axis) {
    CONELAB_RETURN_IF_ERROR(Command("DRC " + std::to_string(axis + 1) + " " + gcs::kAxes[static_cast<size_t>(axis)] + " 2"));
    CONELAB_RETURN_IF_ERROR(Command("DRC " + std::to_string(axis + 7) + " " + gcs::kAxes[static_cast<size_t>(axis)] + " 1"));
  }
  CONELAB_RETURN_IF_ERROR(Command("RTR " + std::to_string(rate_cycles)));
  return Command("DRT 0 9 0");
}

StatusOr<long> PiHexapod::RecordedPoints() {
  StatusOr<std::map<std::string, double>> v = AxisValues("DRL? 1");
  if (!v.ok()) return v.status();
  const auto it = v->find("1");
  if (it == v->end()) return Status(StatusCode::kDataLoss, "hexapod controller: DRL? 1 did not name table 1");
  return static_cast<long>(it->second);
}

StatusOr<PiHexapod::Recording> PiHexapod::ReadRecording(long offset, long n) {
  // A DRR? the controller refuses gets no answer (the link would time out): ask what it holds.
  StatusOr<long> held = RecordedPoints();
  if (!held.ok()) return held.status();
  if (offset < 1 || n < 1 || offset - 1 + n > *held) {
    return OutOfRange("hexapod controller: the data recorder holds " + std::to_string(*held) + " points, asked for " +
                      std::to_string(n) + " from point " + std::to_string(offset));
  }
  const std::string line = "DRR? " + std::to_string(offset) + " " + std::to_string(n) + " 1 2 3 4 5 6 7 8 9 10 11 12";
  StatusOr<std::string> answer = Query(line);
  if (!answer.ok()) return answer.status();
  StatusOr<gcs::GcsArray> array = gcs::ParseGcsArray(*answer);
  if (!array.ok()) return array.status();
  if (static_cast<long>(array->rows.size()) != n || array->rows[0].size() != 12) {
    return Status(StatusCode::kDataLoss, "hexapod controller: " + line + " answered " + std::to_string(array->rows.size()) +
                                             " rows of " + std::to_string(array->rows.empty() ? 0 : array->rows[0].size()) +
                                             " values, not " + std::to_string(n) + " of 12");
  }
  Recording out;
  const auto t = array->header.find("SAMPLE_TIME");
  if (t == array->header.end()) return Status(StatusCode::kDataLoss, "hexapod controller: DRR? header without SAMPLE_TIME");
  StatusOr<double> sample = gcs::ParseNumber(t->second, "DRR? SAMPLE_TIME");
  if (!sample.ok()) return sample.status();
  out.sample_time_s = *sample;
  for (const std::vector<double>& row : array->rows) {
    gcs::GcsPose measured{}, commanded{};
    for (size_t i = 0; i < 6; ++i) {
      measured[i] = row[i];
      commanded[i] = row[i + 6];
    }
    out.measured.push_back(measured);
    out.commanded.push_back(commanded);
  }
  return out;
}

Status PiHexapod::Halt() { return StopWith("HLT"); }
Status PiHexapod::Stop() { return StopWith("STP"); }

}  // namespace conelab::rig
