#include <clamp/kinematics/GaussianPriorWorkspacePosition.h>
#include <clamp/optimizer/CorrectedLevenbergMarquardtOptimizer.h>

#include <gtsam/linear/GaussianBayesNet.h>
#include <gtsam/linear/GaussianFactorGraph.h>
#include <gtsam/linear/JacobianFactor.h>
#include <gtsam/linear/NoiseModel.h>
#include <gtsam/linear/linearExceptions.h>
#include <gtsam/nonlinear/internal/NonlinearOptimizerState.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace clamp {

using gtsam::GaussianFactorGraph;
using gtsam::JacobianFactor;
using gtsam::Values;
using gtsam::Vector;
using gtsam::VectorValues;

namespace {
/// How much of a trial's excess error (over the current error) a correction must remove for the
/// next one to be tried (the Rust backend's CORRECTION_PROGRESS).
constexpr double kCorrectionProgress = 0.5;
}  // namespace

struct CorrectedLevenbergMarquardtOptimizer::State : public gtsam::internal::NonlinearOptimizerState {
  State(Values values, double error, size_t iterations, double lambda, double factor)
      : NonlinearOptimizerState(std::move(values), error, iterations),
        lambda(lambda),
        factor(factor) {}
  double lambda;
  double factor;
};

CorrectedLevenbergMarquardtOptimizer::CorrectedLevenbergMarquardtOptimizer(
    const gtsam::NonlinearFactorGraph& graph, const Values& initialValues,
    const CorrectedLevenbergMarquardtParams& params)
    : NonlinearOptimizer(graph, std::unique_ptr<State>(new State(initialValues, graph.error(initialValues), 0,
                                                                 params.lambdaInitial, params.lambdaFactor))),
      params_(params) {
  if (!params_.ordering) params_.ordering = gtsam::Ordering::Create(params_.orderingType, graph);
  for (size_t i = 0; i < graph.size(); ++i)
    if (dynamic_cast<const GaussianPriorWorkspacePosition*>(graph.at(i).get())) positionPriors_.push_back(i);
}

CorrectedLevenbergMarquardtOptimizer::~CorrectedLevenbergMarquardtOptimizer() = default;

const CorrectedLevenbergMarquardtOptimizer::State& CorrectedLevenbergMarquardtOptimizer::state() const {
  return static_cast<const State&>(*state_);
}

double CorrectedLevenbergMarquardtOptimizer::lambda() const { return state().lambda; }

GaussianFactorGraph CorrectedLevenbergMarquardtOptimizer::damped(const GaussianFactorGraph& linear,
                                                                 const VectorValues& sqrtDiagonal,
                                                                 double lambda) const {
  // As GTSAM's LevenbergMarquardtState::buildDampedSystem: a prior of σ = 1/√λ on every
  // variable, with A = I or A = √clamp(diag H).
  GaussianFactorGraph out = linear;
  for (const auto& [key, dim] : state().values.dims()) {
    gtsam::Matrix a = gtsam::Matrix::Identity(dim, dim);
    if (params_.diagonalDamping) a.diagonal() = sqrtDiagonal.at(key);
    out.emplace_shared<JacobianFactor>(key, a, Vector::Zero(dim),
                                       gtsam::noiseModel::Isotropic::Sigma(dim, 1.0 / std::sqrt(lambda)));
  }
  return out;
}

double CorrectedLevenbergMarquardtOptimizer::evaluate(const Values& values, std::vector<Vector>& whitened) const {
  whitened.resize(graph_.size());
  double error = 0.0;
  for (size_t i = 0; i < graph_.size(); ++i) {
    whitened[i] = static_cast<const gtsam::NoiseModelFactor&>(*graph_.at(i)).whitenedError(values);
    error += 0.5 * whitened[i].squaredNorm();
  }
  return error;
}

void CorrectedLevenbergMarquardtOptimizer::restore(const GaussianFactorGraph& linear, const VectorValues& delta,
                                                   Values& values) const {
  for (size_t i : positionPriors_) {
    const auto& prior = static_cast<const GaussianPriorWorkspacePosition&>(*graph_.at(i));
    const auto& jacobian = static_cast<const JacobianFactor&>(*linear.at(i));
    // The linear model's whitened error A δ − b, unwhitened: where the error is predicted.
    const Vector wanted = prior.noiseModel()->unwhiten(jacobian.unweighted_error(delta));
    const gtsam::Key key = prior.keys()[0];
    values.update(key, prior.restore(values.at<Vector>(key), wanted));
  }
}

