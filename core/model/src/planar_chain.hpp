// Internal: kinematics of a planar PCC backbone, shared by the distributed-mass (3.2) and
// augmented (2.2) models. Angles are measured from the base direction (+y when
// base_angle = 0) towards +x, so a point at local (x, y) maps to Rcw(beta) (x, y).
// A coordinate a upstream of a point p turns it about a pivot: dp/dq_a = S p + c_a and
// d/dt of that column = S pdot + cd_a, with S (x, y) = (y, -x).
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "teleop/model/series.hpp"
#include "teleop/model/types.hpp"

namespace teleop::model::planar {

using Vec2 = Eigen::Vector2d;

inline Vec2 S(const Vec2& v) { return {v.y(), -v.x()}; }
// Rcw(beta) v with c = cos beta, s = sin beta (computed once per segment, not per use).
inline Vec2 rcw(double c, double s, const Vec2& v) { return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()}; }

struct Coord {
  Vec2 c, cd;
};
struct Frame {
  Vec2 e, ed;          // base point of the segment and its velocity
  double beta, betad;  // absolute angle of the segment base and its rate
};

// A point at arc fraction s of the segment, relative to the segment's base point:
// r = p - e and its velocity rd, and the segment's own column there, d = dp/dq_i and
// dd = d/dt d. (Every upstream column at p is its value at e plus S r, rate plus S rd.)
struct ArcPoint {
  Vec2 r, rd, d, dd;
};

// (3.2.1): L int_0^s (sin, cos)(q u) du = L s (F, G)(q s) in the segment frame; c, s_b
// are cos and sin of the base angle, betad its rate.
inline ArcPoint arc_point(double L, double q, double qd, double s, double c, double s_b, double betad) {
  const ArcFunctions a = arc_functions(q * s);
  const double Ls = L * s, Ls2 = Ls * s, Ls3 = Ls2 * s;
  ArcPoint o;
  o.r = rcw(c, s_b, Vec2(Ls * a.F, Ls * a.G));
  o.d = rcw(c, s_b, Vec2(Ls2 * a.dF, Ls2 * a.dG));
  o.rd = betad * S(o.r) + qd * o.d;
  o.dd = betad * S(o.d) + qd * rcw(c, s_b, Vec2(Ls3 * a.ddF, Ls3 * a.ddG));
  return o;
}

// Point at arc fraction s of a segment (length L, curvature q, rate qd) starting at `base`:
// position p, velocity pd, and the segment's own coordinate column there (pivot form).
inline void segment_point(double L, double q, double qd, double s, const Frame& base, Vec2& p, Vec2& pd, Coord& own) {
  const ArcPoint a = arc_point(L, q, qd, s, std::cos(base.beta), std::sin(base.beta), base.betad);
  p = base.e + a.r;
  pd = base.ed + a.rd;
  own.c = a.d - S(p);
  own.cd = a.dd - S(pd);
}

// Walk along the backbone from the base. At the base point e of the current segment it holds
// the columns of J (u) and Jdot (ud) of every coordinate upstream of it (the first n).
struct Chain {
  Vec2 e, ed;
  double beta, betad, cb, sb;
  int n = 0;
  std::array<Vec2, kMaxDof> u, ud;

  Chain(const Vec2& base, double base_angle)
      : e(base), ed(Vec2::Zero()), beta(base_angle), betad(0.0), cb(std::cos(base_angle)), sb(std::sin(base_angle)) {}

  [[nodiscard]] ArcPoint point(double L, double q, double qd, double s) const {
    return arc_point(L, q, qd, s, cb, sb, betad);
  }
  // Moves to arc fraction s of the current segment (1: its end, the next segment's base)
  // and appends the segment's own coordinate.
  void advance(double L, double q, double qd, double s = 1.0) {
    const ArcPoint a = point(L, q, qd, s);
    const Vec2 Sr = S(a.r), Srd = S(a.rd);
    for (int j = 0; j < n; ++j) {
      u[static_cast<std::size_t>(j)] += Sr;
      ud[static_cast<std::size_t>(j)] += Srd;
    }
    u[static_cast<std::size_t>(n)] = a.d;
    ud[static_cast<std::size_t>(n)] = a.dd;
    ++n;
    e += a.r;
    ed += a.rd;
    beta += q * s;
    betad += qd * s;
    cb = std::cos(beta);
    sb = std::sin(beta);
  }
};

}  // namespace teleop::model::planar
