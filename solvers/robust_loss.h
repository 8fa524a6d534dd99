// Robust losses on a squared residual norm s = |r|^2, with Ceres' scaling:
// a residual block contributes cost 0.5 * weight * rho(s).
//   l2:     rho(s) = s
//   huber:  rho(s) = s                        for s <= a^2
//                    2 a sqrt(s) - a^2        otherwise
//   cauchy: rho(s) = a^2 log(1 + s / a^2)
//   tukey:  rho(s) = a^2/3 (1 - (1 - s/a^2)^3) for s <= a^2
//                    a^2/3                     otherwise
// with a = scale (residual units). The hand-written solvers use them by IRLS:
// each block's Jacobian and residual are weighted by sqrt(weight * rho'(s));
// Ceres gets the equal ceres::LossFunction (CreateCeresLoss).
#ifndef SOLVERS_ROBUST_LOSS_H_
#define SOLVERS_ROBUST_LOSS_H_

#include <string>

#include <ceres/loss_function.h>
#include "libbundle/util/enum_names.h"

namespace bundle {

enum class LossType { kL2, kHuber, kCauchy, kTukey };

inline constexpr EnumName<LossType> kLossTypeNames[] = {
    {LossType::kL2, "l2"},
    {LossType::kHuber, "huber"},
    {LossType::kCauchy, "cauchy"},
    {LossType::kTukey, "tukey"}};

// "l2", "huber", "cauchy", "tukey".
const char* LossTypeName(LossType type);
// Parses the names above; false for anything else.
bool ParseLossType(const std::string& name, LossType* type);

struct RobustLoss {
  LossType type = LossType::kL2;
  // a above, in residual units (metres for the depth and sparse terms).
  double scale = 1.0;

  // rho[0] = rho(s), rho[1] = rho'(s), rho[2] = rho''(s).
  void Evaluate(double s, double rho[3]) const;
  // A new ceres::LossFunction with the same rho (nullptr for l2); caller owns.
  ceres::LossFunction* CreateCeresLoss() const;
  // "scale = 0; must be a finite number > 0": the key relative to the
  // loss; its owner names the whole key (ValidateChild, validation.h).
  bool Validate(std::string* error) const;
};

}  // namespace bundle

#endif  // SOLVERS_ROBUST_LOSS_H_
