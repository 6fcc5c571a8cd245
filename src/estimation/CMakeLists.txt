# Module 'estimation': what a robot believes (EKF, ground truth). No Bullet, no sim headers.
formsim_add_module(estimation
  SOURCES ekf.cpp ground_truth.cpp
  PUBLIC_DEPS formsim::core Eigen3::Eigen)