gtsam::GaussianFactorGraph::shared_ptr CorrectedLevenbergMarquardtOptimizer::iterate() {
  const State& current = state();
  const double error = current.error;
  double lambda = current.lambda;
  double factor = current.factor;
  GaussianFactorGraph::shared_ptr linear = graph_.linearize(current.values);

  VectorValues sqrtDiagonal;
  if (params_.diagonalDamping) {
    sqrtDiagonal = linear->hessianDiagonal();
    for (auto& [key, value] : sqrtDiagonal)
      value = value.cwiseMax(params_.minDiagonal).cwiseMin(params_.maxDiagonal).cwiseSqrt();
  }
  const double oldLinear = linear->error(current.values.zeroVectors());

  while (true) {
    bool success = false, stop = false;
    double newError = std::numeric_limits<double>::infinity();
    double fidelity = std::numeric_limits<double>::quiet_NaN();
    unsigned made = 0;
    Values trial;
    try {
      // GTSAM's own linear solve, as its LM makes it (multifrontal Cholesky by default); with
      // corrections, a sequential elimination whose R the corrections reuse with other
      // right-hand sides, and the multifrontal solve again if that elimination fails.
      const GaussianFactorGraph system = damped(*linear, sqrtDiagonal, lambda);
      gtsam::GaussianBayesNet::shared_ptr factored;
      if (params_.corrections > 0) {
        try {
          factored = system.eliminateSequential(*params_.ordering);
        } catch (const gtsam::IndeterminantLinearSystemException&) {
          factored.reset();
        }
      }
      const VectorValues delta = factored ? factored->optimize() : solve(system, params_);
      const double linearChange = oldLinear - linear->error(delta);
      if (linearChange >= 0) {
        trial = current.values.retract(delta);
        if (params_.restorePositionPriors) restore(*linear, delta, trial);
        // Corrections need every whitened residual; without them the error is GTSAM's own sum.
        std::vector<Vector> whitened;
        newError = params_.corrections > 0 ? evaluate(trial, whitened) : graph_.error(trial);
        const bool measured = linearChange > std::numeric_limits<double>::epsilon() * oldLinear;
        const double plainFidelity = (error - newError) / linearChange;
        if (params_.corrections > 0 && std::isfinite(newError) &&
            !(measured && plainFidelity >= params_.correctBelowFidelity)) {
          Values best = trial;
          double bestError = newError, previous = newError;
          while (made < params_.corrections) {
            // c = −(H + λD)⁻¹ Σ Aᵢᵀ missᵢ, missᵢ = rᵢ(trial) − (Aᵢ δ − bᵢ): through R's two
            // triangles, (RᵀR) c = −Σ Aᵢᵀ missᵢ, or by solving the damped system again with the
            // misses as right-hand sides.
            VectorValues correction;
            if (factored) {
              VectorValues rhs = current.values.zeroVectors();
              for (size_t i = 0; i < graph_.size(); ++i) {
                const auto& jacobian = static_cast<const JacobianFactor&>(*linear->at(i));
                const Vector miss = whitened[i] - jacobian.unweighted_error(delta);
                for (auto key = jacobian.begin(); key != jacobian.end(); ++key)
                  rhs.at(*key) -= jacobian.getA(key).transpose() * miss;
              }
              correction = factored->backSubstitute(factored->backSubstituteTranspose(rhs));
            } else {
              GaussianFactorGraph missed = system;
              for (size_t i = 0; i < graph_.size(); ++i) {
                auto copy = boost::make_shared<JacobianFactor>(static_cast<const JacobianFactor&>(*linear->at(i)));
                copy->getb() = -(whitened[i] - copy->unweighted_error(delta));
                missed.replace(i, copy);
              }
              correction = solve(missed, params_);
            }
            trial = trial.retract(correction);
            if (params_.restorePositionPriors) restore(*linear, delta, trial);
            const double corrected = evaluate(trial, whitened);
            ++made;
            if (corrected < bestError) {
              bestError = corrected;
              best = trial;
            }
            if (!(corrected < previous - kCorrectionProgress * std::max(previous - error, 0.0))) break;
            previous = corrected;
          }
          trial = std::move(best);
          newError = bestError;
        }
        const double change = error - newError;
        if (measured) {
          fidelity = change / linearChange;
          success = fidelity > params_.minModelFidelity;
        }
        if (std::abs(change) < params_.relativeErrorTol * error) stop = true;
      }
    } catch (const gtsam::IndeterminantLinearSystemException&) {
      // A damped system that cannot be factored is a failed try.
    }
    if (params_.observer)
      params_.observer({current.iterations, error, lambda, newError, fidelity, made, success});
    if (success) {
      double next;
      if (params_.nielsen) {
        next = lambda * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * fidelity - 1.0, 3));
        factor = params_.lambdaFactor;
      } else {
        next = lambda / params_.lambdaFactor;
      }
      next = std::max(params_.lambdaLowerBound, next);
      state_.reset(new State(std::move(trial), newError, current.iterations + 1, next, factor));
      return linear;
    }
    if (stop) break;
    lambda *= factor;
    if (params_.nielsen) factor *= 2.0;
    if (lambda >= params_.lambdaUpperBound) break;
  }
  // No accepted step: the values stay, λ as raised, so the outer loop sees no decrease.
  state_.reset(new State(Values(current.values), error, current.iterations, lambda, factor));
  return linear;
}

}  // namespace clamp
