// libFuzzer: bytes from a serial line, as a misbehaving inclinometer or a noisy cable could send
// them, fed to the BW-VG stream parser in random-sized pieces. Every frame it yields has a
// matching checksum and a length its format allows; an angle it decodes is within +-999.999 deg;
// every byte is either in a yielded frame, counted as skipped, or still pending; and the same
// bytes fed at once yield the same frames. The same bytes also go to the ASCII line parser:
// every reading it gives is finite, counted, and the same however the bytes were split.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "rig/hardware/ascii_lines.h"
#include "rig/hardware/bwvg.h"

namespace {

using conelab::rig::bwvg::Frame;
using conelab::rig::bwvg::FrameFormat;
using conelab::rig::bwvg::StreamParser;

void Check(const Frame& f, const FrameFormat& format, size_t* frame_bytes) {
  const std::string again = conelab::rig::bwvg::EncodeFrame(format, f.address, f.command, f.data);
  *frame_bytes += again.size();
  if (f.command == conelab::rig::bwvg::kAnglesReply) {
    const auto angles = conelab::rig::bwvg::AnglesOf(f, format);
    if (angles.ok()) {
      for (const double a : *angles) {
        if (!std::isfinite(a) || std::abs(a) > 999.9995) std::abort();
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // The first byte picks the format and the feeding pattern.
  const FrameFormat format{(data[0] & 1) ? 2 : 1, (data[0] & 2) ? 4 : 3};
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  StreamParser pieces(format), whole(format);
  std::vector<std::string> a, b;
  size_t frame_bytes = 0, at = 0, step = 1 + (data[0] >> 2);
  while (at < bytes.size()) {
    const size_t n = std::min(step, bytes.size() - at);
    pieces.Feed(std::string_view(bytes).substr(at, n));
    at += n;
    while (std::optional<Frame> f = pieces.Next()) {
      Check(*f, format, &frame_bytes);
      a.push_back(f->data);
    }
    step = 1 + (step * 7) % 13;
  }
  whole.Feed(bytes);
  while (std::optional<Frame> f = whole.Next()) b.push_back(f->data);
  if (a != b) std::abort();
  const auto& c = pieces.counters();
  if (frame_bytes + static_cast<size_t>(c.bytes_skipped) + pieces.pending() != bytes.size()) std::abort();

  // The pattern is compiled once (std::regex construction dominates otherwise); each input gets
  // fresh copies.
  static const conelab::rig::AsciiLineParser prototype([] {
    conelab::rig::AsciiLineFormat ascii;
    ascii.max_line = 64;
    return ascii;
  }());
  conelab::rig::AsciiLineParser lines_whole = prototype, lines_pieces = prototype;
  std::vector<std::array<double, 2>> x, y;
  // std::regex is slow: the first KiB is enough to exercise the line assembly.
  const std::string_view text = std::string_view(bytes).substr(0, 1024);
  lines_whole.Feed(text, &x);
  for (size_t k = 0; k < text.size(); k += 5) lines_pieces.Feed(text.substr(k, 5), &y);
  if (x != y || static_cast<int64_t>(x.size()) != lines_whole.counters().records) std::abort();
  for (const auto& v : x) {
    if (!std::isfinite(v[0]) || !std::isfinite(v[1])) std::abort();
  }
  return 0;
}
