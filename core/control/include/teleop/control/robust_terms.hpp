// The two boundary-layer robust terms of RTSBT: the parameter term u (4.10) and the
// disturbance term delta (4.20, sign as corrected in SEED_NOTES 3). Both saturate to a
// linear law inside their layer so the torque stays continuous (no chattering at s = 0).
#pragma once

#include <algorithm>

#include "teleop/model/types.hpp"

namespace teleop::control {

// Result of a boundary-layer term: whether the linear branch was used.
struct LayerResult {
  bool inside = false;  // ||argument|| <= layer width
  double arg_norm = 0.0;
};

// (4.10) u = -gamma Y^T s / ||Y^T s||, or -gamma/epsilon Y^T s inside the layer.
// yts = Y^T s. Writes u (same size as yts).
[[nodiscard]] inline LayerResult robust_parameter_term(const model::VecP& yts, double gamma, double epsilon,
                                                       model::VecP& u) noexcept {
  LayerResult r;
  r.arg_norm = yts.norm();
  r.inside = r.arg_norm <= epsilon;
  if (r.inside && epsilon == 0.0) {
    u.setZero(yts.size());  // set-valued law at Y^T s = 0: the centre of -gamma Sgn(0)
  } else if (r.inside) {
    u = (-gamma / epsilon) * yts;
  } else {
    u = (-gamma / r.arg_norm) * yts;
  }
  return r;
}

// (4.20) delta = -eta J s / ||J s||, or -eta J s / varepsilon inside the layer.
// js = J s. With the torque term +J^T delta this gives s^T J^T (w~ + delta) <= varepsilon eta / 4.
[[nodiscard]] inline LayerResult disturbance_term(const model::VecX& js, double eta, double varepsilon,
                                                  model::VecX& delta) noexcept {
  LayerResult r;
  r.arg_norm = js.norm();
  r.inside = r.arg_norm <= varepsilon;
  if (r.inside && varepsilon == 0.0) {
    delta.setZero(js.size());  // set-valued law at J s = 0: the centre of -eta Sgn(0)
  } else if (r.inside) {
    delta = (-eta / varepsilon) * js;
  } else {
    delta = (-eta / r.arg_norm) * js;
  }
  return r;
}

}  // namespace teleop::control
