// PlanarSDF: GPMP2's conventions, bilinear values, analytic gradients against central
// differences, out-of-range behaviour, validation and the binary file reader.
#include "check.h"

#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

using clamp::PlanarSDF;
using gtsam::Matrix;
using gtsam::Point2;
using gtsam::Vector;
using gtsam::Vector2;

namespace {

double nodeValue(size_t x, size_t y) { return 0.3 - 0.11 * x + 0.07 * y + 0.017 * x * y; }

PlanarSDF makeField() {
  Matrix m(3, 6);  // 6 nodes along x (columns), 3 along y (rows)
  for (size_t y = 0; y < 3; ++y)
    for (size_t x = 0; x < 6; ++x) m(y, x) = nodeValue(x, y);
  return PlanarSDF(Point2(1.0, -2.0), 0.5, m);
}

double bilinear(const Point2& p) {
  const double fx = (p.x() - 1.0) / 0.5, fy = (p.y() + 2.0) / 0.5;
  const size_t x0 = std::min<size_t>(static_cast<size_t>(fx), 4);
  const size_t y0 = std::min<size_t>(static_cast<size_t>(fy), 1);
  const double ax = fx - x0, ay = fy - y0;
  return (1 - ax) * (1 - ay) * nodeValue(x0, y0) + ax * (1 - ay) * nodeValue(x0 + 1, y0) +
         (1 - ax) * ay * nodeValue(x0, y0 + 1) + ax * ay * nodeValue(x0 + 1, y0 + 1);
}

void writeFieldFile(const std::string& path, const PlanarSDF& f) {
  std::ofstream out(path, std::ios::binary);
  auto u64 = [&](uint64_t v) {
    for (int i = 0; i < 8; ++i) out.put(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto f64 = [&](double d) {
    uint64_t bits;
    std::memcpy(&bits, &d, 8);
    u64(bits);
  };
  out.write("CLAMPSDF", 8);
  out.write("\x01\x00\x00\x00\x02\x00\x00\x00", 8);
  u64(f.x_count());
  u64(f.y_count());
  u64(1);
  f64(f.origin().x());
  f64(f.origin().y());
  f64(0.0);
  f64(f.cell_size());
  for (double v : f.data()) f64(v);
}

}  // namespace

int main() {
  const PlanarSDF field = makeField();
  CHECK(field.x_count() == 6 && field.y_count() == 3);
  {
    const auto idx = field.convertPoint2toCell(Point2(2.0, -1.5));
    CHECK(std::abs(std::get<0>(idx) - 1.0) < 1e-12 && std::abs(std::get<1>(idx) - 2.0) < 1e-12);
    CHECK(std::abs(field.signed_distance(idx) - nodeValue(2, 1)) < 1e-12);
    CHECK(field.signed_distance(2, 5) == nodeValue(5, 2));
    CHECK(field.raw_data()(2, 5) == nodeValue(5, 2));
    const Point2 back = field.convertCelltoPoint2(PlanarSDF::float_index(2.0, 1.0));
    CHECK_NEAR(Vector(back), Vector(Point2(1.5, -1.0)), 1e-12);
  }

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(1.0, 3.5), uy(-2.0, -1.0);
  int tested = 0;
  while (tested < 200) {
    const Point2 p(ux(rng), uy(rng));
    const double tx = (p.x() - 1.0) / 0.5, ty = (p.y() + 2.0) / 0.5;
    if (std::abs(tx - std::round(tx)) < 1e-4 || std::abs(ty - std::round(ty)) < 1e-4) continue;
    ++tested;
    Vector2 g;
    const double d = field.getSignedDistance(p, g);
    CHECK(std::abs(d - bilinear(p)) < 1e-12);
    const auto f = [&](const Vector& x) {
      Vector out(1);
      out(0) = field.getSignedDistance(Point2(x(0), x(1)));
      return out;
    };
    CHECK_NEAR(Matrix(g.transpose()), clamp_test::centralDifference(f, Vector(p), 1e-6), 1e-7);
    const clamp::SDFQuery2 q = field.query(p);
    CHECK(q.in_range && q.distance == d && q.gradient == g);
  }

  CHECK(std::abs(field.getSignedDistance(Point2(3.5, -1.0)) - nodeValue(5, 2)) < 1e-12);

  {
    const Point2 outside(2.3, -2.5);
    CHECK(clamp_test::throwsWith([&] { field.getSignedDistance(outside); }, "out of range"));
    const clamp::SDFQuery2 q = field.query(outside);
    Vector2 g_face;
    const double d_face = field.getSignedDistance(Point2(2.3, -2.0), g_face);
    CHECK(!q.in_range && q.distance == d_face && q.gradient(0) == g_face(0) &&
          q.gradient(1) == 0.0);
  }

  {
    CHECK(clamp_test::throwsWith(
        [&] { PlanarSDF(Point2(0, 0), 0.0, 2, 2, std::vector<double>(4)); }, "cell size"));
    CHECK(clamp_test::throwsWith(
        [&] { PlanarSDF(Point2(0, 0), 0.1, 3, 2, std::vector<double>(4)); }, "values for a grid"));
    std::vector<double> v(4, 1.0);
    v[3] = INFINITY;
    CHECK(clamp_test::throwsWith([&] { PlanarSDF(Point2(0, 0), 0.1, 2, 2, v); }, "not finite"));
  }

  {
    const std::string path = "testPlanarSDF.sdf";
    writeFieldFile(path, field);
    const auto loaded = clamp::loadPlanarSDF(path);
    CHECK(loaded->data() == field.data() && loaded->origin() == field.origin());
    CHECK(clamp_test::throwsWith([&] { clamp::loadSignedDistanceField(path); }, "expected a 3D"));
    std::remove(path.c_str());
  }

  return clamp_test::finish("testPlanarSDF");
}
