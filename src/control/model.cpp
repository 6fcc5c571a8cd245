#include "formsim/control/model.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace formsim::control {

double ReferenceSpeed(double radius, double omega_r) { return std::abs(omega_r) * radius; }

ContinuousModel ErrorModel(double radius, double omega_r) {
  ContinuousModel m;
  const double v_r = ReferenceSpeed(radius, omega_r);
  const double kv = omega_r;  // k_p v_r with signed curvature k_p = sign(omega_r) / R_i
  m.Ap << 0.0, kv, 0.0,  //
      -kv, 0.0, v_r,     //
      0.0, 0.0, 0.0;
  m.Bp << 1.0, 0.0,  //
      0.0, 0.0,      //
      0.0, 1.0;
  return m;
}

DiscreteModel Discretize(const ContinuousModel& m, double T) {
  Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
  aug.topLeftCorner<3, 3>() = m.Ap * T;
  aug.topRightCorner<3, 2>() = m.Bp * T;
  const Eigen::Matrix<double, 5, 5> e = aug.exp();
  DiscreteModel d;
  d.A = e.topLeftCorner<3, 3>();
  d.B = e.topRightCorner<3, 2>();
  return d;
}

Prediction BuildPrediction(const DiscreteModel& m, int P, int M, Tail tail) {
  Prediction pr;
  pr.A_tilde.resize(3 * P, 3);
  pr.B_tilde = Eigen::MatrixXd::Zero(3 * P, 2 * M);
  // powers[l] = A^l, l = 0..P
  std::vector<Eigen::Matrix3d> powers(static_cast<std::size_t>(P) + 1);
  powers[0] = Eigen::Matrix3d::Identity();
  for (int l = 1; l <= P; ++l) powers[l] = m.A * powers[l - 1];
  for (int r = 0; r < P; ++r) {
    pr.A_tilde.block<3, 3>(3 * r, 0) = powers[r + 1];
    for (int c = 0; c < M && c <= r; ++c) {
      Matrix32 blk;
      if (c == M - 1 && tail == Tail::kHold) {
        blk.setZero();
        for (int l = 0; l <= r - c; ++l) blk += powers[l] * m.B;
      } else {
        blk = powers[r - c] * m.B;
      }
      pr.B_tilde.block<3, 2>(3 * r, 2 * c) = blk;
    }
  }
  return pr;
}

}  // namespace formsim::control
