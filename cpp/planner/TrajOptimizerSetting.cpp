#include <clamp/planner/TrajOptimizerSetting.h>

namespace clamp {

using gtsam::noiseModel::Diagonal;
using gtsam::noiseModel::Gaussian;
using gtsam::noiseModel::Isotropic;
using gtsam::noiseModel::Unit;

TrajOptimizerSetting::TrajOptimizerSetting(size_t system_dof)
    : dof(system_dof),
      conf_prior_model(Isotropic::Sigma(system_dof, 1e-4)),
      vel_prior_model(Isotropic::Sigma(system_dof, 1e-4)),
      Qc_model(Unit::Create(system_dof)) {}

void TrajOptimizerSetting::set_conf_prior_model(double sigma) {
  conf_prior_model = Isotropic::Sigma(dof, sigma);
}

void TrajOptimizerSetting::set_vel_prior_model(double sigma) {
  vel_prior_model = Isotropic::Sigma(dof, sigma);
}

void TrajOptimizerSetting::set_pos_limit_model(const gtsam::Vector& v) {
  pos_limit_model = Diagonal::Sigmas(v);
}

void TrajOptimizerSetting::set_vel_limit_model(const gtsam::Vector& v) {
  vel_limit_model = Diagonal::Sigmas(v);
}

void TrajOptimizerSetting::set_Qc_model(const gtsam::Matrix& Qc) {
  Qc_model = Gaussian::Covariance(Qc);
}

}  // namespace clamp
