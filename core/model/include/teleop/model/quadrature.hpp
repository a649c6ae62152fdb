// Gauss-Legendre quadrature on [0, 1] for the arc integrals of the distributed-mass
// models (3.2.2, 4.2.2). Nodes are computed once, when a model is built.
#pragma once

#include <vector>

namespace teleop::model {

struct Quadrature {
  std::vector<double> nodes;    // s_k in (0, 1)
  std::vector<double> weights;  // sum to 1
};

// order >= 1 points; exact for polynomials of degree 2 order - 1. Throws on order < 1.
[[nodiscard]] Quadrature gauss_legendre_01(int order);

}  // namespace teleop::model
