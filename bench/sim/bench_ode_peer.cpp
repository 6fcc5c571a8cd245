// Peer comparison (not a test, not needed to build formsim): the bare physics step per robot of formsim's
// Bullet world (PhysicsWorld::StepEngineOnly) against ODE's exact stepper (dWorldStep) on the same
// workload, measured in one run, interleaved in rounds so that the machine's load hits both alike.
// Workload: formsim_diffbot's geometry and masses (5.5 kg chassis box 0.30 x 0.25 x 0.10 m with two
// 0.02 m caster spheres, two 0.3 kg sphere wheels r 0.05 m on hinges 0.30 m apart, velocity motors of 2 N*m),
// N robots 3 m apart on a grid, each on its own 1 m circle at 1.5 m/s, dt 1/240 s, past spin-up.
//   ./build/bench/sim/bench_ode_peer [--rounds R] N...
#include <ode/ode.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "formsim/sim/diff_drive.hpp"
#include "formsim/sim/physics_world.hpp"
#include "formsim/sim/urdf_loader.hpp"
#include "bench_timing.hpp"

namespace {

using namespace formsim;

constexpr double kDt = 1.0 / 240.0;
constexpr double kWheelRadius = 0.05, kTrack = 0.30, kMaxTorque = 2.0;
constexpr double kV = 1.5, kOmega = 1.5;  // 1 m circle

using bench::CpuSeconds;
using bench::Median;

// One ODE world of N diff-drive robots on a plane.
class OdeWorld {
 public:
  explicit OdeWorld(int n) {
    world_ = dWorldCreate();
    space_ = dHashSpaceCreate(nullptr);
    contacts_ = dJointGroupCreate(0);
    dWorldSetGravity(world_, 0, 0, -9.81);
    dWorldSetERP(world_, 0.2);
    dWorldSetCFM(world_, 1e-6);
    ground_ = dCreatePlane(space_, 0, 0, 1, 0);
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) AddRobot(3.0 * (i % side), 3.0 * (i / side));
  }
  ~OdeWorld() {
    dJointGroupDestroy(contacts_);
    dSpaceDestroy(space_);
    dWorldDestroy(world_);
  }
  void Step() {
    dSpaceCollide(space_, this, &OdeWorld::Near);
    dWorldStep(world_, kDt);
    dJointGroupEmpty(contacts_);
  }
  // Forward speed of robot 0's chassis [m/s] (a sanity check on the model).
  double Speed0() const {
    const dReal* v = dBodyGetLinearVel(chassis_[0]);
    return std::hypot(v[0], v[1]);
  }

 private:
  static double Friction(dGeomID g) { return *static_cast<const double*>(dGeomGetData(g)); }
  static void Near(void* data, dGeomID a, dGeomID b) {
    auto* self = static_cast<OdeWorld*>(data);
    const dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (ba && bb && (ba == bb || dAreConnected(ba, bb))) return;
    if (ba && bb && dBodyGetData(ba) == dBodyGetData(bb)) return;  // parts of one robot
    dContact c[4];
    const int k = dCollide(a, b, 4, &c[0].geom, sizeof(dContact));
    for (int i = 0; i < k; ++i) {
      c[i].surface.mode = dContactApprox1 | dContactSoftCFM;
      c[i].surface.mu = Friction(a) * Friction(b);
      c[i].surface.soft_cfm = 1e-6;
      const dJointID j = dJointCreateContact(self->world_, self->contacts_, &c[i]);
      dJointAttach(j, ba, bb);
    }
  }
  void AddRobot(double x, double y) {
    const auto tag = reinterpret_cast<void*>(static_cast<std::intptr_t>(chassis_.size() + 1));
    dMass m;
    dBodyID chassis = dBodyCreate(world_);
    dMassSetBoxTotal(&m, 5.5, 0.30, 0.25, 0.10);
    dBodySetMass(chassis, &m);
    dBodySetPosition(chassis, x, y, 0.08);
    dBodySetData(chassis, tag);
    dGeomID box = dCreateBox(space_, 0.30, 0.25, 0.10);
    dGeomSetBody(box, chassis);
    dGeomSetData(box, const_cast<double*>(&kBody));
    for (double cx : {0.12, -0.12}) {
      dGeomID caster = dCreateSphere(space_, 0.02);
      dGeomSetBody(caster, chassis);
      dGeomSetOffsetPosition(caster, cx, 0, 0.02 - 0.08);
      dGeomSetData(caster, const_cast<double*>(&kCaster));
    }
    for (double side : {1.0, -1.0}) {
      dBodyID wheel = dBodyCreate(world_);
      dMassSetSphereTotal(&m, 0.3, kWheelRadius);
      dBodySetMass(wheel, &m);
      dBodySetPosition(wheel, x, y + 0.5 * kTrack * side, kWheelRadius);
      dBodySetData(wheel, tag);
      dGeomID g = dCreateSphere(space_, kWheelRadius);
      dGeomSetBody(g, wheel);
      dGeomSetData(g, const_cast<double*>(&kWheel));
      dJointID hinge = dJointCreateHinge(world_, nullptr);
      dJointAttach(hinge, chassis, wheel);
      dJointSetHingeAnchor(hinge, x, y + 0.5 * kTrack * side, kWheelRadius);
      dJointSetHingeAxis(hinge, 0, 1, 0);
      const double speed = (kV - side * kOmega * 0.5 * kTrack) / kWheelRadius;  // left (side +1) is inner
      dJointSetHingeParam(hinge, dParamVel, speed);  // about +y: rolling towards +x
      dJointSetHingeParam(hinge, dParamFMax, kMaxTorque);
    }
    chassis_.push_back(chassis);
  }
  static constexpr double kBody = 0.5, kCaster = 0.01, kWheel = 1.0, kGround = 1.0;
  dWorldID world_;
  dSpaceID space_;
  dJointGroupID contacts_;
  dGeomID ground_;
  std::vector<dBodyID> chassis_;

