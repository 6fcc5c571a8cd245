#include "formsim/control/model.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace formsim::control {

double ReferenceSpeed(double radius, double omega_r) { return std::abs(omega_r) * radius; }

ContinuousModel ErrorModel(double radius, double omega_r) { return ErrorModelAt(ReferenceSpeed(radius, omega_r), omega_r); }

ContinuousModel ErrorModelAt(double v_r, double omega_r) {
  ContinuousModel m;
  const double kv = omega_r;  // k_p v_r with signed curvature k_p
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

void BuildPrediction(std::span<const DiscreteModel> steps, int M, Tail tail, Prediction& out,
                     std::vector<Eigen::Matrix3d>& phi) {
  const int P = static_cast<int>(steps.size());
  out.A_tilde.resize(3 * P, 3);
  out.B_tilde.resize(3 * P, 2 * M);
  out.B_tilde.setZero();
  phi.resize(static_cast<std::size_t>(P));
  // After row r, phi[m] = A_r ... A_{m+1} (phi[r] = I), each built by multiplying on the left as the constant
  // builder's powers A^l = A A^{l-1} are, so that the two agree bit for bit on a constant model.
  Eigen::Matrix3d acc = Eigen::Matrix3d::Identity();  // A_r ... A_0
  for (int r = 0; r < P; ++r) {
    const Eigen::Matrix3d& A = steps[static_cast<std::size_t>(r)].A;
    for (int m = 0; m < r; ++m) phi[static_cast<std::size_t>(m)] = A * phi[static_cast<std::size_t>(m)];
    phi[static_cast<std::size_t>(r)].setIdentity();
    acc = A * acc;
    out.A_tilde.block<3, 3>(3 * r, 0) = acc;
    for (int c = 0; c < M && c <= r; ++c) {
      Matrix32 blk;
      if (c == M - 1 && tail == Tail::kHold) {
        blk.setZero();
        for (int l = 0; l <= r - c; ++l) blk += phi[static_cast<std::size_t>(r - l)] * steps[static_cast<std::size_t>(r - l)].B;
      } else {
        blk = phi[static_cast<std::size_t>(c)] * steps[static_cast<std::size_t>(c)].B;
      }
      out.B_tilde.block<3, 2>(3 * r, 2 * c) = blk;
    }
  }
}

}  // namespace formsim::control
