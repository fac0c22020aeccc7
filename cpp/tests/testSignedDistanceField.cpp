// SignedDistanceField: GPMP2's conventions, trilinear values, analytic gradients against central
// differences, out-of-range behaviour of both query kinds, validation and file readers.
#include "check.h"

#include <clamp/obstacle/PlanarSDF.h>
#include <clamp/obstacle/SignedDistanceField.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

using clamp::SDFQueryOutOfRange;
using clamp::SignedDistanceField;
using gtsam::Matrix;
using gtsam::Point3;
using gtsam::Vector;
using gtsam::Vector3;

namespace {

// A 5 x 4 x 3 field (x, y, z) whose node values are a smooth non-linear function of the node.
double nodeValue(size_t x, size_t y, size_t z) {
  return 0.1 * x - 0.07 * y + 0.05 * z + 0.013 * x * y - 0.02 * y * z + 0.004 * x * x;
}

SignedDistanceField makeField() {
  std::vector<Matrix> layers;
  for (size_t z = 0; z < 3; ++z) {
    Matrix m(4, 5);
    for (size_t y = 0; y < 4; ++y)
      for (size_t x = 0; x < 5; ++x) m(y, x) = nodeValue(x, y, z);
    layers.push_back(m);
  }
  return SignedDistanceField(Point3(-0.2, -0.1, 0.3), 0.1, layers);
}

// Trilinear interpolation written out independently of the class.
double trilinear(const Point3& p) {
  const double fx = (p.x() + 0.2) / 0.1, fy = (p.y() + 0.1) / 0.1, fz = (p.z() - 0.3) / 0.1;
  const size_t x0 = std::min<size_t>(static_cast<size_t>(fx), 3);
  const size_t y0 = std::min<size_t>(static_cast<size_t>(fy), 2);
  const size_t z0 = std::min<size_t>(static_cast<size_t>(fz), 1);
  const double ax = fx - x0, ay = fy - y0, az = fz - z0;
  double v = 0;
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy)
      for (int dz = 0; dz < 2; ++dz)
        v += (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay) * (dz ? az : 1 - az) *
             nodeValue(x0 + dx, y0 + dy, z0 + dz);
  return v;
}

void writeU64(std::ofstream& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.put(static_cast<char>((v >> (8 * i)) & 0xff));
}
void writeF64(std::ofstream& out, double d) {
  uint64_t bits;
  std::memcpy(&bits, &d, 8);
  writeU64(out, bits);
}

void writeFieldFile(const std::string& path, const SignedDistanceField& f, size_t drop_bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write("CLAMPSDF", 8);
  const uint32_t version = 1, dim = 3;
  for (int i = 0; i < 4; ++i) out.put(static_cast<char>((version >> (8 * i)) & 0xff));
  for (int i = 0; i < 4; ++i) out.put(static_cast<char>((dim >> (8 * i)) & 0xff));
  writeU64(out, f.x_count());
  writeU64(out, f.y_count());
  writeU64(out, f.z_count());
  writeF64(out, f.origin().x());
  writeF64(out, f.origin().y());
  writeF64(out, f.origin().z());
  writeF64(out, f.cell_size());
  const size_t n = f.data().size() - drop_bytes / 8;
  for (size_t i = 0; i < n; ++i) writeF64(out, f.data()[i]);
}

}  // namespace

