/**
 * @file  FieldFile.cpp
 * @brief Reads clamp's binary field files (docs/field-format.md; written by src/scene/io.rs).
 *
 * Layout, all little-endian: "CLAMPSDF", u32 version (1), u32 dimension (2 or 3), u64 nx, ny,
 * nz (nz = 1 in 2D), f64 origin x, y, z (z = 0 in 2D), f64 cell size, then nx·ny·nz f64 values
 * with x fastest, then y, then z. The file ends exactly after the last value.
 */
#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace clamp {

namespace {

constexpr size_t kHeaderBytes = 72;

struct FieldFile {
  uint32_t dim = 0;
  uint64_t n[3] = {0, 0, 0};
  double origin[3] = {0, 0, 0};
  double cell = 0;
  std::vector<double> data;
};

uint64_t readU64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

uint32_t readU32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

double readF64(const unsigned char* p) {
  const uint64_t bits = readU64(p);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

FieldFile readFieldFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open field file " + path);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  if (bytes.size() < kHeaderBytes) fail("too short for a clamp field header (72 bytes)");
  if (std::memcmp(bytes.data(), "CLAMPSDF", 8) != 0) fail("not a clamp field file (no CLAMPSDF)");
  const uint32_t version = readU32(&bytes[8]);
  if (version != 1) fail("unsupported field format version " + std::to_string(version));
  FieldFile f;
  f.dim = readU32(&bytes[12]);
  if (f.dim != 2 && f.dim != 3) fail("dimension " + std::to_string(f.dim) + " is not 2 or 3");
  uint64_t count = 1;
  for (int a = 0; a < 3; ++a) {
    f.n[a] = readU64(&bytes[16 + 8 * a]);
    f.origin[a] = readF64(&bytes[40 + 8 * a]);
    if (f.n[a] == 0 || f.n[a] > (uint64_t(1) << 32) || count > (uint64_t(1) << 40) / f.n[a])
      fail("grid size " + std::to_string(f.n[a]) + " on axis " + std::to_string(a) +
           " is zero or too large");
    count *= f.n[a];
  }
  f.cell = readF64(&bytes[64]);
  if (bytes.size() != kHeaderBytes + 8 * count) {
    std::ostringstream msg;
    msg << "expected " << kHeaderBytes + 8 * count << " bytes for " << f.n[0] << " x " << f.n[1]
        << " x " << f.n[2] << " values, found " << bytes.size();
    fail(msg.str());
  }
  f.data.resize(count);
  for (uint64_t i = 0; i < count; ++i) f.data[i] = readF64(&bytes[kHeaderBytes + 8 * i]);
  return f;
}

}  // namespace

SignedDistanceField::shared_ptr loadSignedDistanceField(const std::string& path) {
  FieldFile f = readFieldFile(path);
  if (f.dim != 3) throw std::runtime_error(path + ": a 2D field, expected a 3D one");
  try {
    return std::make_shared<const SignedDistanceField>(
        gtsam::Point3(f.origin[0], f.origin[1], f.origin[2]), f.cell, f.n[0], f.n[1], f.n[2],
        std::move(f.data));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

PlanarSDF::shared_ptr loadPlanarSDF(const std::string& path) {
  FieldFile f = readFieldFile(path);
  if (f.dim != 2) throw std::runtime_error(path + ": a 3D field, expected a 2D one");
  if (f.n[2] != 1) throw std::runtime_error(path + ": a 2D field must have nz = 1");
  try {
    return std::make_shared<const PlanarSDF>(gtsam::Point2(f.origin[0], f.origin[1]), f.cell,
                                             f.n[0], f.n[1], std::move(f.data));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace clamp
