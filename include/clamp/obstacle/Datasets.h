/**
 * @file  Datasets.h
 * @brief GPMP2's 3D benchmark environments and its occupancy → signed distance rule in C++, which
 *        GPMP2 itself only has in MATLAB (`generate3Ddataset.m`, `signedDistanceField3D.m`):
 *        the same occupancy cell for cell and the same field value for value as clamp's Rust
 *        side (`clamp sdf --dataset NAME`), so a C++ program needs no saved field.
 *
 * Rule (reference/gpmp2_datasets.md): field = (EDT to the nearest occupied cell − EDT to the
 * nearest free cell) · cell_size, each the exact Euclidean distance transform in cells; a map
 * with no occupied cell is 1000 everywhere (−1000 if every cell is occupied).
 */
#pragma once

#include <clamp/obstacle/SignedDistanceField.h>

#include <gtsam/geometry/Point3.h>

#include <cstdint>
#include <string>
#include <vector>

namespace clamp {

/// An occupancy map with its placement, with the fields of GPMP2's MATLAB dataset struct.
struct Dataset3D {
  size_t cols = 0, rows = 0, z = 0;  ///< cells along x, y, z
  double origin_x = 0.0, origin_y = 0.0, origin_z = 0.0;
  double cell_size = 0.0;
  /// 1 = occupied; x fastest, then y, then z: map[i + cols (j + rows k)].
  std::vector<uint8_t> map;

  size_t occupiedCount() const;
};

/// GPMP2's `generate3Ddataset(name)` for "WAMDeskDataset" and "SmallDemo" (case-insensitive);
/// throws std::invalid_argument naming the known datasets for any other name.
Dataset3D generate3Ddataset(const std::string& name);

/// GPMP2's rule on an occupancy grid (x fastest; nonzero = occupied), values x fastest, metres.
/// Throws std::invalid_argument if the sizes do not match or cell_size is not positive.
std::vector<double> signedDistanceField3D(const std::vector<uint8_t>& occupancy, size_t nx,
                                          size_t ny, size_t nz, double cell_size);

/// The dataset's field, placed at its origin.
SignedDistanceField::shared_ptr datasetSDF(const Dataset3D& dataset);

/// 64-bit FNV-1a digest of the values' IEEE-754 bit patterns (little-endian bytes, in order):
/// two fields with the same digest are, for all practical purposes, equal bit for bit. The Rust
/// side computes the same digest (tests/field_cpp_agreement.rs).
uint64_t fieldDigest(const std::vector<double>& values);

}  // namespace clamp
