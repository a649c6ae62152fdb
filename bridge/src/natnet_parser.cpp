#include "teleop/bridge/natnet_parser.hpp"

#include <bit>
#include <cstring>

#include "natnet_reader.hpp"

namespace teleop::bridge::natnet {

static_assert(std::endian::native == std::endian::little, "NatNet is little-endian; add byte swaps");

const char* to_string(ParseError e) noexcept {
  switch (e) {
    case ParseError::kOk:
      return "ok";
    case ParseError::kTruncated:
      return "truncated";
    case ParseError::kBadHeader:
      return "bad header";
    case ParseError::kWrongMessage:
      return "wrong message";
    case ParseError::kBadCount:
      return "bad count";
    case ParseError::kSectionSizeMismatch:
      return "section size mismatch";
    case ParseError::kUnsupportedVersion:
      return "unsupported version";
    case ParseError::kUnterminatedString:
      return "unterminated string";
    case ParseError::kUnknownDataset:
      return "unknown dataset type";
  }
  return "?";
}

namespace {

// 4.1+: reads the section's byte size after its count; the section must fit.
bool section_size(Reader& r, bool sized, std::int32_t& bytes) noexcept {
  bytes = -1;
  if (!sized) return true;
  if (!r.get(bytes)) return false;
  if (bytes < 0 || static_cast<std::size_t>(bytes) > r.left()) return r.fail(ParseError::kSectionSizeMismatch);
  return true;
}

bool section_end(Reader& r, std::size_t start, std::int32_t bytes) noexcept {
  if (bytes < 0) return true;
  if (r.offset() - start != static_cast<std::size_t>(bytes)) return r.fail(ParseError::kSectionSizeMismatch);
  return true;
}

bool read_rigid_body(Reader& r, RigidBody& rb) noexcept {
  std::int16_t params = 0;
  if (!(r.get(rb.id) && r.get(rb.position) && r.get(rb.orientation) && r.get(rb.mean_error) && r.get(params)))
    return false;
  rb.tracked = (params & 0x01) != 0;
  return true;
}

bool read_labeled_marker(Reader& r, LabeledMarker& m) noexcept {
  if (!(r.get(m.id) && r.get(m.position) && r.get(m.size) && r.get(m.params) && r.get(m.residual))) return false;
  m.occluded = (m.params & 0x01) != 0;
  return true;
}

// Sections we do not use are walked (3.x) or skipped by their declared size (4.1+).
bool skip_marker_sets(Reader& r, bool sized) noexcept {
  std::int32_t n = 0, bytes = 0;
  if (!r.count(n, 5)) return false;  // name "\0" + int32 count at least
  if (!section_size(r, sized, bytes)) return false;
  if (sized) return r.skip(static_cast<std::size_t>(bytes));
  for (std::int32_t i = 0; i < n; ++i) {
    std::int32_t markers = 0;
    if (!(r.skip_string() && r.count(markers, 12) && r.skip(12u * static_cast<std::size_t>(markers)))) return false;
  }
  return true;
}

bool skip_unlabeled(Reader& r, bool sized) noexcept {
  std::int32_t n = 0, bytes = 0;
  if (!r.count(n, 12)) return false;
  if (!section_size(r, sized, bytes)) return false;
  if (sized) return r.skip(static_cast<std::size_t>(bytes));
  return r.skip(12u * static_cast<std::size_t>(n));
}

bool skip_skeletons(Reader& r, bool sized) noexcept {
  std::int32_t n = 0, bytes = 0;
  if (!r.count(n, 8)) return false;
  if (!section_size(r, sized, bytes)) return false;
  if (sized) return r.skip(static_cast<std::size_t>(bytes));
  for (std::int32_t i = 0; i < n; ++i) {
    std::int32_t id = 0, bodies = 0;
    if (!(r.get(id) && r.count(bodies, kRigidBodyBytes) && r.skip(kRigidBodyBytes * static_cast<std::size_t>(bodies))))
      return false;
  }
  return true;
}

bool skip_sized_only(Reader& r) noexcept {  // assets: 4.1+ only, always sized
  std::int32_t n = 0, bytes = 0;
  if (!r.count(n, 0)) return false;
  if (!section_size(r, true, bytes)) return false;
  return r.skip(static_cast<std::size_t>(bytes));
}

bool skip_channels(Reader& r, bool sized) noexcept {  // force plates and devices
  std::int32_t n = 0, bytes = 0;
  if (!r.count(n, 8)) return false;
  if (!section_size(r, sized, bytes)) return false;
  if (sized) return r.skip(static_cast<std::size_t>(bytes));
  for (std::int32_t i = 0; i < n; ++i) {
    std::int32_t id = 0, channels = 0;
    if (!(r.get(id) && r.count(channels, 4))) return false;
    for (std::int32_t c = 0; c < channels; ++c) {
      std::int32_t frames = 0;
      if (!(r.count(frames, 4) && r.skip(4u * static_cast<std::size_t>(frames)))) return false;
    }
  }
  return true;
}

}  // namespace

ParseError parse_packet(std::span<const std::uint8_t> datagram, PacketView& out) noexcept {
  if (datagram.size() < kHeaderBytes) return ParseError::kTruncated;
  std::uint16_t id = 0, bytes = 0;
  std::memcpy(&id, datagram.data(), 2);
  std::memcpy(&bytes, datagram.data() + 2, 2);
  if (bytes > datagram.size() - kHeaderBytes) return ParseError::kBadHeader;
  out.message_id = id;
  out.payload = datagram.subspan(kHeaderBytes, bytes);
  return ParseError::kOk;
}

ParseError parse_server_info(std::span<const std::uint8_t> payload, ServerInfo& out) noexcept {
  out = ServerInfo{};
  Reader r(payload);
  std::array<std::uint8_t, 4> nn{};
  if (!(r.get(out.app_name) && r.get(out.app_version) && r.get(nn))) return r.error();
  out.app_name.back() = '\0';
  out.natnet = Version{nn[0], nn[1], nn[2], nn[3]};
  if (r.left() == 0) return ParseError::kOk;  // pre-3.0 sender: no clock tail
  std::uint8_t multicast = 0;
  if (!(r.get(out.clock_frequency_hz) && r.get(out.data_port) && r.get(multicast) && r.get(out.multicast_group)))
    return r.error();
  out.multicast = multicast != 0;
  return ParseError::kOk;
}

ParseError parse_frame(std::span<const std::uint8_t> payload, Version v, FrameOfData& out) noexcept {
  if (!is_supported(v)) return ParseError::kUnsupportedVersion;
  const bool sized = v.has_section_sizes();
  Reader r(payload);
  out.rigid_body_count = out.rigid_bodies_dropped = 0;
  out.labeled_marker_count = out.labeled_markers_dropped = 0;

  if (!r.get(out.frame_number)) return r.error();
  if (!skip_marker_sets(r, sized) || !skip_unlabeled(r, sized)) return r.error();

  {
    std::int32_t n = 0, bytes = 0;
    if (!(r.count(n, kRigidBodyBytes) && section_size(r, sized, bytes))) return r.error();
    const std::size_t start = r.offset();
    for (std::int32_t i = 0; i < n; ++i) {
      RigidBody rb;
      if (!read_rigid_body(r, rb)) return r.error();
      if (out.rigid_body_count < kMaxRigidBodies)
        out.rigid_bodies[out.rigid_body_count++] = rb;
      else
        ++out.rigid_bodies_dropped;
    }
    if (!section_end(r, start, bytes)) return r.error();
  }

  if (!skip_skeletons(r, sized)) return r.error();
  if (sized && !skip_sized_only(r)) return r.error();

  {
    std::int32_t n = 0, bytes = 0;
    if (!(r.count(n, kLabeledMarkerBytes) && section_size(r, sized, bytes))) return r.error();
    const std::size_t start = r.offset();
    for (std::int32_t i = 0; i < n; ++i) {
      LabeledMarker m;
      if (!read_labeled_marker(r, m)) return r.error();
      if (out.labeled_marker_count < kMaxLabeledMarkers)
        out.labeled_markers[out.labeled_marker_count++] = m;
      else
        ++out.labeled_markers_dropped;
    }
    if (!section_end(r, start, bytes)) return r.error();
  }

  if (!skip_channels(r, sized) || !skip_channels(r, sized)) return r.error();

  std::int32_t end_of_data = 0;
  if (!(r.get(out.timecode) && r.get(out.timecode_subframe) && r.get(out.timestamp_s) &&
        r.get(out.camera_mid_exposure_ticks) && r.get(out.camera_data_received_ticks) && r.get(out.transmit_ticks)))
    return r.error();
  if (sized && !(r.get(out.precision_timestamp_s) && r.get(out.precision_timestamp_fraction))) return r.error();
  if (!(r.get(out.params) && r.get(end_of_data))) return r.error();
  return ParseError::kOk;
}

ParseError parse_response(std::span<const std::uint8_t> payload, Response& out) noexcept {
  out = Response{};
  Reader r(payload);
  if (payload.size() == 4) {
    out.has_code = true;
    (void)r.get(out.code);
    return ParseError::kOk;
  }
  return r.string(out.text) ? ParseError::kOk : r.error();
}

}  // namespace teleop::bridge::natnet