int main() {
  const SignedDistanceField field = makeField();

  // Counts and GPMP2's index convention (row = y, col = x).
  CHECK(field.x_count() == 5 && field.y_count() == 4 && field.z_count() == 3);
  CHECK(std::abs(field.cell_size() - 0.1) < 1e-15);
  {
    const auto idx = field.convertPoint3toCell(Point3(0.0, 0.1, 0.4));
    CHECK(std::abs(std::get<0>(idx) - 2.0) < 1e-12);  // row = y
    CHECK(std::abs(std::get<1>(idx) - 2.0) < 1e-12);  // col = x
    CHECK(std::abs(std::get<2>(idx) - 1.0) < 1e-12);
    CHECK(std::abs(field.signed_distance(idx) - nodeValue(2, 2, 1)) < 1e-12);
    const Point3 back = field.convertCelltoPoint3(SignedDistanceField::float_index(1.0, 3.0, 2.0));
    CHECK_NEAR(Vector(back), Vector(Point3(0.1, 0.0, 0.5)), 1e-12);
    CHECK(field.signed_distance(1, 3, 2) == nodeValue(3, 1, 2));
  }

  // Flat and layered constructors hold the same values; raw_data gives the layers back.
  {
    std::vector<double> flat;
    for (size_t z = 0; z < 3; ++z)
      for (size_t y = 0; y < 4; ++y)
        for (size_t x = 0; x < 5; ++x) flat.push_back(nodeValue(x, y, z));
    const SignedDistanceField f2(Point3(-0.2, -0.1, 0.3), 0.1, 5, 4, 3, flat);
    CHECK(f2.data() == field.data());
    const auto layers = field.raw_data();
    CHECK(layers.size() == 3 && layers[2](3, 4) == nodeValue(4, 3, 2));
  }

  // Values are trilinear; gradients match central differences away from cell faces.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.2, 0.2), uy(-0.1, 0.2), uz(0.3, 0.5);
  int tested = 0;
  while (tested < 200) {
    const Point3 p(ux(rng), uy(rng), uz(rng));
    const double h = 1e-6;
    bool near_face = false;
    for (double t : {(p.x() + 0.2) / 0.1, (p.y() + 0.1) / 0.1, (p.z() - 0.3) / 0.1})
      if (std::abs(t - std::round(t)) < 1e-4) near_face = true;
    if (near_face) continue;
    ++tested;
    Vector3 g;
    const double d = field.getSignedDistance(p, g);
    CHECK(std::abs(d - trilinear(p)) < 1e-12);
    CHECK(std::abs(d - field.getSignedDistance(p)) == 0.0);
    const auto f = [&](const Vector& x) {
      Vector out(1);
      out(0) = field.getSignedDistance(Point3(x(0), x(1), x(2)));
      return out;
    };
    const Matrix num = clamp_test::centralDifference(f, Vector(p), h);
    CHECK_NEAR(Matrix(g.transpose()), num, 1e-7);
    const clamp::SDFQuery3 q = field.query(p);
    CHECK(q.in_range && q.distance == d && q.gradient == g);
  }

  // The upper faces are inside and use the last cell (exact node values there).
  {
    const Point3 corner(0.2, 0.2, 0.5);
    CHECK(field.contains(corner));
    CHECK(std::abs(field.getSignedDistance(corner) - nodeValue(4, 3, 2)) < 1e-12);
  }

  // Out of range: the GPMP2 query throws SDFQueryOutOfRange, query() reports it.
  {
    const Point3 outside(0.5, 0.05, 0.42);
    CHECK(!field.contains(outside));
    CHECK(clamp_test::throwsWith([&] { field.getSignedDistance(outside); }, "out of range"));
    bool caught = false;
    try {
      Vector3 g;
      field.getSignedDistance(outside, g);
    } catch (const SDFQueryOutOfRange&) {
      caught = true;
    }
    CHECK(caught);
    const clamp::SDFQuery3 q = field.query(outside);
    CHECK(!q.in_range);
    Vector3 g_face;
    const double d_face = field.getSignedDistance(Point3(0.2, 0.05, 0.42), g_face);
    CHECK(q.distance == d_face);
    CHECK(q.gradient(0) == 0.0 && q.gradient(1) == g_face(1) && q.gradient(2) == g_face(2));
    const clamp::SDFQuery3 qn = field.query(Point3(std::nan(""), 0.05, 0.42));
    CHECK(!qn.in_range && std::isfinite(qn.distance));
    CHECK(!field.contains(Point3(std::nan(""), 0.0, 0.4)));
  }

  // Invalid construction is refused with a message that names the problem.
  {
    std::vector<double> v(5 * 4 * 3, 0.0);
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(0, 0, 0), 0.0, 5, 4, 3, v); }, "cell size"));
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(0, 0, 0), -0.1, 5, 4, 3, v); }, "cell size"));
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(0, 0, 0), 0.1, 5, 4, 2, v); }, "values for a grid"));
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(0, 0, 0), 0.1, 1, 60, 1, std::vector<double>(60)); },
        "at least 2"));
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(std::nan(""), 0, 0), 0.1, 5, 4, 3, v); }, "origin"));
    v[17] = std::nan("");
    CHECK(clamp_test::throwsWith(
        [&] { SignedDistanceField(Point3(0, 0, 0), 0.1, 5, 4, 3, v); }, "flat index 17"));
  }

  // clamp's binary field file: read back bit-exact; truncated or foreign files are refused.
  {
    const std::string path = "testSignedDistanceField.sdf";
    writeFieldFile(path, field, 0);
    const auto loaded = clamp::loadSignedDistanceField(path);
    CHECK(loaded->data() == field.data());
    CHECK(loaded->origin() == field.origin() && loaded->cell_size() == field.cell_size());
    CHECK(clamp_test::throwsWith([&] { clamp::loadPlanarSDF(path); }, "expected a 2D"));
    writeFieldFile(path, field, 8);
    CHECK(clamp_test::throwsWith([&] { clamp::loadSignedDistanceField(path); }, "expected"));
    {
      std::ofstream out(path, std::ios::binary);
      out << "not a field at all, but long enough to hold a header of seventy-two bytes......";
    }
    CHECK(clamp_test::throwsWith([&] { clamp::loadSignedDistanceField(path); }, "CLAMPSDF"));
    CHECK(clamp_test::throwsWith([&] { clamp::loadSignedDistanceField("no/such/file.sdf"); },
                                 "cannot open"));
    std::remove(path.c_str());
  }

  // GPMP2's .vol.head / .vol.data: x outermost, z innermost in the data file.
  {
    const std::string prefix = "testSignedDistanceField_vol";
    {
      std::ofstream head(prefix + ".vol.head");
      head << "5 4 3\n-0.2 -0.1 0.3\n0.1\n";
      std::ofstream data(prefix + ".vol.data");
      data.precision(17);
      for (size_t x = 0; x < 5; ++x)
        for (size_t y = 0; y < 4; ++y)
          for (size_t z = 0; z < 3; ++z) data << nodeValue(x, y, z) << "\n";
    }
    const auto vol = clamp::readSDFvolfile(prefix);
    CHECK(vol->x_count() == 5 && vol->y_count() == 4 && vol->z_count() == 3);
    CHECK_NEAR(Matrix(Vector(vol->origin())), Matrix(Vector(field.origin())), 0.0);
    for (size_t i = 0; i < field.data().size(); ++i)
      CHECK(std::abs(vol->data()[i] - field.data()[i]) < 1e-15);
    {
      std::ofstream data(prefix + ".vol.data");
      data << "1 2 3\n";
    }
    CHECK(clamp_test::throwsWith([&] { clamp::readSDFvolfile(prefix); }, "missing"));
    {
      std::ofstream head(prefix + ".vol.head");
      head << "5 -4 3\n0 0 0\n0.1\n";
    }
    CHECK(clamp_test::throwsWith([&] { clamp::readSDFvolfile(prefix); }, "grid"));
    std::remove((prefix + ".vol.head").c_str());
    std::remove((prefix + ".vol.data").c_str());
  }

  return clamp_test::finish("testSignedDistanceField");
}
