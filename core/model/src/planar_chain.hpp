// Internal: kinematics of a planar PCC backbone, shared by the distributed-mass (3.2) and
// augmented (2.2) models. Angles are measured from the base direction (+y when
// base_angle = 0) towards +x, so a point at local (x, y) maps to Rcw(beta) (x, y).
// A coordinate a upstream of a point p turns it about a pivot: dp/dq_a = S p + c_a and
// d/dt of that column = S pdot + cd_a, with S (x, y) = (y, -x).
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "teleop/model/series.hpp"

namespace teleop::model::planar {

using Vec2 = Eigen::Vector2d;

inline Vec2 S(const Vec2& v) { return {v.y(), -v.x()}; }
inline Vec2 rcw(double beta, const Vec2& v) {
  const double c = std::cos(beta), s = std::sin(beta);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()};
}

struct Coord {
  Vec2 c, cd;
};
struct Frame {
  Vec2 e, ed;          // base point of the segment and its velocity
  double beta, betad;  // absolute angle of the segment base and its rate
};

// Point at arc fraction s of a segment (length L, curvature q, rate qd) starting at `base`:
// position p, velocity pd, and the segment's own coordinate column there.
inline void segment_point(double L, double q, double qd, double s, const Frame& base, Vec2& p, Vec2& pd,
                          Coord& own) {
  const ArcFunctions a = arc_functions(q * s);
  // (3.2.1): L int_0^s (sin, cos)(q u) du = L s (F, G)(q s) in the segment frame.
  const Vec2 l(L * s * a.F, L * s * a.G);
  const Vec2 dl(L * s * s * a.dF, L * s * s * a.dG);
  const Vec2 ddl(L * s * s * s * a.ddF, L * s * s * s * a.ddG);
  const Vec2 rl = rcw(base.beta, l);
  const Vec2 d = rcw(base.beta, dl);
  p = base.e + rl;
  pd = base.ed + base.betad * S(rl) + d * qd;
  const Vec2 dd = base.betad * S(d) + qd * rcw(base.beta, ddl);
  own.c = d - S(p);
  own.cd = dd - S(pd);
}

}  // namespace teleop::model::planar