 public:
  void TagGround() { dGeomSetData(ground_, const_cast<double*>(&kGround)); }
};

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  std::vector<int> ns;
  const char* usage = "bench_ode_peer [--rounds R] N...";
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--rounds") && a + 1 < argc) rounds = bench::IntArg("--rounds", argv[++a], 1, 1000, usage);
    else ns.push_back(bench::IntArg("N (robots)", argv[a], 1, 100000, usage));
  }
  if (ns.empty()) ns = {10, 100, 300};
  dInitODE();
  const sim::RobotModel model = sim::LoadRobotModel(std::string(FORMSIM_SOURCE_DIR) + "/models/formsim_diffbot.urdf");
  const auto targets = sim::TwistToWheelTargets(model.drive, {kV, kOmega});
  std::vector<std::unique_ptr<sim::PhysicsWorld>> bullet;
  std::vector<std::unique_ptr<OdeWorld>> ode;
  for (int n : ns) {
    auto w = std::make_unique<sim::PhysicsWorld>(sim::PhysicsSettings{}, sim::GroundSettings{});
    const int side = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) w->SetWheelCommands(w->AddRobot(model, {3.0 * (i % side), 3.0 * (i / side), 0.0}, {}), targets.speeds);
    auto o = std::make_unique<OdeWorld>(n);
    o->TagGround();
    for (int k = 0; k < 480; ++k) {  // 2 s: past spin-up
      w->Step();
      o->Step();
    }
    std::printf("N=%d after 2 s: speed bullet %.3f m/s, ode %.3f m/s (commanded %.1f)\n", n, w->State(0).twist.v, o->Speed0(), kV);
    bullet.push_back(std::move(w));
    ode.push_back(std::move(o));
  }
  constexpr double kRobotStepsPerBlock = 20000;
  std::vector<std::vector<double>> tb(ns.size()), to(ns.size());
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const int steps = std::max(20, static_cast<int>(kRobotStepsPerBlock / ns[i]));
      double c0 = CpuSeconds();
      for (int k = 0; k < steps; ++k) bullet[i]->StepEngineOnly();
      tb[i].push_back((CpuSeconds() - c0) / (steps * ns[i]) * 1e6);
      c0 = CpuSeconds();
      for (int k = 0; k < steps; ++k) ode[i]->Step();
      to[i].push_back((CpuSeconds() - c0) / (steps * ns[i]) * 1e6);
    }
  }
  std::printf("rounds=%d (median CPU us per robot-step)\n%8s %12s %12s %14s\n", rounds, "N", "formsim", "ode_exact",
              "formsim/ode");
  for (std::size_t i = 0; i < ns.size(); ++i)
    std::printf("%8d %12.2f %12.2f %14.3f\n", ns[i], Median(tb[i]), Median(to[i]), Median(tb[i]) / Median(to[i]));
  ode.clear();  // before dCloseODE
  dCloseODE();
  return 0;
}
