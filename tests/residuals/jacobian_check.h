// Shared checks for the residual tests: analytic Jacobians (left tangent,
// libbundle/geometry/pose_manifold.h) against autodiff through PosePlus and
// against central numeric differences.
#ifndef TESTS_RESIDUALS_JACOBIAN_CHECK_H_
#define TESTS_RESIDUALS_JACOBIAN_CHECK_H_

#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Core>

#include "libbundle/geometry/pose_manifold.h"

namespace bundle {
namespace testing {

// Functor of the two 6-dof deltas: f(x_i [+] d_i, x_j [+] d_j).
template <typename Functor>
struct TangentFunctor {
  TangentFunctor(const Functor* functor, const double* x_i, const double* x_j)
      : functor(functor) {
    for (int k = 0; k < 7; ++k) {
      pose_i[k] = x_i[k];
      pose_j[k] = x_j[k];
    }
  }
  template <typename T>
  bool operator()(const T* delta_i, const T* delta_j, T* residual) const {
    T x_i[7];
    T x_j[7];
    T base_i[7];
    T base_j[7];
    for (int k = 0; k < 7; ++k) {
      base_i[k] = T(pose_i[k]);
      base_j[k] = T(pose_j[k]);
    }
    PosePlus(base_i, delta_i, x_i);
    PosePlus(base_j, delta_j, x_j);
    return (*functor)(x_i, x_j, residual);
  }
  const Functor* functor;
  double pose_i[7];
  double pose_j[7];
};

template <int N>
struct JacobianSet {
  Eigen::Matrix<double, N, 1> residual;
  Eigen::Matrix<double, N, 6, Eigen::RowMajor> jacobian_i;
  Eigen::Matrix<double, N, 6, Eigen::RowMajor> jacobian_j;
};

template <int N, typename Functor>
JacobianSet<N> AutoDiffTangentJacobians(const Functor& functor,
                                        const double* x_i, const double* x_j) {
  ceres::AutoDiffCostFunction<TangentFunctor<Functor>, N, 6, 6> cost(
      new TangentFunctor<Functor>(&functor, x_i, x_j));
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  const double* parameters[2] = {zero, zero};
  JacobianSet<N> out;
  double* jacobians[2] = {out.jacobian_i.data(), out.jacobian_j.data()};
  CHECK(cost.Evaluate(parameters, out.residual.data(), jacobians));
  return out;
}

// Central differences of `evaluate(x_i, x_j, residual)` with step h.
template <int N, typename Evaluate>
JacobianSet<N> NumericTangentJacobians(const Evaluate& evaluate,
                                       const double* x_i, const double* x_j,
                                       double h = 1e-6) {
  JacobianSet<N> out;
  evaluate(x_i, x_j, out.residual.data());
  for (int which = 0; which < 2; ++which) {
    for (int k = 0; k < 6; ++k) {
      double delta[6] = {0, 0, 0, 0, 0, 0};
      double plus[7];
      double minus[7];
      Eigen::Matrix<double, N, 1> r_plus;
      Eigen::Matrix<double, N, 1> r_minus;
      delta[k] = h;
      PosePlus(which == 0 ? x_i : x_j, delta, plus);
      delta[k] = -h;
      PosePlus(which == 0 ? x_i : x_j, delta, minus);
      if (which == 0) {
        evaluate(plus, x_j, r_plus.data());
        evaluate(minus, x_j, r_minus.data());
        out.jacobian_i.col(k) = (r_plus - r_minus) / (2 * h);
      } else {
        evaluate(x_i, plus, r_plus.data());
        evaluate(x_i, minus, r_minus.data());
        out.jacobian_j.col(k) = (r_plus - r_minus) / (2 * h);
      }
    }
  }
  return out;
}

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_RESIDUALS_JACOBIAN_CHECK_H_
