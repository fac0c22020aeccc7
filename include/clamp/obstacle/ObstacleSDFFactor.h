/**
 * @file  ObstacleSDFFactor.h
 * @brief GPMP2's obstacle factor on one configuration: one hinge-loss error per body sphere
 *        (ObstacleCost.h), whitened by an isotropic σ_obs ("cost_sigma").
 *
 * `ObstacleSDFFactor` takes a 3D SignedDistanceField, `ObstaclePlanarSDFFactor` a PlanarSDF.
 * The factor holds the robot and the field by shared pointer, so it never outlives them.
 */
#pragma once

#include <clamp/config.h>
#include <clamp/kinematics/RobotModel.h>
#include <clamp/obstacle/ObstacleCost.h>

#include <gtsam/nonlinear/NonlinearFactor.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace clamp {

/// Error of all spheres at configuration q; with H, ∂e/∂q (nrSpheres × dof).
template <class FIELD>
gtsam::Vector obstacleErrors(const RobotModel& robot, const FIELD& field, double epsilon,
                             const gtsam::Vector& q, gtsam::Matrix* H) {
  std::vector<gtsam::Matrix> J;
  const gtsam::Matrix centers = robot.sphereCenters(q, H ? &J : nullptr);
  const auto m = static_cast<Eigen::Index>(robot.nrSpheres());
  gtsam::Vector err(m);
  if (H) *H = gtsam::Matrix::Zero(m, static_cast<Eigen::Index>(robot.dof()));
  for (Eigen::Index s = 0; s < m; ++s) {
    const double eps = epsilon + robot.spheres()[static_cast<size_t>(s)].radius;
    gtsam::Matrix13 Hc;
    err(s) = hingeLossObstacleCost(centers.col(s), field, eps, H ? &Hc : nullptr);
    if (H) H->row(s) = Hc * J[static_cast<size_t>(s)];
  }
  return err;
}

/// The isotropic σ_obs noise of an obstacle factor named `factor` (one error per body sphere),
/// after checking that the robot has spheres and σ_obs is usable; every obstacle factor's.
inline gtsam::SharedNoiseModel obstacleNoise(const RobotModel* robot, double cost_sigma,
                                             const char* factor) {
  if (!robot || robot->nrSpheres() == 0)
    throw std::invalid_argument(std::string(factor) + ": the robot has no body spheres");
  if (!(cost_sigma > 0.0) || !std::isfinite(cost_sigma))
    throw std::invalid_argument(std::string(factor) + ": cost_sigma must be finite and > 0");
  return gtsam::noiseModel::Isotropic::Sigma(robot->nrSpheres(), cost_sigma);
}

template <class FIELD>
class ObstacleSDFFactorT : public gtsam::NoiseModelFactor1<gtsam::Vector> {
 public:
  using Base = gtsam::NoiseModelFactor1<gtsam::Vector>;

  /// @param cost_sigma σ_obs of every sphere's error; @param epsilon safety distance ε (m).
  ObstacleSDFFactorT(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                     std::shared_ptr<const FIELD> field, double cost_sigma, double epsilon)
      : Base(obstacleNoise(robot.get(), cost_sigma, "ObstacleSDFFactor"), poseKey),
        robot_(std::move(robot)),
        field_(std::move(field)),
        epsilon_(epsilon) {
    if (!field_) throw std::invalid_argument("ObstacleSDFFactor: no field");
    if (!std::isfinite(epsilon)) throw std::invalid_argument("ObstacleSDFFactor: epsilon must be finite");
  }

  gtsam::NonlinearFactor::shared_ptr clone() const override {
    return gtsam::NonlinearFactor::shared_ptr(new ObstacleSDFFactorT(*this));
  }

  /// e_s = max(0, ε + r_s − d(c_s(q))) for each sphere s; ∂e_s/∂q = −∇d(c_s) ∂c_s/∂q where active.
  gtsam::Vector evaluateError(const gtsam::Vector& conf,
                              OptionalJacobian H1 = CLAMP_NO_JACOBIAN) const override {
    if (H1) {
      gtsam::Matrix H;
      gtsam::Vector e = obstacleErrors(*robot_, *field_, epsilon_, conf, &H);
      *H1 = H;
      return e;
    }
    return obstacleErrors(*robot_, *field_, epsilon_, conf, nullptr);
  }

  const RobotModel& robot() const { return *robot_; }
  double epsilon() const { return epsilon_; }

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const FIELD> field_;
  double epsilon_;
};

using ObstacleSDFFactor = ObstacleSDFFactorT<SignedDistanceField>;
using ObstaclePlanarSDFFactor = ObstacleSDFFactorT<PlanarSDF>;

}  // namespace clamp
