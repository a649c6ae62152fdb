// Delayed assembly of V_1 (4.11) and V_2 (4.17). The cross term lambda ebar^T k_p ebar,
// ebar = X_s(t) - X_r(t), needs both sides at the same instant, so each node keeps its
// own recent records and combines them with the peer's record for the same instant when
// that arrives (one delay later). Local records are interpolated linearly to the peer's
// stamp (already mapped to the local clock with the clock offset). Fixed-capacity ring;
// push/assemble never allocate.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "teleop/model/types.hpp"
#include "teleop/monitor/rtsbt_params.hpp"
#include "teleop/monitor/storage_terms.hpp"

namespace teleop::monitor {

struct SideRecord {
  double t = 0.0;  // seconds on the assembling node's clock
  model::VecX x;   // X_i(t)
  LocalTerms terms;
};

struct AssembledStorage {
  double t = 0.0;
  double v1 = 0.0;                          // (4.11)
  double v2 = 0.0;                          // (4.17) without the constants f_e + f_h
  double cross = 0.0;                       // lambda ebar^T k_p ebar
  double zqz = 0.0;                         // z^T Q z
  double z_norm = 0.0;                      // ||z||
  double unmodelled = 0.0;                  // unmodelled power reported by both sides, W
  double port = 0.0;                        // port_r + port_s
  double kinetic_r = 0.0, kinetic_s = 0.0;  // each side's 1/2 s^T M s (its part of the storage)
  double measurement = 0.0;                 // both sides' measurement allowances, J (storage_terms.hpp)
};

enum class AssembleStatus : std::uint8_t { kOk, kTooOld, kTooNew, kEmpty, kNonFinite };

struct AssembleResult {
  AssembleStatus status = AssembleStatus::kEmpty;
  AssembledStorage value;
};

class StorageAssembler {
 public:
  // capacity: local records kept (>= (max delay + margin) / period).
  StorageAssembler(Side local_side, std::size_t capacity) : local_(local_side), ring_(capacity > 1 ? capacity : 2) {}

  void set_lambda_kp(double lambda, double k_p) noexcept {
    lambda_ = lambda;
    k_p_ = k_p;
  }

  // This node's record of the current tick (times increasing).
  void push_local(double t, const model::VecX& x, const LocalTerms& terms) noexcept {
    SideRecord& r = ring_[(head_ + size_) % ring_.size()];
    if (size_ == ring_.size())
      head_ = (head_ + 1) % ring_.size();
    else
      ++size_;
    r.t = t;
    r.x = x;
    r.terms = terms;
  }

  // The peer's record (stamp mapped to local seconds). Combines with the local records.
  [[nodiscard]] AssembleResult assemble(double t_peer_local, const model::VecX& x_peer,
                                        const LocalTerms& peer_terms) const noexcept {
    AssembleResult out;
    if (size_ == 0) return out;
    const SideRecord& oldest = at(0);
    const SideRecord& newest = at(size_ - 1);
    if (t_peer_local < oldest.t) {
      out.status = AssembleStatus::kTooOld;
      return out;
    }
    if (t_peer_local > newest.t) {
      out.status = AssembleStatus::kTooNew;
      return out;
    }
    // Binary search for the bracketing pair [lo, lo+1].
    std::size_t lo = 0, hi = size_ - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (at(mid).t <= t_peer_local ? lo : hi) = mid;
    }
    const SideRecord& a = at(lo);
    const SideRecord& b = at(hi);
    const double w = b.t > a.t ? (t_peer_local - a.t) / (b.t - a.t) : 0.0;
    const auto mix = [w](double u, double v) { return u + w * (v - u); };
    LocalTerms mine;
    const auto pa = a.terms.pack(), pb = b.terms.pack();
    std::array<double, LocalTerms::kPacked> pm{};
    for (std::size_t i = 0; i < pm.size(); ++i) pm[i] = mix(pa[i], pb[i]);
    mine = LocalTerms::unpack(pm);
    model::VecX x_mine = a.x + w * (b.x - a.x);
    if (x_mine.size() != x_peer.size()) {
      out.status = AssembleStatus::kNonFinite;
      return out;
    }
    // ebar = X_s - X_r: the sign does not matter in the quadratic form.
    const double ebar2 = (x_mine - x_peer).squaredNorm();
    AssembledStorage& v = out.value;
    v.t = t_peer_local;
    v.cross = lambda_ * k_p_ * ebar2;
    v.v1 = v.cross + mine.v1_local() + peer_terms.v1_local();
    v.port = mine.port + peer_terms.port;
    v.v2 = v.v1 - v.port;
    v.zqz = mine.zqz + peer_terms.zqz;
    v.z_norm = std::sqrt(std::max(0.0, mine.z2 + peer_terms.z2));
    v.unmodelled = mine.unmodelled + peer_terms.unmodelled;
    v.measurement = mine.measurement + peer_terms.measurement;
    (local_ == Side::kLeader ? v.kinetic_r : v.kinetic_s) = mine.kinetic;
    (local_ == Side::kLeader ? v.kinetic_s : v.kinetic_r) = peer_terms.kinetic;
    out.status = std::isfinite(v.v2) && std::isfinite(v.zqz) ? AssembleStatus::kOk : AssembleStatus::kNonFinite;
    return out;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] Side local_side() const noexcept { return local_; }

 private:
  [[nodiscard]] const SideRecord& at(std::size_t i) const noexcept { return ring_[(head_ + i) % ring_.size()]; }
  Side local_;
  std::vector<SideRecord> ring_;
  std::size_t head_ = 0, size_ = 0;
  double lambda_ = 1.0, k_p_ = 1.0;
};

}  // namespace teleop::monitor
