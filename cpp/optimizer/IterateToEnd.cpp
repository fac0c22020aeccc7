#include <clamp/optimizer/IterateToEnd.h>

#include <cmath>

namespace clamp {

gtsam::Values iterateToEnd(gtsam::NonlinearOptimizer& optimizer,
                           const gtsam::NonlinearOptimizerParams& stop, bool revertIncrease) {
  if (!revertIncrease) return optimizer.optimize();
  double current = optimizer.error();
  if (current <= stop.errorTol || optimizer.iterations() >= stop.maxIterations)
    return optimizer.values();
  gtsam::Values before;
  double newError = current;
  do {
    current = newError;
    // Kept for the revert: the values the iteration starts from.
    before = optimizer.values();
    optimizer.iterate();
    newError = optimizer.error();
    if (stop.iterationHook) stop.iterationHook(optimizer.iterations(), current, newError);
  } while (optimizer.iterations() < stop.maxIterations &&
           !gtsam::checkConvergence(stop.relativeErrorTol, stop.absoluteErrorTol, stop.errorTol,
                                    current, newError, stop.verbosity) &&
           std::isfinite(current));
  return newError > current ? before : optimizer.values();
}

}  // namespace clamp
