/**
 * @file  JointLimitCost.h
 * @brief GPMP2's hinge loss keeping a value inside [down + thresh, up − thresh]:
 *   down + thresh − p (∂ = −1) below, p − up + thresh (∂ = +1) above, 0 between.
 */
#pragma once

namespace clamp {

inline double hingeLossJointLimitCost(double p, double down_limit, double up_limit,
                                      double thresh, double* H_p = nullptr) {
  if (p < down_limit + thresh) {
    if (H_p) *H_p = -1.0;
    return down_limit + thresh - p;
  }
  if (p <= up_limit - thresh) {
    if (H_p) *H_p = 0.0;
    return 0.0;
  }
  if (H_p) *H_p = 1.0;
  return p - up_limit + thresh;
}

}  // namespace clamp
