/**
 * @file  CorrectedLevenbergMarquardtOptimizer.h
 * @brief GTSAM's Levenberg–Marquardt with three additions that let stiff, curved reproduction
 *        problems converge (docs/solver.md): Nielsen's λ rule, second-order corrections of a
 *        step the linear model predicted poorly, and the configurations pinned by
 *        GaussianPriorWorkspacePosition factors restored onto their predicted positions before
 *        a trial point is evaluated. With all three off it walks the path of
 *        gtsam::LevenbergMarquardtOptimizer (whose semantics it keeps: one linearisation per
 *        iteration, tries of growing λ, acceptance by model fidelity > minModelFidelity, the
 *        same stopping rules through NonlinearOptimizer::defaultOptimize).
 *
 * A try at λ solves (H + λD) δ = −g, D = I or clamp(diag H) with diagonalDamping. Its trial
 * point x ⊕ δ gets, when its fidelity is below correctBelowFidelity, up to `corrections`
 * corrections c = −(H + λD)⁻¹ Σ Aᵢᵀ (rᵢ(trial) − (Aᵢ δ − bᵢ)), each moving the trial towards
 * where the linearisation predicted every whitened residual; they stop when one fails to halve
 * the trial's excess over the current error, and the try keeps the best point it evaluated.
 * The Rust backend (src/solver/rust.rs) implements the same steps. Every solve is GTSAM's own
 * (`NonlinearOptimizer::solve`, multifrontal Cholesky by default), a correction's included: it
 * eliminates the damped system again with the misses as right-hand sides.
 */
#pragma once

#include <gtsam/nonlinear/LevenbergMarquardtParams.h>
#include <gtsam/nonlinear/NonlinearOptimizer.h>

#include <functional>
#include <memory>
#include <vector>

namespace clamp {

/// One try of an iteration, as it was made.
struct LevenbergMarquardtAttempt {
  size_t iteration;   ///< successful iterations before this try
  double error;       ///< the error at the current values
  double lambda;
  double newError;    ///< the trial's error after its corrections (∞ if not evaluated)
  double fidelity;    ///< nonlinear over linearised decrease (NaN if not computed)
  unsigned corrections;
  bool accepted;
};

struct CorrectedLevenbergMarquardtParams : public gtsam::LevenbergMarquardtParams {
  /// Nielsen's rule: after a success with fidelity ρ, λ × max(1/3, 1 − (2ρ − 1)³) and the factor
  /// back to lambdaFactor; after a failure λ × the factor, which then doubles. Otherwise GTSAM's
  /// fixed factor (÷ after a success, × after a failure).
  bool nielsen = true;
  /// The most second-order corrections a try makes.
  unsigned corrections = 2;
  /// Steps whose fidelity reaches this need no correction.
  double correctBelowFidelity = 0.75;
  /// Restore GaussianPriorWorkspacePosition configurations before evaluating a trial.
  bool restorePositionPriors = true;
  /// Told of every try.
  std::function<void(const LevenbergMarquardtAttempt&)> observer;
};

class CorrectedLevenbergMarquardtOptimizer : public gtsam::NonlinearOptimizer {
 public:
  CorrectedLevenbergMarquardtOptimizer(const gtsam::NonlinearFactorGraph& graph,
                                       const gtsam::Values& initialValues,
                                       const CorrectedLevenbergMarquardtParams& params);
  ~CorrectedLevenbergMarquardtOptimizer() override;

  /// One iteration: linearise once, then try λ until a step is accepted or the iteration ends.
  gtsam::GaussianFactorGraph::shared_ptr iterate() override;

  double lambda() const;
  const CorrectedLevenbergMarquardtParams& params() const { return params_; }

 protected:
  const gtsam::NonlinearOptimizerParams& _params() const override { return params_; }

 private:
  struct State;
  const State& state() const;
  gtsam::GaussianFactorGraph damped(const gtsam::GaussianFactorGraph& linear,
                                    const gtsam::VectorValues& sqrtDiagonal, double lambda) const;
  /// The graph error at `values`, each factor's whitened error kept in `whitened` (every
  /// factor must be a NoiseModelFactor).
  double evaluate(const gtsam::Values& values, std::vector<gtsam::Vector>& whitened) const;
  /// Moves the pinned configurations of `values` to their positions predicted by `linear`, δ.
  void restore(const gtsam::GaussianFactorGraph& linear, const gtsam::VectorValues& delta,
               gtsam::Values& values) const;

  CorrectedLevenbergMarquardtParams params_;
  /// Indices (in the graph) of the GaussianPriorWorkspacePosition factors.
  std::vector<size_t> positionPriors_;
};

}  // namespace clamp
