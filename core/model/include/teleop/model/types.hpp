// Fixed-capacity Eigen types shared by every layer of core/.
// Dynamic sizes with compile-time maxima: storage is inline, so nothing here ever
// touches the heap, which is what the 1 kHz loops need.
#pragma once

#include <Eigen/Core>

namespace teleop::model {

inline constexpr int kMaxDof = 36;     // FEM truth plant: up to 12 links x 3 segments
inline constexpr int kMaxTask = 3;     // task space is 2-D (planar) or 3-D
inline constexpr int kMaxParams = 16;  // length of Theta

template <int MaxRows>
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, MaxRows, 1>;
template <int MaxRows, int MaxCols>
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxRows, MaxCols>;

using VecQ = Vec<kMaxDof>;               // configuration-space vector (q, qdot, tau)
using VecX = Vec<kMaxTask>;              // task-space vector (X, Xdot, F)
using VecP = Vec<kMaxParams>;            // parameter vector Theta
using MatQ = Mat<kMaxDof, kMaxDof>;      // M, C, B, null-space projector
using MatXQ = Mat<kMaxTask, kMaxDof>;    // J, Jdot
using MatQX = Mat<kMaxDof, kMaxTask>;    // J^+, d/dt J^+
using MatX = Mat<kMaxTask, kMaxTask>;    // task-space gains and Gram matrices
using MatQP = Mat<kMaxDof, kMaxParams>;  // regressor Y

}  // namespace teleop::model
