// Fixed-size linear-algebra types used throughout torsim.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>

namespace torsim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using RowVec12 = Eigen::Matrix<double, 1, 12>;

/// A plugin's own slice of the state vector (read-only) and of its derivative.
using StateIn = std::span<const double>;
using StateOut = std::span<double>;

/// Number of fingers of the hand.
inline constexpr int kFingers = 2;

}  // namespace torsim
