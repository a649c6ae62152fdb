// Where the motion-capture markers and rigid bodies of the emulated rig are, given the
// configuration: planar PCC (curvature per segment, markers in the table plane) and spatial
// PCC ((theta, phi) per segment, R = Rz(phi) Ry(theta) Rz(-phi), 4.2.1). One marker cluster
// per segment end, index 0 = base: a backbone marker and a lateral marker offset to the left.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <Eigen/Geometry>

#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_types.hpp"

namespace teleop::emulators {

struct RigGeometry {
  double segment_length_m{0.125};  // 2.6.1.1
  double lateral_offset_m{0.03};
  std::uint16_t model_id{1};
  Eigen::Vector3d base_position{0, 0, 0};
  Eigen::Quaterniond base_orientation{Eigen::Quaterniond::Identity()};
};

// NatNet ids used by the emulator (and the defaults of the estimator config).
[[nodiscard]] std::int32_t backbone_marker_id(const RigGeometry& g, int cluster) noexcept;
[[nodiscard]] std::int32_t lateral_marker_id(const RigGeometry& g, int cluster) noexcept;
[[nodiscard]] inline std::int32_t rigid_body_id(int cluster) noexcept { return cluster + 1; }

// What the emulator answers NAT_REQUEST_MODELDEF with for `clusters` segment ends: one marker
// set "rig" naming the markers in id order, and rigid bodies "base", "segment_1", ... with the
// ids of rigid_body_id() and their two markers (backbone at the origin, lateral at +y).
[[nodiscard]] bridge::natnet::ModelDefinitions rig_model_definitions(const RigGeometry& g, int clusters);
[[nodiscard]] std::string rigid_body_name(int cluster);

// Planar: the base tangent is +x, bending about +z; q > 0 bends toward the lateral markers.
void planar_frame(const RigGeometry& g, std::span<const double> q, bridge::natnet::FrameOfData& out);

// Spatial: q = [theta_1, phi_1, ...]; the backbone frame's z is the tangent.
void spatial_frame(const RigGeometry& g, std::span<const double> q, bridge::natnet::FrameOfData& out);

// Segment transform of a constant-curvature segment of length L (4.2.1), series near theta = 0.
[[nodiscard]] Eigen::Isometry3d pcc_segment(double theta, double phi, double length) noexcept;

}  // namespace teleop::emulators
