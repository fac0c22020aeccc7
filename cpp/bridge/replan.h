// The cxx bridge's C++ half of incremental replanning: a gtsam::ISAM2 that Rust feeds with the
// factors of a GraphBuilder (new factors, the indices of factors to remove) and iterates until
// the error settles. Not a public header: C++ users use clamp/planner/ISAM2TrajOptimizer.h.
#pragma once

#include "clamp/cpp/bridge/exceptions.h"
#include "rust/cxx.h"

#include "clamp/cpp/bridge/graph.h"

#include <gtsam/nonlinear/ISAM2.h>

#include <memory>

namespace clamp {
namespace bridge {

struct Isam2Output;

class Isam2Session {
 public:
  Isam2Session(size_t dof, size_t num_states, double relinearize_threshold);

  /// Removes the factors `remove` (indices ISAM2 gave earlier), adds the builder's factors (and
  /// its values for keys ISAM2 does not hold yet), then runs further ISAM2 updates until the
  /// graph error decreases by less than the tolerances or `max_iterations` updates were made.
  Isam2Output update(const GraphBuilder& builder, rust::Slice<const size_t> remove,
                     uint32_t max_iterations, double relative_error_tol,
                     double absolute_error_tol);

 private:
  size_t dof_;
  size_t num_states_;
  gtsam::ISAM2 isam_;
};

std::unique_ptr<Isam2Session> new_isam2_session(size_t dof, size_t num_states,
                                                double relinearize_threshold);

}  // namespace bridge
}  // namespace clamp
