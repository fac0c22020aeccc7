#include <clamp/obstacle/Datasets.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace clamp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEmptyMapDistance = 1000.0;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// GPMP2's add_obstacle: centre ± ⌊(size − 1)/2⌋ cells per axis, 1-based (x, y, z) indices.
/// Every dataset here stays inside its declared grid (checked).
void addObstacle(Dataset3D& d, std::array<long, 3> center, std::array<long, 3> size) {
  const std::array<size_t, 3> dims{d.cols, d.rows, d.z};
  std::array<long, 3> lo{}, hi{};
  for (size_t a = 0; a < 3; ++a) {
    const long half = (size[a] - 1) / 2;
    lo[a] = center[a] - half;
    hi[a] = center[a] + half;
    if (lo[a] < 1 || hi[a] > static_cast<long>(dims[a]))
      throw std::logic_error("generate3Ddataset: obstacle outside the grid");
  }
  for (long k = lo[2]; k <= hi[2]; ++k)
    for (long j = lo[1]; j <= hi[1]; ++j)
      for (long i = lo[0]; i <= hi[0]; ++i)
        d.map[static_cast<size_t>(i - 1) +
              d.cols * (static_cast<size_t>(j - 1) + d.rows * static_cast<size_t>(k - 1))] = 1;
}

