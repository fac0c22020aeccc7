// GPMP2's WAM example as a GPMP2 C++ user writes it, built against clamp's installed package:
// the only changes from a GPMP2 program are the include paths (<clamp/…> for <gpmp2/…>) and the
// namespace (clamp for gpmp2). The desk's field comes from clamp's C++ port of GPMP2's
// generate3Ddataset + signedDistanceField3D (GPMP2 itself has them only in MATLAB).
//
// Prints the initial graph error (GPMP2's BatchTrajOptimize3DArm reports 12,697,459.09), the
// error after GPMP2's LM loop (λ₀ = 100) and the collision cost, and exits non-zero if the
// numbers are not GPMP2's.
#include <clamp/kinematics/ArmModel.h>
#include <clamp/obstacle/Datasets.h>
#include <clamp/obstacle/SignedDistanceField.h>
#include <clamp/planner/BatchTrajOptimizer.h>
#include <clamp/planner/TrajOptimizerSetting.h>
#include <clamp/planner/TrajUtils.h>

#include <gtsam/inference/Symbol.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

using namespace clamp;  // a GPMP2 program says `using namespace gpmp2;`
using namespace gtsam;

namespace {

// GPMP2's generateArm('WAMArm'): standard DH rows and 16 body spheres.
ArmModel generateWAMArm() {
  Vector a(7), alpha(7), d(7);
  a << 0, 0, 0.045, -0.045, 0, 0, 0;
  alpha << -M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, 0;
  d << 0, 0, 0.55, 0, 0.3, 0, 0.06;
  const Arm abs_arm(7, a, alpha, d, Pose3(Rot3(), Point3(0, 0, 0)), Vector::Zero(7));

  BodySphereVector spheres;
  spheres.push_back(BodySphere(0, 0.15, Point3(0, 0, 0)));
  for (double z : {0.2, 0.3, 0.4, 0.5}) spheres.push_back(BodySphere(1, 0.06, Point3(0, 0, z)));
  spheres.push_back(BodySphere(2, 0.06, Point3(0, 0, 0)));
  for (double z : {0.1, 0.2, 0.3}) spheres.push_back(BodySphere(3, 0.06, Point3(0, 0, z)));
  spheres.push_back(BodySphere(5, 0.06, Point3(0, 0, 0.1)));
  spheres.push_back(BodySphere(6, 0.04, Point3(0.1, -0.025, 0.08)));
  spheres.push_back(BodySphere(6, 0.04, Point3(0.1, 0.025, 0.08)));
  spheres.push_back(BodySphere(6, 0.04, Point3(-0.1, 0, 0.08)));
  spheres.push_back(BodySphere(6, 0.04, Point3(0.15, -0.025, 0.13)));
  spheres.push_back(BodySphere(6, 0.04, Point3(0.15, 0.025, 0.13)));
  spheres.push_back(BodySphere(6, 0.04, Point3(-0.15, 0, 0.13)));
  return ArmModel(abs_arm, spheres);
}

// `value` agrees with GPMP2's published `expected` to the `decimals` GPMP2 printed.
bool report(const char* what, double value, double expected, int decimals) {
  const double unit = std::pow(10.0, -decimals);
  const bool ok = std::fabs(value - expected) <= 0.5 * unit;
  std::printf("%-22s %.*f (GPMP2: %.*f)%s\n", what, decimals, value, decimals, expected,
              ok ? "" : "  <-- differs");
  return ok;
}

}  // namespace

int main() {
  try {
    // The desk: GPMP2's WAMDeskDataset, 300³ cells of 1 cm, and its field filled one z layer at
    // a time as GPMP2's examples do (datasetSDF(dataset) does the same in one call).
    const Dataset3D dataset = generate3Ddataset("WAMDeskDataset");
    const std::vector<double> field = signedDistanceField3D(dataset.map, dataset.cols,
                                                            dataset.rows, dataset.z,
                                                            dataset.cell_size);
    const Point3 origin(dataset.origin_x, dataset.origin_y, dataset.origin_z);
    auto sdf = std::make_shared<SignedDistanceField>(origin, dataset.cell_size, dataset.rows,
                                                     dataset.cols, dataset.z);
    for (size_t z = 0; z < dataset.z; ++z) {
      Matrix layer(dataset.rows, dataset.cols);  // row = y, column = x
      for (size_t y = 0; y < dataset.rows; ++y)
        for (size_t x = 0; x < dataset.cols; ++x)
          layer(y, x) = field[x + dataset.cols * (y + dataset.rows * z)];
      sdf->initFieldData(z, layer);
    }

    const ArmModel arm = generateWAMArm();
    Vector start_conf(7), end_conf(7);
    start_conf << -0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2;
    end_conf << 0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55;
    const Vector start_vel = Vector::Zero(7), end_vel = Vector::Zero(7);

    TrajOptimizerSetting setting(7);
    setting.set_total_step(10);
    setting.set_total_time(2.0);
    setting.set_epsilon(0.2);
    setting.set_cost_sigma(0.02);
    setting.set_obs_check_inter(9);
    setting.set_conf_prior_model(1e-4);
    setting.set_vel_prior_model(1e-4);
    setting.set_Qc_model(Matrix::Identity(7, 7));
    setting.setLM();

    const Values init_values = initArmTrajStraightLine(start_conf, end_conf, 10);
    const Values result = BatchTrajOptimize3DArm(arm, *sdf, start_conf, start_vel, end_conf,
                                                 end_vel, init_values, setting);

    // GPMP2 prints the graph's errors with setting.setVerbosityError(); here they are computed
    // on the same graph, so that they can be checked.
    const NonlinearFactorGraph graph =
        BatchTrajGraph3DArm(arm, *sdf, start_conf, start_vel, end_conf, end_vel, setting);
    bool ok = report("initial graph error", graph.error(init_values), 12697459.09, 2);
    ok &= report("final graph error", graph.error(result), 1808.356641, 6);
    std::printf("%-22s %.6f m (ε = 0)\n", "collision cost",
                CollisionCost3DArm(arm, *sdf, result, setting));
    const Vector last = result.at<Vector>(Symbol('x', 10));
    std::printf("%-22s %.3g rad from the goal\n", "x10", (last - end_conf).cwiseAbs().maxCoeff());
    if (!ok) {
      std::fprintf(stderr, "wam_planner: the numbers are not GPMP2's\n");
      return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wam_planner: %s\n", e.what());
    return EXIT_FAILURE;
  }
}
