// NAT_MODELDEF (Motive's "data descriptions"): the names behind the ids in FRAMEOFDATA, so a
// rig can be configured by rigid-body name. Requested once at start-up, so parsing allocates
// (names, lists) and is never on the per-frame path. Bounds-checked like the frame parser:
// truncated or garbage input is an error code, never a read past the end.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/bridge/natnet_types.hpp"

namespace teleop::bridge::natnet {

enum DatasetType : std::int32_t {
  kMarkerSetDataset = 0,
  kRigidBodyDataset = 1,
  kSkeletonDataset = 2,
  kForcePlateDataset = 3,
  kDeviceDataset = 4,
  kCameraDataset = 5,
  kAssetDataset = 6,  // 4.1+ only
};

struct MarkerSetDescription {
  std::string name;
  std::vector<std::string> marker_names;
};

struct RigidBodyMarkerDescription {
  std::array<float, 3> offset{};  // m, in the rigid body's frame
  std::int32_t active_label{0};
  std::string name;  // 4.0+; empty before
};

struct RigidBodyDescription {
  std::string name;
  std::int32_t id{0};  // the id FRAMEOFDATA streams
  std::int32_t parent_id{-1};
  std::array<float, 3> offset{};                    // pivot offset from the parent, m
  std::vector<RigidBodyMarkerDescription> markers;  // 3.0+
};

struct ModelDefinitions {
  std::vector<MarkerSetDescription> marker_sets;
  std::vector<RigidBodyDescription> rigid_bodies;  // top level (not skeleton bones)
  std::uint32_t other_datasets{0};  // skeletons, force plates, devices, cameras, assets: walked, not kept

  [[nodiscard]] const RigidBodyDescription* find_rigid_body(std::string_view name) const noexcept;
};

[[nodiscard]] ParseError parse_model_definitions(std::span<const std::uint8_t> payload, Version version,
                                                 ModelDefinitions& out);

}  // namespace teleop::bridge::natnet
