#include "formsim/runner/settings.hpp"

#include <algorithm>
#include <cmath>

namespace formsim::runner {

sim::SurfaceMaterial ToMaterial(const scenario::SurfaceSpec& s) { return {s.lateral, s.rolling, s.spinning, s.restitution}; }

sim::PhysicsSettings ToPhysics(const scenario::PhysicsSpec& p) {
  sim::PhysicsSettings s;
  s.dt = p.dt;
  s.gravity = Eigen::Vector3d(p.gravity[0], p.gravity[1], p.gravity[2]);
  s.solver = p.solver == scenario::PhysicsSolver::kPgs ? sim::SolverKind::kPgs : sim::SolverKind::kMlcpDantzig;
  s.solver_iterations = p.solver_iterations;
  s.global_cfm = p.global_cfm;
  s.erp = p.erp;
  s.contact_breaking_threshold = p.contact_breaking_threshold;
  s.warm_starting = p.warm_starting;
  s.max_joint_speed = p.max_joint_speed;
  s.sphere_wheels = p.sphere_wheels;
  s.tip_angle = p.tip_angle;
  return s;
}

sim::RobotSurfaces ToSurfaces(const scenario::RobotSpec& r) {
  sim::RobotSurfaces s;
  s.wheel = ToMaterial(r.wheel_surface);
  s.caster = ToMaterial(r.caster_surface);
  s.body = ToMaterial(r.body_surface);
  for (const auto& [link, o] : r.link_surfaces) s.per_link[link] = {o.lateral, o.rolling, o.spinning, o.restitution};
  return s;
}

sim::SensorDef ToSensorDef(const scenario::SensorSpec& s) {
  sim::SensorDef d;
  d.odometry_rate_hz = s.odometry_rate;
  d.encoder.ticks_per_rev = s.encoder_ticks_per_rev;
  d.encoder.noise_ticks = s.encoder_noise_ticks;
  d.gyro.enabled = s.gyro;
  d.gyro.noise_density = s.gyro_noise_density;
  d.gyro.bias_rw_density = s.gyro_bias_walk;
  d.gyro.initial_bias = s.gyro_initial_bias;
  d.gyro.initial_bias_std = s.gyro_initial_bias_std;
  d.fix.enabled = s.fixes;
  d.fix.rate_hz = s.fix_rate;
  d.fix.pos_std = s.fix_position_noise;
  d.fix.has_heading = s.fix_heading;
  d.fix.yaw_std = s.fix_heading_noise;
  d.fix.latency = s.fix_latency;
  for (const auto& o : s.fix_outages) d.fix.outages.push_back({o[0], o[1]});
  return d;
}

estimation::EkfConfig ToEkfConfig(const scenario::SensorSpec& s, const sim::DriveModel& drive) {
  estimation::EkfConfig c;
  c.wheel_radius = drive.wheel_radius;
  c.track = drive.track;
  c.encoder_ticks_per_rev = s.encoder_ticks_per_rev;
  c.encoder_noise_ticks = s.encoder_noise_ticks;
  c.wheel_slip_var_per_m = s.wheel_slip_var_per_m;
  c.use_gyro = s.gyro;
  c.gyro_noise_density = s.gyro_noise_density;
  c.gyro_bias_rw_density = s.gyro_bias_walk;
  c.initial_bias_std = std::max(s.gyro_initial_bias_std, std::abs(s.gyro_initial_bias));
  return c;
}

}  // namespace formsim::runner
