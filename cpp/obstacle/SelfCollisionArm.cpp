#include <clamp/obstacle/SelfCollisionArm.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clamp {

using gtsam::Matrix;
using gtsam::Vector;
using Pair = SelfCollisionArm::Pair;

double hingeLossSelfCollisionCost(const gtsam::Vector3& a, const gtsam::Vector3& b, double eps,
                                  gtsam::Matrix13* H_a, gtsam::Matrix13* H_b) {
  const gtsam::Vector3 diff = a - b;
  const double d = diff.norm();
  if (d > eps) {
    if (H_a) H_a->setZero();
    if (H_b) H_b->setZero();
    return 0.0;
  }
  const gtsam::Matrix13 u = d > 0.0 ? gtsam::Matrix13(diff.transpose() / d)
                                    : gtsam::Matrix13(gtsam::Matrix13::Zero());
  if (H_a) *H_a = -u;
  if (H_b) *H_b = u;
  return eps - d;
}

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("SelfCollisionArm: " + what);
}

size_t sphereIndex(double value, Eigen::Index row, const char* which) {
  if (!(value >= 0.0) || value != std::floor(value) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << "data row " << row << ": sphere " << which << " index " << value
        << " is not a non-negative integer";
    fail(msg.str());
  }
  return static_cast<size_t>(value);
}

void requireFourColumns(const Matrix& data) {
  if (data.cols() != 4)
    fail("data needs 4 columns (sphere A, sphere B, epsilon, sigma), got " +
         std::to_string(data.cols()));
}

std::vector<Pair> pairsFromData(const Matrix& data) {
  requireFourColumns(data);
  std::vector<Pair> pairs;
  for (Eigen::Index i = 0; i < data.rows(); ++i)
    pairs.push_back({sphereIndex(data(i, 0), i, "A"), sphereIndex(data(i, 1), i, "B"), data(i, 2)});
  return pairs;
}

Vector sigmasFromData(const Matrix& data) {
  requireFourColumns(data);
  return data.col(3);
}

std::vector<Pair> pairsFromList(const std::vector<std::pair<size_t, size_t>>& list,
                                double epsilon) {
  std::vector<Pair> pairs;
  for (const auto& p : list) pairs.push_back({p.first, p.second, epsilon});
  return pairs;
}

gtsam::SharedNoiseModel noise(const Vector& sigmas) {
  if (sigmas.size() == 0) fail("no sphere pairs");
  for (Eigen::Index i = 0; i < sigmas.size(); ++i)
    if (!(sigmas(i) > 0.0) || !std::isfinite(sigmas(i)))
      fail("sigma of pair " + std::to_string(i) + " must be finite and > 0");
  // GTSAM makes this an isotropic model when every σ is the same.
  return gtsam::noiseModel::Diagonal::Sigmas(sigmas);
}

}  // namespace

SelfCollisionArm::SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                                   const Matrix& data)
    : SelfCollisionArm(poseKey, std::move(robot), pairsFromData(data), sigmasFromData(data)) {}

SelfCollisionArm::SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                                   const std::vector<std::pair<size_t, size_t>>& pairs,
                                   double epsilon, double cost_sigma)
    : SelfCollisionArm(poseKey, std::move(robot), pairsFromList(pairs, epsilon),
                       Vector::Constant(static_cast<Eigen::Index>(pairs.size()), cost_sigma)) {}

SelfCollisionArm::SelfCollisionArm(gtsam::Key poseKey, std::shared_ptr<const RobotModel> robot,
                                   std::vector<Pair> pairs, const Vector& sigmas)
    : Base(noise(sigmas), poseKey), robot_(std::move(robot)), pairs_(std::move(pairs)) {
  if (!robot_) fail("no robot");
  const size_t spheres = robot_->nrSpheres();
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    if (p.a >= spheres || p.b >= spheres || p.a == p.b) {
      std::ostringstream msg;
      msg << "pair " << i << " (" << p.a << ", " << p.b << ") needs two different spheres of the "
          << "robot's " << spheres;
      fail(msg.str());
    }
    if (!std::isfinite(p.epsilon)) fail("epsilon of pair " + std::to_string(i) + " must be finite");
  }
}

Vector SelfCollisionArm::evaluateError(const Vector& conf, OptionalJacobian H1) const {
  std::vector<Matrix> J;
  const Matrix centers = robot_->sphereCenters(conf, H1 ? &J : nullptr);
  const auto m = static_cast<Eigen::Index>(pairs_.size());
  Vector err(m);
  if (H1) *H1 = Matrix::Zero(m, static_cast<Eigen::Index>(robot_->dof()));
  const auto& spheres = robot_->spheres();
  for (Eigen::Index i = 0; i < m; ++i) {
    const Pair& p = pairs_[static_cast<size_t>(i)];
    const double eps = p.epsilon + spheres[p.a].radius + spheres[p.b].radius;
    const auto a = static_cast<Eigen::Index>(p.a), b = static_cast<Eigen::Index>(p.b);
    if (H1) {
      gtsam::Matrix13 Ha, Hb;
      err(i) = hingeLossSelfCollisionCost(centers.col(a), centers.col(b), eps, &Ha, &Hb);
      H1->row(i) = Ha * J[p.a] + Hb * J[p.b];
    } else {
      err(i) = hingeLossSelfCollisionCost(centers.col(a), centers.col(b), eps);
    }
  }
  return err;
}

}  // namespace clamp