/// Lower envelope of the parabolas q ↦ (q − p)² + f(p) (Felzenszwalb & Huttenlocher), over the
/// finite entries of f; all-infinite f stays infinite. f holds whole numbers, so d is exact.
void envelope(const std::vector<double>& f, std::vector<double>& d, std::vector<size_t>& v,
              std::vector<double>& z) {
  const size_t n = f.size();
  size_t first = 0;
  while (first < n && !std::isfinite(f[first])) ++first;
  if (first == n) {
    std::fill(d.begin(), d.begin() + static_cast<long>(n), kInf);
    return;
  }
  size_t k = 0;
  v[0] = first;
  z[0] = -kInf;
  z[1] = kInf;
  for (size_t q = first + 1; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    const double fq = f[q] + static_cast<double>(q * q);
    double s;
    for (;;) {
      const size_t p = v[k];
      s = (fq - (f[p] + static_cast<double>(p * p))) /
          (2.0 * (static_cast<double>(q) - static_cast<double>(p)));
      if (s <= z[k]) {
        --k;  // z[0] = −∞, so k never goes below 0 here
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (size_t q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<double>(q)) ++k;
    const double dq = static_cast<double>(q) - static_cast<double>(v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

/// Squared distance in cells from every cell to the nearest cell whose flag is `site`.
std::vector<double> squaredEdt(const std::vector<uint8_t>& cells, std::array<size_t, 3> dims,
                               bool site) {
  std::vector<double> out(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) out[i] = ((cells[i] != 0) == site) ? 0.0 : kInf;
  const size_t longest = std::max({dims[0], dims[1], dims[2]});
  std::vector<double> f(longest), d(longest), z(longest + 1);
  std::vector<size_t> v(longest);
  const std::array<size_t, 3> stride{1, dims[0], dims[0] * dims[1]};
  for (size_t axis : {2u, 1u, 0u}) {
    const size_t n = dims[axis];
    f.resize(n);
    const size_t a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
    for (size_t j = 0; j < dims[b]; ++j) {
      for (size_t i = 0; i < dims[a]; ++i) {
        const size_t base = i * stride[a] + j * stride[b];
        for (size_t q = 0; q < n; ++q) f[q] = out[base + q * stride[axis]];
        envelope(f, d, v, z);
        for (size_t q = 0; q < n; ++q) out[base + q * stride[axis]] = d[q];
      }
    }
  }
  return out;
}

size_t countOccupied(const std::vector<uint8_t>& cells) {
  return static_cast<size_t>(
      std::count_if(cells.begin(), cells.end(), [](uint8_t c) { return c != 0; }));
}

}  // namespace

size_t Dataset3D::occupiedCount() const { return countOccupied(map); }

Dataset3D generate3Ddataset(const std::string& name) {
  Dataset3D d;
  const std::string key = lower(name);
  if (key == "wamdeskdataset") {
    d.cols = d.rows = d.z = 300;
    d.origin_x = d.origin_y = d.origin_z = -1.5;
    d.cell_size = 0.01;
    d.map.assign(d.cols * d.rows * d.z, 0);
    // The desk (top, four legs) and the shelf (three panels, four boards):
    // reference/gpmp2_datasets.md.
    const std::array<std::array<long, 6>, 12> boxes{{
        {170, 220, 130, 140, 60, 5},
        {105, 195, 90, 10, 10, 80},
        {235, 195, 90, 10, 10, 80},
        {105, 245, 90, 10, 10, 80},
        {235, 245, 90, 10, 10, 80},
        {250, 190, 145, 60, 5, 190},
        {250, 90, 145, 60, 5, 190},
        {200, 190, 145, 40, 5, 190},
        {250, 140, 240, 60, 100, 5},
        {250, 140, 190, 60, 100, 5},
        {250, 140, 140, 60, 100, 5},
        {250, 140, 90, 60, 100, 5},
    }};
    for (const auto& b : boxes) addObstacle(d, {b[0], b[1], b[2]}, {b[3], b[4], b[5]});
  } else if (key == "smalldemo") {
    d.cols = d.rows = d.z = 200;
    d.origin_x = d.origin_y = d.origin_z = -1.0;
    d.cell_size = 0.01;
    d.map.assign(d.cols * d.rows * d.z, 0);
    addObstacle(d, {150, 150, 150}, {20, 20, 20});
  } else {
    throw std::invalid_argument("generate3Ddataset: unknown dataset '" + name +
                                "' (known: WAMDeskDataset, SmallDemo)");
  }
  return d;
}

std::vector<double> signedDistanceField3D(const std::vector<uint8_t>& occupancy, size_t nx,
                                          size_t ny, size_t nz, double cell_size) {
  if (nx == 0 || ny == 0 || nz == 0 || occupancy.size() != nx * ny * nz)
    throw std::invalid_argument("signedDistanceField3D: occupancy must have nx·ny·nz > 0 cells");
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    throw std::invalid_argument("signedDistanceField3D: cell_size must be finite and > 0");
  const size_t occupied = countOccupied(occupancy);
  if (occupied == 0) return std::vector<double>(occupancy.size(), kEmptyMapDistance);
  if (occupied == occupancy.size())
    return std::vector<double>(occupancy.size(), -kEmptyMapDistance);
  const std::array<size_t, 3> dims{nx, ny, nz};
  std::vector<double> field = squaredEdt(occupancy, dims, true);
  const std::vector<double> to_free = squaredEdt(occupancy, dims, false);
  // A free cell is 0 from a free cell and an occupied one 0 from an occupied cell, so one of the
  // two distances is zero: the difference is one square root, as the Rust side computes it.
  for (size_t i = 0; i < field.size(); ++i)
    field[i] = occupancy[i] != 0 ? -std::sqrt(to_free[i]) * cell_size
                                 : std::sqrt(field[i]) * cell_size;
  return field;
}

SignedDistanceField::shared_ptr datasetSDF(const Dataset3D& dataset) {
  return std::make_shared<const SignedDistanceField>(
      gtsam::Point3(dataset.origin_x, dataset.origin_y, dataset.origin_z), dataset.cell_size,
      dataset.cols, dataset.rows, dataset.z,
      signedDistanceField3D(dataset.map, dataset.cols, dataset.rows, dataset.z, dataset.cell_size));
}

uint64_t fieldDigest(const std::vector<double>& values) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (double x : values) {
    uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    for (int byte = 0; byte < 8; ++byte) {
      h ^= (bits >> (8 * byte)) & 0xffU;
      h *= 0x100000001b3ULL;
    }
  }
  return h;
}

}  // namespace clamp
