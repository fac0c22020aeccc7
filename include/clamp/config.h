/**
 * @file  config.h
 * @brief What differs between the GTSAM versions clamp builds against, in one place.
 *
 * GTSAM 4.2 passes optional Jacobians as `boost::optional<Matrix&>`; GTSAM 4.3 replaced them with
 * `OptionalMatrixType` (a `Matrix*`). Both are tested with `if (H)` and assigned with `*H = ...`,
 * so factors written against `clamp::OptionalJacobian` compile unchanged on either.
 */
#pragma once

#include <gtsam/config.h>
#include <gtsam/base/Matrix.h>

#if GTSAM_VERSION_NUMERIC >= 40300
#include <gtsam/nonlinear/NonlinearFactor.h>
namespace clamp {
using OptionalJacobian = gtsam::OptionalMatrixType;
}
#define CLAMP_NO_JACOBIAN nullptr
#else
#include <boost/optional.hpp>
namespace clamp {
using OptionalJacobian = boost::optional<gtsam::Matrix&>;
}
#define CLAMP_NO_JACOBIAN boost::none
#endif

#if GTSAM_VERSION_NUMERIC >= 40300
#define CLAMP_SHARED_PTR std::shared_ptr
#define CLAMP_POINTER_CAST std::static_pointer_cast
#define CLAMP_DYNAMIC_POINTER_CAST std::dynamic_pointer_cast
#else
#include <boost/shared_ptr.hpp>
#define CLAMP_SHARED_PTR boost::shared_ptr
#define CLAMP_POINTER_CAST boost::static_pointer_cast
#define CLAMP_DYNAMIC_POINTER_CAST boost::dynamic_pointer_cast
#endif
