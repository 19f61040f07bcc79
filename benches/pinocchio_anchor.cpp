// The Pinocchio C++ anchor of benches/bench_scaling.py: what one RK4 step of a robot holding
// its tip on a plane evaluates, through Pinocchio's own calls, timed in C++.
//
//   pinocchio_anchor URDF TIP STEPS REPEAT q0_1 ... q0_n
//
// Per step, four stages, each: the joint-space inertia (crba), the tip's Jacobian, its J'q'
// (forward kinematics with zero acceleration, the frame's classical acceleration) and a dense
// LU solve of the n x n system [D W, -J_z^T] (nu', lambda); three of them the bias C q' + G
// (nonLinearEffects), the fourth the Coriolis matrix and the gravity apart (what the law
// reads). Prints the median over REPEAT passes of the time per step, in microseconds.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace pin = pinocchio;

struct Stage {
  const pin::Model &model;
  pin::Data data;
  pin::FrameIndex tip;
  Eigen::MatrixXd jac, system;
  Eigen::VectorXd bias, rhs;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;

  Stage(const pin::Model &m, pin::FrameIndex f)
      : model(m), data(m), tip(f), jac(6, m.nv), system(m.nv, m.nv), bias(m.nv), rhs(m.nv),
        lu(m.nv) {
    jac.setZero();
  }

  // The rates of (q, q') under tau, the tip's height held; `full` evaluates C and G apart.
  Eigen::VectorXd accel(const Eigen::VectorXd &q, const Eigen::VectorXd &v,
                        const Eigen::VectorXd &tau, bool full) {
    const int n = model.nv;
    pin::crba(model, data, q);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    if (full) {
      pin::computeCoriolisMatrix(model, data, q, v);
      pin::computeGeneralizedGravity(model, data, q);
      bias.noalias() = data.C * v;
      bias += data.g;
    } else {
      bias = pin::nonLinearEffects(model, data, q, v);
    }
    pin::computeFrameJacobian(model, data, q, tip, pin::LOCAL_WORLD_ALIGNED, jac);
    pin::forwardKinematics(model, data, q, v, Eigen::VectorXd::Zero(n));
    const double jdot_v = pin::getFrameClassicalAcceleration(model, data, tip,
                                                             pin::LOCAL_WORLD_ALIGNED)
                              .linear()[2];
    // the dependent joint: the last one (W = [I; A], A the row -J_z,t / J_z,k)
    const int k = n - 1;
    const double jk = jac(2, k);
    system.leftCols(k) = data.M.leftCols(k);
    for (int c = 0; c < k; ++c) system.col(c) -= data.M.col(k) * (jac(2, c) / jk);
    system.col(k) = -jac.row(2).transpose();
    rhs = tau - bias + data.M.col(k) * (jdot_v / jk);
    lu.compute(system);
    Eigen::VectorXd x = lu.solve(rhs);
    Eigen::VectorXd a(n);
    a.head(k) = x.head(k);
    a[k] = -(jac.row(2).head(k).dot(x.head(k)) + jdot_v) / jk;
    return a;
  }
};

int main(int argc, char **argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s URDF TIP STEPS REPEAT q0...\n", argv[0]);
    return 2;
  }
  pin::Model model;
  pin::urdf::buildModel(argv[1], model);
  const pin::FrameIndex tip = model.getFrameId(argv[2]);
  const int steps = std::atoi(argv[3]), repeat = std::atoi(argv[4]);
  const int n = model.nv;
  if (argc - 5 != model.nq || model.nq != n) {
    std::fprintf(stderr, "%d joints in the model, %d given\n", model.nq, argc - 5);
    return 2;
  }
  Eigen::VectorXd q0(n);
  for (int i = 0; i < n; ++i) q0[i] = std::atof(argv[5 + i]);
  Stage stage(model, tip);
  const double dt = 1e-4;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  std::vector<double> passes;
  double check = 0.0;
  for (int pass = 0; pass <= repeat; ++pass) {
    Eigen::VectorXd q = q0, v = Eigen::VectorXd::Zero(n);
    auto start = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) {
      Eigen::VectorXd a1 = stage.accel(q, v, tau, true);
      Eigen::VectorXd v2 = v + dt / 2 * a1;
      Eigen::VectorXd a2 = stage.accel(q + dt / 2 * v, v2, tau, false);
      Eigen::VectorXd v3 = v + dt / 2 * a2;
      Eigen::VectorXd a3 = stage.accel(q + dt / 2 * v2, v3, tau, false);
      Eigen::VectorXd v4 = v + dt * a3;
      Eigen::VectorXd a4 = stage.accel(q + dt * v3, v4, tau, false);
      q += dt / 6 * (v + 2 * v2 + 2 * v3 + v4);
      v += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
    auto stop = std::chrono::steady_clock::now();
    check += q.sum();
    if (pass > 0)  // the first pass warms the caches
      passes.push_back(std::chrono::duration<double, std::micro>(stop - start).count() / steps);
  }
  std::sort(passes.begin(), passes.end());
  std::printf("%.4f %.6g\n", passes[passes.size() / 2], check);
  return 0;
}
