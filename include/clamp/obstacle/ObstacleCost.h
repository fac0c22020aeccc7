/**
 * @file  ObstacleCost.h
 * @brief GPMP2's hinge-loss obstacle cost of one body sphere against a signed distance field.
 *
 * With ε_s = ε + r_s (safety distance plus the sphere's radius) and d = sdf(c):
 *   cost = ε_s − d if d ≤ ε_s, else 0;   ∂cost/∂c = −∇sdf(c) where the cost is active.
 * Outside the field's grid GPMP2 assumes no obstacle: cost 0 with a zero Jacobian; `in_range`
 * reports such queries so callers can count them. A planar field is queried at the centre's
 * (x, y); its Jacobian's z entry is 0.
 */
#pragma once

#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <gtsam/base/Matrix.h>

namespace clamp {

double hingeLossObstacleCost(const gtsam::Vector3& center, const SignedDistanceField& sdf,
                             double eps, gtsam::Matrix13* H = nullptr, bool* in_range = nullptr);

double hingeLossObstacleCost(const gtsam::Vector3& center, const PlanarSDF& sdf, double eps,
                             gtsam::Matrix13* H = nullptr, bool* in_range = nullptr);

}  // namespace clamp
