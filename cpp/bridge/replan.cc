#include "clamp/cpp/bridge/replan.h"
#include "clamp/src/ffi/replan.rs.h"

#include <gtsam/inference/Symbol.h>

#include <tbb/global_control.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace clamp {
namespace bridge {

namespace {
gtsam::Key poseKey(size_t i) { return gtsam::Symbol('x', i); }
gtsam::Key velKey(size_t i) { return gtsam::Symbol('v', i); }

gtsam::ISAM2Params sessionParams(double relinearize_threshold) {
  if (!(relinearize_threshold > 0.0) || !std::isfinite(relinearize_threshold)) {
    std::ostringstream msg;
    msg << "ISAM2: relinearize_threshold must be finite and > 0, got " << relinearize_threshold;
    throw std::invalid_argument(msg.str());
  }
  // Relinearise on every update (skip 1): each update is then one Gauss-Newton step on the
  // variables that moved more than the threshold, the rest of the Bayes tree reused.
  return gtsam::ISAM2Params(gtsam::ISAM2GaussNewtonParams(), relinearize_threshold, 1);
}
}  // namespace

Isam2Session::Isam2Session(size_t dof, size_t num_states, double relinearize_threshold)
    : dof_(dof), num_states_(num_states), isam_(sessionParams(relinearize_threshold)) {
  if (dof == 0) throw std::invalid_argument("ISAM2: dof must be at least 1");
  if (num_states < 2) throw std::invalid_argument("ISAM2: at least 2 support states needed");
}

Isam2Output Isam2Session::update(const GraphBuilder& builder, rust::Slice<const size_t> remove,
                                 uint32_t max_iterations, double relative_error_tol,
                                 double absolute_error_tol) {
  if (max_iterations == 0) throw std::invalid_argument("ISAM2: max_iterations must be at least 1");
  // The session reads positions back as gtsam::Vector; a mobile graph's are Pose2Vector.
  if (builder.mobile())
    throw std::invalid_argument(
        "ISAM2: replanning does not support mobile robots (the graph was made with "
        "set_mobile_base); use the batch optimiser");
  // As GraphBuilder::optimize: the chain's cliques are too small for TBB to pay.
  tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  const size_t held = isam_.getFactorsUnsafe().size();
  gtsam::FactorIndices removed;
  for (size_t index : remove) {
    if (index >= held || !isam_.getFactorsUnsafe().at(index)) {
      std::ostringstream msg;
      msg << "ISAM2: factor " << index << " cannot be removed (not held)";
      throw std::out_of_range(msg.str());
    }
    removed.push_back(index);
  }
  gtsam::Values fresh;
  for (const auto& kv : builder.initial()) {
    if (!isam_.valueExists(kv.key)) fresh.insert(kv.key, kv.value);
  }
  Isam2Output out;
  const bool first = held == 0;
  if (!first) out.initial_error = isam_.getFactorsUnsafe().error(isam_.calculateEstimate());
  const gtsam::ISAM2Result result = isam_.update(builder.graph(), fresh, removed);
  for (size_t index : result.newFactorsIndices) out.new_factor_indices.push_back(index);
  for (size_t i = 0; i < num_states_; ++i) {
    if (!isam_.valueExists(poseKey(i)) || !isam_.valueExists(velKey(i))) {
      std::ostringstream msg;
      msg << "ISAM2: state " << i << " has no value";
      throw std::invalid_argument(msg.str());
    }
  }
  const gtsam::NonlinearFactorGraph& factors = isam_.getFactorsUnsafe();
  gtsam::Values estimate = isam_.calculateEstimate();
  // The error at the linearisation point the new factors were added at, for the first update
  // (nothing was held before it).
  if (first) out.initial_error = factors.error(isam_.getLinearizationPoint());
  double error = factors.error(estimate);
  size_t iterations = 1;
  while (iterations < max_iterations) {
    isam_.update();
    ++iterations;
    const gtsam::Values next = isam_.calculateEstimate();
    const double next_error = factors.error(next);
    const double decrease = error - next_error;
    estimate = next;
    const bool settled = std::abs(decrease) < absolute_error_tol ||
                         std::abs(decrease) < relative_error_tol * std::abs(error);
    error = next_error;
    if (settled) break;
  }
  out.iterations = iterations;
  out.final_error = error;
  for (size_t i = 0; i < num_states_; ++i) {
    const gtsam::Vector q = estimate.at<gtsam::Vector>(poseKey(i));
    const gtsam::Vector qd = estimate.at<gtsam::Vector>(velKey(i));
    if (static_cast<size_t>(q.size()) != dof_ || static_cast<size_t>(qd.size()) != dof_)
      throw std::invalid_argument("ISAM2: a state has the wrong dimension");
    for (Eigen::Index j = 0; j < q.size(); ++j) out.positions.push_back(q(j));
    for (Eigen::Index j = 0; j < qd.size(); ++j) out.velocities.push_back(qd(j));
  }
  return out;
}

std::unique_ptr<Isam2Session> new_isam2_session(size_t dof, size_t num_states,
                                                double relinearize_threshold) {
  return std::make_unique<Isam2Session>(dof, num_states, relinearize_threshold);
}

}  // namespace bridge
}  // namespace clamp
