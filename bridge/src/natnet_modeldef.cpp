#include "teleop/bridge/natnet_modeldef.hpp"

#include "natnet_reader.hpp"

namespace teleop::bridge::natnet {

namespace {

// Smallest encodings, so a count is checked against the bytes left before anything is reserved.
constexpr std::size_t kMinRigidBodyBytes = 1 + 4 + 4 + 12 + 4;    // "", id, parent, offset, marker count
constexpr std::size_t kForcePlateFixedFloats = 2 + 3 + 144 + 12;  // size, origin, 12x12 calibration, 4 corners

bool read_names(Reader& r, std::vector<std::string>* out) noexcept {
  std::int32_t n = 0;
  if (!r.count(n, 1)) return false;
  for (std::int32_t i = 0; i < n; ++i) {
    std::string_view s;
    if (!r.string(s)) return false;
    if (out) out->emplace_back(s);
  }
  return true;
}

bool read_marker_set(Reader& r, MarkerSetDescription& m) {
  std::string_view name;
  if (!r.string(name)) return false;
  m.name = name;
  return read_names(r, &m.marker_names);
}

// Type 1 (and skeleton bones): name, id, parent, offset, then (3.0+) the markers as three
// arrays: offsets, active labels and (4.0+) names (NatNet SDK unpack_rigid_body_description).
bool read_rigid_body(Reader& r, Version v, RigidBodyDescription& rb) {
  std::string_view name;
  std::int32_t n = 0;
  if (!(r.string(name) && r.get(rb.id) && r.get(rb.parent_id) && r.get(rb.offset) && r.count(n, 16))) return false;
  rb.name = name;
  rb.markers.resize(static_cast<std::size_t>(n));
  for (auto& m : rb.markers)
    if (!r.get(m.offset)) return false;
  for (auto& m : rb.markers)
    if (!r.get(m.active_label)) return false;
  if (!v.has_rigid_body_marker_names()) return true;
  for (auto& m : rb.markers) {
    std::string_view s;
    if (!r.string(s)) return false;
    m.name = s;
  }
  return true;
}

bool walk_skeleton(Reader& r, Version v) {
  std::int32_t id = 0, bones = 0;
  if (!(r.skip_string() && r.get(id) && r.count(bones, kMinRigidBodyBytes))) return false;
  for (std::int32_t i = 0; i < bones; ++i) {
    RigidBodyDescription bone;
    if (!read_rigid_body(r, v, bone)) return false;
  }
  return true;
}

bool walk_force_plate(Reader& r) {
  std::int32_t id = 0, plate_type = 0, channel_type = 0;
  return r.get(id) && r.skip_string() && r.skip(4 * kForcePlateFixedFloats) && r.get(plate_type) &&
         r.get(channel_type) && read_names(r, nullptr);
}

bool walk_device(Reader& r) {
  std::int32_t id = 0, device_type = 0, channel_type = 0;
  return r.get(id) && r.skip_string() && r.skip_string() && r.get(device_type) && r.get(channel_type) &&
         read_names(r, nullptr);
}

bool walk_camera(Reader& r) { return r.skip_string() && r.skip(12 + 16); }  // name, position, orientation

// One dataset body; before 4.1 nothing says how long an unknown one is, so it is an error.
bool read_dataset(Reader& r, std::int32_t type, Version v, ModelDefinitions& out) {
  switch (type) {
    case kMarkerSetDataset:
      return read_marker_set(r, out.marker_sets.emplace_back());
    case kRigidBodyDataset:
      return read_rigid_body(r, v, out.rigid_bodies.emplace_back());
    case kSkeletonDataset:
      ++out.other_datasets;
      return walk_skeleton(r, v);
    case kForcePlateDataset:
      ++out.other_datasets;
      return walk_force_plate(r);
    case kDeviceDataset:
      ++out.other_datasets;
      return walk_device(r);
    case kCameraDataset:
      ++out.other_datasets;
      return walk_camera(r);
    default:
      return r.fail(ParseError::kUnknownDataset);
  }
}

}  // namespace

const RigidBodyDescription* ModelDefinitions::find_rigid_body(std::string_view name) const noexcept {
  for (const auto& rb : rigid_bodies)
    if (rb.name == name) return &rb;
  return nullptr;
}

ParseError parse_model_definitions(std::span<const std::uint8_t> payload, Version v, ModelDefinitions& out) {
  out = ModelDefinitions{};
  if (!is_supported(v)) return ParseError::kUnsupportedVersion;
  Reader r(payload);
  std::int32_t n = 0;
  if (!r.count(n, v.has_dataset_sizes() ? 8 : 4)) return r.error();
  for (std::int32_t i = 0; i < n; ++i) {
    std::int32_t type = 0, bytes = -1;
    if (!r.get(type)) return r.error();
    if (v.has_dataset_sizes()) {
      // 4.1: the body's byte size follows its type; unknown types (assets, newer) are skipped by it.
      if (!r.get(bytes)) return r.error();
      if (bytes < 0 || static_cast<std::size_t>(bytes) > r.left()) return ParseError::kSectionSizeMismatch;
      if (type < kMarkerSetDataset || type > kCameraDataset) {
        ++out.other_datasets;
        if (!r.skip(static_cast<std::size_t>(bytes))) return r.error();
        continue;
      }
    }
    const std::size_t start = r.offset();
    if (!read_dataset(r, type, v, out)) return r.error();
    if (bytes >= 0 && r.offset() - start != static_cast<std::size_t>(bytes)) return ParseError::kSectionSizeMismatch;
  }
  return ParseError::kOk;
}

}  // namespace teleop::bridge::natnet
