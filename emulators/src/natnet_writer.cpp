#include "teleop/emulators/natnet_writer.hpp"

#include <cstring>

namespace teleop::emulators {

namespace bn = teleop::bridge::natnet;

namespace {

struct Out {
  std::vector<std::uint8_t> b;
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  std::size_t here() const { return b.size(); }
  void patch_i32(std::size_t at, std::int32_t v) { std::memcpy(b.data() + at, &v, 4); }
  void str(const std::string& s) { b.insert(b.end(), s.c_str(), s.c_str() + s.size() + 1); }
  // Header with a placeholder payload size; finish() patches it.
  explicit Out(std::uint16_t id) : b(bn::kHeaderBytes, 0) { std::memcpy(b.data(), &id, 2); }
  std::vector<std::uint8_t> finish() {
    const auto payload = static_cast<std::uint16_t>(b.size() - bn::kHeaderBytes);
    std::memcpy(b.data() + 2, &payload, 2);
    return std::move(b);
  }
};

// Count (or MODELDEF dataset type), then (4.1) a placeholder for the byte size that close() fills in.
struct Section {
  Out& o;
  bool sized;
  std::size_t size_at{0};
  Section(Out& out, bool s, std::int32_t count) : o(out), sized(s) {
    o.put(count);
    if (sized) {
      size_at = o.here();
      o.put(std::int32_t{0});
    }
  }
  void close() {
    if (sized) o.patch_i32(size_at, static_cast<std::int32_t>(o.here() - size_at - 4));
  }
};

}  // namespace

std::vector<std::uint8_t> write_frame_packet(const bn::FrameOfData& f, bn::Version v) {
  const bool sized = v.has_section_sizes();
  Out o(bn::kFrameOfData);
  o.put(f.frame_number);
  Section(o, sized, 0).close();  // marker sets
  Section(o, sized, 0).close();  // legacy unlabeled markers
  {
    Section s(o, sized, f.rigid_body_count);
    for (std::uint16_t i = 0; i < f.rigid_body_count; ++i) {
      const auto& rb = f.rigid_bodies[i];
      o.put(rb.id);
      o.put(rb.position);
      o.put(rb.orientation);
      o.put(rb.mean_error);
      o.put(static_cast<std::int16_t>(rb.tracked ? 1 : 0));
    }
    s.close();
  }
  Section(o, sized, 0).close();            // skeletons
  if (sized) Section(o, true, 0).close();  // assets
  {
    Section s(o, sized, f.labeled_marker_count);
    for (std::uint16_t i = 0; i < f.labeled_marker_count; ++i) {
      const auto& m = f.labeled_markers[i];
      o.put(m.id);
      o.put(m.position);
      o.put(m.size);
      o.put(static_cast<std::uint16_t>(m.params | (m.occluded ? 1 : 0)));
      o.put(m.residual);
    }
    s.close();
  }
  Section(o, sized, 0).close();  // force plates
  Section(o, sized, 0).close();  // devices
  o.put(f.timecode);
  o.put(f.timecode_subframe);
  o.put(f.timestamp_s);
  o.put(f.camera_mid_exposure_ticks);
  o.put(f.camera_data_received_ticks);
  o.put(f.transmit_ticks);
  if (sized) {
    o.put(f.precision_timestamp_s);
    o.put(f.precision_timestamp_fraction);
  }
  o.put(f.params);
  o.put(std::int32_t{0});  // end of data
  return o.finish();
}

std::vector<std::uint8_t> write_server_info_packet(const std::string& app_name, bn::Version v, std::uint64_t clock_hz,
                                                   std::uint16_t data_port, bool multicast,
                                                   const std::uint8_t group[4]) {
  Out o(bn::kServerInfo);
  char name[256] = {};
  std::strncpy(name, app_name.c_str(), sizeof(name) - 1);
  o.b.insert(o.b.end(), name, name + 256);
  const std::uint8_t app_version[4] = {3, 1, 0, 0};
  o.b.insert(o.b.end(), app_version, app_version + 4);
  const std::uint8_t nn[4] = {v.major, v.minor, v.build, v.revision};
  o.b.insert(o.b.end(), nn, nn + 4);
  o.put(clock_hz);
  o.put(data_port);
  o.put(static_cast<std::uint8_t>(multicast ? 1 : 0));
  o.b.insert(o.b.end(), group, group + 4);
  return o.finish();
}

std::vector<std::uint8_t> write_model_def_packet(const bn::ModelDefinitions& defs, bn::Version v) {
  const bool sized = v.has_dataset_sizes();
  Out o(bn::kModelDef);
  o.put(static_cast<std::int32_t>(defs.marker_sets.size() + defs.rigid_bodies.size()));
  for (const auto& ms : defs.marker_sets) {
    Section s(o, sized, bn::kMarkerSetDataset);
    o.str(ms.name);
    o.put(static_cast<std::int32_t>(ms.marker_names.size()));
    for (const auto& n : ms.marker_names) o.str(n);
    s.close();
  }
  for (const auto& rb : defs.rigid_bodies) {
    Section s(o, sized, bn::kRigidBodyDataset);
    o.str(rb.name);
    o.put(rb.id);
    o.put(rb.parent_id);
    o.put(rb.offset);
    o.put(static_cast<std::int32_t>(rb.markers.size()));
    for (const auto& m : rb.markers) o.put(m.offset);
    for (const auto& m : rb.markers) o.put(m.active_label);
    if (v.has_rigid_body_marker_names())
      for (const auto& m : rb.markers) o.str(m.name);
    s.close();
  }
  return o.finish();
}

std::vector<std::uint8_t> write_response_packet(std::int32_t code) {
  Out o(bn::kResponse);
  o.put(code);
  return o.finish();
}

std::vector<std::uint8_t> write_response_packet(const std::string& text) {
  Out o(bn::kResponse);
  o.str(text);
  return o.finish();
}

std::vector<std::uint8_t> write_empty_packet(std::uint16_t id) { return Out(id).finish(); }

}  // namespace teleop::emulators
