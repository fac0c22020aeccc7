/**
 * @file  IterateToEnd.h
 * @brief The outer loop of a GTSAM nonlinear optimiser, with GPMP2's option of dropping a last
 *        iteration that raised the error (TrajOptimizerSetting::final_iter_no_increase, applied
 *        in GPMP2's BatchTrajOptimizer optimize()).
 *
 * Both clamp's GTSAM backend (cpp/bridge/graph.cc) and the GPMP2-compatible batch planner
 * (cpp/planner/BatchTrajOptimizer.cpp) stop through this one function, so the two cannot drift
 * apart.
 */
#pragma once

#include <gtsam/nonlinear/NonlinearOptimizer.h>
#include <gtsam/nonlinear/NonlinearOptimizerParams.h>
#include <gtsam/nonlinear/Values.h>

namespace clamp {

/**
 * Iterates `optimizer` to the end and returns its answer.
 *
 * Without `revertIncrease` this is `optimizer.optimize()`, GTSAM's own loop. With it, the loop is
 * the same (iterate while fewer than `stop.maxIterations` iterations are done, GTSAM's
 * checkConvergence on the errors before and after the iteration fails, and the error is finite),
 * but when the last iteration raised the error the values from before it are returned.
 * `stop.iterationHook`, when set, is called after every iteration of either loop as GTSAM calls
 * it (iterations done, error before, error after); `stop` should be the parameters the optimiser
 * was built with.
 */
gtsam::Values iterateToEnd(gtsam::NonlinearOptimizer& optimizer,
                           const gtsam::NonlinearOptimizerParams& stop, bool revertIncrease);

}  // namespace clamp
