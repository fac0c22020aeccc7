/**
 * @file  SDFexception.h
 * @brief The exception a signed distance field query outside its grid throws (GPMP2's name).
 */
#pragma once

#include <stdexcept>

namespace clamp {

/// Thrown by the GPMP2-compatible queries (`getSignedDistance`) for a point outside the grid.
/// The non-throwing `query` reports the same condition through `SDFQuery::in_range` instead.
class SDFQueryOutOfRange : public std::runtime_error {
 public:
  SDFQueryOutOfRange() : std::runtime_error("Querying SDF out of range") {}
};

}  // namespace clamp
