#include "teleop/emulators/rig_geometry.hpp"

#include <cmath>

namespace teleop::emulators {

namespace bn = teleop::bridge::natnet;

namespace {

double sinc(double x) noexcept { return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x; }
double one_minus_cos_over(double x) noexcept {  // (1 - cos x) / x
  return std::abs(x) < 1e-4 ? x / 2.0 - x * x * x / 24.0 : (1.0 - std::cos(x)) / x;
}

void add_marker(bn::FrameOfData& f, std::int32_t id, const Eigen::Vector3d& p) {
  if (f.labeled_marker_count >= bn::kMaxLabeledMarkers) return;
  bn::LabeledMarker& m = f.labeled_markers[f.labeled_marker_count++];
  m = {};
  m.id = id;
  m.position = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  m.size = 0.012f;
}

void add_body(bn::FrameOfData& f, std::int32_t id, const Eigen::Isometry3d& t) {
  if (f.rigid_body_count >= bn::kMaxRigidBodies) return;
  bn::RigidBody& rb = f.rigid_bodies[f.rigid_body_count++];
  const Eigen::Quaterniond q(t.rotation());
  rb = {};
  rb.id = id;
  rb.position = {static_cast<float>(t.translation().x()), static_cast<float>(t.translation().y()),
                 static_cast<float>(t.translation().z())};
  rb.orientation = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                    static_cast<float>(q.w())};
  rb.tracked = true;
}

}  // namespace

std::string rigid_body_name(int cluster) { return cluster == 0 ? "base" : "segment_" + std::to_string(cluster); }

bn::ModelDefinitions rig_model_definitions(const RigGeometry& g, int clusters) {
  bn::ModelDefinitions d;
  auto& set = d.marker_sets.emplace_back();
  set.name = "rig";
  for (int k = 0; k < clusters; ++k) {
    const std::string body = rigid_body_name(k);
    set.marker_names.push_back(body + "_backbone");
    set.marker_names.push_back(body + "_lateral");
    auto& rb = d.rigid_bodies.emplace_back();
    rb.name = body;
    rb.id = rigid_body_id(k);
    rb.markers.push_back({{0, 0, 0}, 0, "backbone"});  // active label 0: passive markers
    rb.markers.push_back({{0, static_cast<float>(g.lateral_offset_m), 0}, 0, "lateral"});
  }
  return d;
}

std::int32_t backbone_marker_id(const RigGeometry& g, int cluster) noexcept {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(g.model_id) << 16) |
                                   static_cast<std::uint32_t>(2 * cluster + 1));
}
std::int32_t lateral_marker_id(const RigGeometry& g, int cluster) noexcept {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(g.model_id) << 16) |
                                   static_cast<std::uint32_t>(2 * cluster + 2));
}

Eigen::Isometry3d pcc_segment(double theta, double phi, double length) noexcept {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  const double a = length * one_minus_cos_over(theta);
  t.translation() = Eigen::Vector3d(std::cos(phi) * a, std::sin(phi) * a, length * sinc(theta));
  return t;
}

void planar_frame(const RigGeometry& g, std::span<const double> q, bn::FrameOfData& out) {
  out.labeled_marker_count = 0;
  out.rigid_body_count = 0;
  Eigen::Vector2d p(0, 0);
  double alpha = 0;  // tangent angle from +x
  const Eigen::Isometry3d base = Eigen::Translation3d(g.base_position) * g.base_orientation;
  for (std::size_t k = 0; k <= q.size(); ++k) {
    const Eigen::Vector2d left(-std::sin(alpha), std::cos(alpha));
    const Eigen::Vector2d lat = p + g.lateral_offset_m * left;
    add_marker(out, backbone_marker_id(g, static_cast<int>(k)), base * Eigen::Vector3d(p.x(), p.y(), 0));
    add_marker(out, lateral_marker_id(g, static_cast<int>(k)), base * Eigen::Vector3d(lat.x(), lat.y(), 0));
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
    t.linear() = Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    add_body(out, rigid_body_id(static_cast<int>(k)), base * t);
    if (k == q.size()) break;
    // PCC arc: the chord has length L sinc(q/2) and points along alpha + q/2.
    const double qi = q[k];
    const double chord = g.segment_length_m * sinc(qi / 2.0);
    p += chord * Eigen::Vector2d(std::cos(alpha + qi / 2.0), std::sin(alpha + qi / 2.0));
    alpha += qi;
  }
}

void spatial_frame(const RigGeometry& g, std::span<const double> q, bn::FrameOfData& out) {
  out.labeled_marker_count = 0;
  out.rigid_body_count = 0;
  Eigen::Isometry3d t = Eigen::Translation3d(g.base_position) * g.base_orientation;
  const std::size_t n = q.size() / 2;
  for (std::size_t k = 0; k <= n; ++k) {
    add_body(out, rigid_body_id(static_cast<int>(k)), t);
    add_marker(out, backbone_marker_id(g, static_cast<int>(k)), t.translation());
    add_marker(out, lateral_marker_id(g, static_cast<int>(k)), t * Eigen::Vector3d(0, g.lateral_offset_m, 0));
    if (k == n) break;
    t = t * pcc_segment(q[2 * k], q[2 * k + 1], g.segment_length_m);
  }
}

}  // namespace teleop::emulators
