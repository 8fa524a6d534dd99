#include "solvers/robust_loss.h"

#include <cmath>

#include "libbundle/util/string_util.h"
#include "libbundle/util/validation.h"

namespace bundle {

const char* LossTypeName(LossType type) {
  return EnumToName(kLossTypeNames, type);
}

bool ParseLossType(const std::string& name, LossType* type) {
  return EnumFromName(kLossTypeNames, name, type);
}

void RobustLoss::Evaluate(double s, double rho[3]) const {
  const double a2 = scale * scale;
  switch (type) {
    case LossType::kL2:
      rho[0] = s;
      rho[1] = 1.0;
      rho[2] = 0.0;
      return;
    case LossType::kHuber:
      if (s <= a2) {
        rho[0] = s;
        rho[1] = 1.0;
        rho[2] = 0.0;
      } else {
        const double r = std::sqrt(s);
        rho[0] = 2.0 * scale * r - a2;
        rho[1] = scale / r;
        rho[2] = -rho[1] / (2.0 * s);
      }
      return;
    case LossType::kCauchy: {
      const double sum = 1.0 + s / a2;
      const double inv = 1.0 / sum;
      rho[0] = a2 * std::log1p(s / a2);
      rho[1] = inv;
      rho[2] = -inv * inv / a2;
      return;
    }
    case LossType::kTukey:
      if (s <= a2) {
        const double value = 1.0 - s / a2;
        const double value_sq = value * value;
        rho[0] = a2 / 3.0 * (1.0 - value_sq * value);
        rho[1] = value_sq;
        rho[2] = -2.0 / a2 * value;
      } else {
        rho[0] = a2 / 3.0;
        rho[1] = 0.0;
        rho[2] = 0.0;
      }
      return;
  }
}

ceres::LossFunction* RobustLoss::CreateCeresLoss() const {
  switch (type) {
    case LossType::kL2:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(scale);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(scale);
    case LossType::kTukey:
      return new ceres::TukeyLoss(scale);
  }
  return nullptr;
}

bool RobustLoss::Validate(std::string* error) const {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    return Fail(error, "scale = " + FormatDouble(scale, 6) +
                           "; must be a finite number > 0");
  }
  return true;
}

}  // namespace bundle
