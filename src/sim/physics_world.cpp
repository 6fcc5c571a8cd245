#include "formsim/sim/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionShapes/btShapeHull.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyInplaceSolverIslandCallback.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyMLCPConstraintSolver.h>
#include <BulletDynamics/MLCPSolvers/btDantzigSolver.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/geometry.hpp"
#include "shard_layout.hpp"

namespace formsim::sim {
namespace {

// Collision margin of boxes, cylinders and hulls [m]. Bullet's default 0.04 m would round every box
// corner by 4 cm and float hulls 4 cm above the ground.
constexpr double kShapeMarginM = 0.001;
// A hull's margin lies outside its vertices (boxes and cylinders embed theirs): keep it small so that a mesh
// wheel rolls on the radius the kinematics use (0.1 mm on a 0.18 m tyre: 0.06 %).
constexpr double kHullMarginM = 1e-4;
// Robots start this far above the ground [m] so that no contact starts in penetration.
constexpr double kStartClearanceM = 1e-4;
// Hulls with more vertices than this are reduced with btShapeHull before use.
constexpr int kMaxHullVertices = 64;
// Below this ground/rim speed [m/s] the slip ratio's denominator is held at this value.
constexpr double kSlipSpeedFloorMps = 0.01;
// Smoothing speed of Coulomb joint friction on driven wheels [rad/s].
constexpr double kFrictionSmoothingRadps = 0.01;
// Smallest principal inertia given to a body [kg*m^2] (Bullet needs positive inertia).
constexpr double kMinInertia = 1e-9;

// What a collision object is (its user index 2); its user index is the robot's or static body's index.
enum ObjectTag : int { kTagGround = 1, kTagRobot = 2, kTagStatic = 3 };

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z())); }
Eigen::Vector3d Eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btTransform Bt(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return btTransform(btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())), Bt(t.translation()));
}
Eigen::Isometry3d Eig(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btQuaternion q = t.getRotation();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() = Eig(t.getOrigin());
  return out;
}

// Contact materials live on the collision shapes (user pointer) so that shapes merged into one body by
// fixed joints keep their own friction (a TurtleBot3 caster is a fixed box on the chassis).
bool ContactAdded(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int, const btCollisionObjectWrapper* b, int,
                  int) {
  const auto* ma = static_cast<const SurfaceMaterial*>(a->getCollisionShape()->getUserPointer());
  const auto* mb = static_cast<const SurfaceMaterial*>(b->getCollisionShape()->getUserPointer());
  if (!ma || !mb) return true;
  cp.m_combinedFriction = btScalar(ma->lateral_friction * mb->lateral_friction);
  cp.m_combinedRollingFriction = btScalar(ma->rolling_friction * mb->lateral_friction + mb->rolling_friction * ma->lateral_friction);
  cp.m_combinedSpinningFriction = btScalar(ma->spinning_friction * mb->lateral_friction + mb->spinning_friction * ma->lateral_friction);
  cp.m_combinedRestitution = btScalar(ma->restitution * mb->restitution);
  return true;
}

// Sorts contacts by (kind, a, b) and merges entries of one pair (several link pairs): the deepest distance,
// the summed impulse.
void MergeContacts(std::vector<Contact>& cs) {
  auto key = [](const Contact& c) { return std::tuple(static_cast<int>(c.kind), c.a, c.b); };
  std::sort(cs.begin(), cs.end(), [&](const Contact& x, const Contact& y) {
    return key(x) < key(y) || (key(x) == key(y) && (x.distance < y.distance || (x.distance == y.distance && x.impulse < y.impulse)));
  });
  std::size_t out = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    if (out > 0 && key(cs[out - 1]) == key(cs[k])) {
      cs[out - 1].distance = std::min(cs[out - 1].distance, cs[k].distance);
      cs[out - 1].impulse += cs[k].impulse;
    } else {
      cs[out++] = cs[k];
    }
  }
  cs.resize(out);
}

// A joint motor whose applied impulse can be read safely: Bullet allocates a constraint's rows only when
// its island is solved, so a robot Bullet dropped from the simulation (e.g. "Overflow in AABB" at huge
// coordinates) has a motor with no rows, and getAppliedImpulse(0) would read through a null pointer.
class WheelMotor : public btMultiBodyJointMotor {
 public:
  using btMultiBodyJointMotor::btMultiBodyJointMotor;
  // The impulse of the last solve [N*m*s], or 0 if the constraint has never been given its rows.
  double AppliedImpulseOrZero() const { return m_data.size() > 0 && m_numRows > 0 ? double(m_data[0]) : 0.0; }
};

// Bullet's island callback finds each island's joint motors and limits by scanning every multibody
// constraint of the world (O(islands x constraints) = N^2 per step for N one-robot islands). The constraints
// arrive sorted by island, so one pass in setup() gives every island's contiguous run; processIsland then
// hands the solver exactly what Bullet's own would (same constraints, same order).
class IndexedIslandCallback final : public MultiBodyInplaceSolverIslandCallback {
 public:
  using MultiBodyInplaceSolverIslandCallback::MultiBodyInplaceSolverIslandCallback;

  void setup(btContactSolverInfo* solver_info, btTypedConstraint** sorted, int num, btMultiBodyConstraint** sorted_mb,
             int num_mb, btIDebugDraw* debug_drawer) override {
    MultiBodyInplaceSolverIslandCallback::setup(solver_info, sorted, num, sorted_mb, num_mb, debug_drawer);
    IndexRuns(num, [&](int i) { return btGetConstraintIslandId2(sorted[i]); }, typed_runs_);
    IndexRuns(num_mb, [&](int i) { return btGetMultiBodyConstraintIslandId(sorted_mb[i]); }, mb_runs_);
  }

  void processIsland(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds, int num_manifolds,
                     int island) override {
    if (island < 0) {
      MultiBodyInplaceSolverIslandCallback::processIsland(bodies, num_bodies, manifolds, num_manifolds, island);
      return;
    }
    for (int i = 0; i < num_bodies; ++i) {
      if (bodies[i]->getInternalType() & btCollisionObject::CO_SOFT_BODY) m_softBodies.push_back(bodies[i]);
      else m_bodies.push_back(bodies[i]);
    }
    for (int i = 0; i < num_manifolds; ++i) m_manifolds.push_back(manifolds[i]);
    const Run typed = RunOf(typed_runs_, island), mb = RunOf(mb_runs_, island);
    for (int i = 0; i < typed.count; ++i) m_constraints.push_back(m_sortedConstraints[typed.start + i]);
    for (int i = 0; i < mb.count; ++i) m_multiBodyConstraints.push_back(m_multiBodySortedConstraints[mb.start + i]);
    if (m_multiBodyConstraints.size() + m_constraints.size() + m_manifolds.size() > m_solverInfo->m_minimumSolverBatchSize)
      processConstraints(island);
  }

 private:
  struct Run {
    int start = 0, count = 0;
  };
  // runs[id] = the run of island id in an array sorted by island id (ids < 0 are not indexed).
  template <class IdOf>
  static void IndexRuns(int n, IdOf id_of, std::vector<Run>& runs) {
    runs.clear();
    for (int i = 0; i < n; ++i) {
      const int id = id_of(i);
      if (id < 0) continue;
      if (static_cast<std::size_t>(id) >= runs.size()) runs.resize(static_cast<std::size_t>(id) + 1);
      if (runs[id].count++ == 0) runs[id].start = i;
    }
  }
  static Run RunOf(const std::vector<Run>& runs, int id) {
    return static_cast<std::size_t>(id) < runs.size() ? runs[id] : Run{};
  }
  std::vector<Run> typed_runs_, mb_runs_;
};

// A multibody world with the indexed island callback in place of Bullet's.
class MultiBodyWorld final : public btMultiBodyDynamicsWorld {
 public:
  MultiBodyWorld(btDispatcher* dispatcher, btBroadphaseInterface* broadphase, btMultiBodyConstraintSolver* solver,
                 btCollisionConfiguration* config)
      : btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, config) {
    delete m_solverMultiBodyIslandCallback;  // the base's destructor deletes ours
    m_solverMultiBodyIslandCallback = new IndexedIslandCallback(solver, dispatcher);
  }
};

struct RobotSim {
  const RobotModel* model = nullptr;
  btMultiBody* mb = nullptr;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::deque<SurfaceMaterial> materials;                  // stable addresses for shape user pointers
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<WheelMotor*> wheel_motors;                  // per drive wheel
  std::vector<int> wheel_links;                           // Bullet link index per drive wheel
  std::vector<Eigen::Isometry3d> com_in_body;             // per body: Bullet (COM, principal) frame in the body frame
  std::vector<double> command;                            // per wheel [rad/s]
  std::vector<WheelFault> faults;                         // per wheel (events)
  double lag_alpha = 1.0;                                 // first-order lag factor per step
  RobotState state;
  double last_yaw = 0.0;
  int shard = -1;                                         // the Bullet world it is in; -1 before the layout
};

// One Bullet world over the common ground plane, holding robots that may touch each other (and no robot
// that may touch one outside it). Shards are stepped independently.
struct Shard {
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMLCPSolverInterface> mlcp;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btCollisionShape> ground_shape;
  std::unique_ptr<btCollisionObject> ground;
  std::vector<std::unique_ptr<btCollisionObject>> statics;  // this shard's objects of the static bodies' shapes
  std::vector<int> robots;  // robot indices, ascending
  std::vector<Contact> contacts;  // after the last step
  ~Shard() {
    for (auto& o : statics) world->removeCollisionObject(o.get());
    if (world && ground) world->removeCollisionObject(ground.get());
  }
};

// A static body's Bullet shapes (shared by every shard's objects) and their placements.
struct StaticSim {
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<btTransform> placements;  // world transform of each shape
  SurfaceMaterial material;             // its friction and restitution (lateral = friction)
};

// A robot's reach box grows by this beyond Bullet's own AABB margin (the contact breaking threshold) [m]:
// Bullet pairs objects from their poses at the start of a step, the same poses the layout reads, so any
// positive slack is safe; it absorbs rounding between the two AABB computations.
constexpr double kShardSlackM = 0.05;
// Collision pool entries per robot of shard capacity, and the smallest pool (manifolds, algorithms).
constexpr int kPoolPerRobot = 16;
constexpr int kMinPoolSize = 256;

}  // namespace

struct PhysicsWorld::Impl {
  PhysicsSettings settings;
  GroundSettings ground;
  SurfaceMaterial ground_material;
  std::vector<std::unique_ptr<RobotSim>> robots;  // destroyed after the shards (declared first)
  std::deque<StaticSim> statics;                   // likewise; stable addresses for the material pointers
  std::vector<std::unique_ptr<Shard>> shards;
  std::vector<Contact> contacts;                   // every shard's, merged after a step
  int attached = 0;  // robots [0, attached) are in a shard; later ones wait for the next layout
  std::vector<int> shard_of;
  std::vector<detail::Box2> boxes;
  std::vector<int> comp;
  detail::LayoutScratch scratch;
  std::unique_ptr<tbb::task_arena> arena;  // threads > 1: a private arena of that many threads

  ~Impl();
  std::unique_ptr<Shard> MakeShard() const;
  void AddStaticTo(Shard& shard, int body) const;
  static void CollectContacts(Shard& shard);
  void Layout();
  void ComputeBoxes();
  void Attach(int robot, int shard);
  void Detach(int robot);
  template <class F>
  void ForEachShard(const F& f);
  // Runs collision detection on every shard and calls f(body0, body1) for each manifold with a point deeper
  // than `tolerance` [m] (the start-pose overlap checks).
  template <class F>
  void ForEachDeepManifold(double tolerance, const F& f);
};

template <class F>
void PhysicsWorld::Impl::ForEachDeepManifold(double tolerance, const F& f) {
  for (const auto& shard : shards) {
    shard->world->performDiscreteCollisionDetection();
    btDispatcher* d = shard->world->getDispatcher();
    for (int m = 0; m < d->getNumManifolds(); ++m) {
      const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
      bool deep = false;
      for (int c = 0; c < pm->getNumContacts(); ++c) deep = deep || pm->getContactPoint(c).getDistance() < -tolerance;
      if (deep) f(pm->getBody0(), pm->getBody1());
    }
  }
}

PhysicsWorld::PhysicsWorld(const PhysicsSettings& s, const GroundSettings& g) : settings_(s), impl_(std::make_unique<Impl>()) {
  FORMSIM_ASSERT(s.threads >= 0, "PhysicsSettings::threads is 0 (the caller's TBB arena) or a thread count");
  FORMSIM_ASSERT(s.shard_capacity >= 1, "PhysicsSettings::shard_capacity is at least 1");
  impl_->settings = s;
  impl_->ground = g;
  impl_->ground_material = g.material;
  if (s.threads > 1) impl_->arena = std::make_unique<tbb::task_arena>(s.threads);
  gContactAddedCallback = &ContactAdded;
}

void PhysicsWorld::SetThreads(int threads) {
  FORMSIM_ASSERT(threads >= 0, "PhysicsSettings::threads is 0 (the caller's TBB arena) or a thread count");
  settings_.threads = impl_->settings.threads = threads;
  impl_->arena.reset();
  if (threads > 1) impl_->arena = std::make_unique<tbb::task_arena>(threads);
}

std::unique_ptr<Shard> PhysicsWorld::Impl::MakeShard() const {
  const PhysicsSettings& s = settings;
  const GroundSettings& g = ground;
  auto out = std::make_unique<Shard>();
  Shard& w = *out;
  // Pools sized for a shard (a robot has a few ground contacts and a few neighbours); Bullet's default of
  // 4096 manifolds and algorithms is about 4 MB per world. Past the pool Bullet allocates from the heap.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = std::max(kMinPoolSize, kPoolPerRobot * s.shard_capacity);
  pools.m_defaultMaxCollisionAlgorithmPoolSize = std::max(kMinPoolSize, kPoolPerRobot * s.shard_capacity);
  w.config = std::make_unique<btDefaultCollisionConfiguration>(pools);
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.config.get());
  // Absolute contact breaking threshold: contacts persist between steps and are warm-started.
  w.dispatcher->setDispatcherFlags(w.dispatcher->getDispatcherFlags() & ~btCollisionDispatcher::CD_USE_RELATIVE_CONTACT_BREAKING_THRESHOLD);
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  if (s.solver == SolverKind::kMlcpDantzig) {
    w.mlcp = std::make_unique<btDantzigSolver>();
    w.solver = std::make_unique<btMultiBodyMLCPConstraintSolver>(w.mlcp.get());
  } else {
    w.solver = std::make_unique<btMultiBodyConstraintSolver>();
  }
  w.world = std::make_unique<MultiBodyWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(), w.config.get());
  w.world->setGravity(Bt(s.gravity));
  btContactSolverInfo& info = w.world->getSolverInfo();
  info.m_numIterations = s.solver_iterations;
  info.m_globalCfm = btScalar(s.global_cfm);
  info.m_erp2 = btScalar(s.erp);
  info.m_minimumSolverBatchSize = 1;  // one island (robot) per solve; batching merges robots into one big LCP
  info.m_solverMode = SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_SIMD;
  if (s.warm_starting) info.m_solverMode |= SOLVER_USE_WARMSTARTING | SOLVER_USE_ARTICULATED_WARMSTARTING;
  // Determinism: no randomized solver order (the flag is not set) and sorted overlapping pairs.
  w.world->getDispatchInfo().m_deterministicOverlappingPairs = true;

  w.ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
  w.ground_shape->setUserPointer(const_cast<SurfaceMaterial*>(&ground_material));
  w.ground = std::make_unique<btCollisionObject>();
  w.ground->setCollisionShape(w.ground_shape.get());
  w.ground->setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT | btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
  w.ground->setFriction(btScalar(g.material.lateral_friction));
  w.ground->setRestitution(btScalar(g.material.restitution));
  if (g.contact_stiffness > 0) w.ground->setContactStiffnessAndDamping(btScalar(g.contact_stiffness), btScalar(g.contact_damping));
  w.ground->setUserIndex(0);
  w.ground->setUserIndex2(kTagGround);
  w.world->addCollisionObject(w.ground.get(), btBroadphaseProxy::StaticFilter,
                              btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  for (int b = 0; b < static_cast<int>(statics.size()); ++b) AddStaticTo(w, b);
  return out;
}

// One collision object per shape of static body `body` in `shard`'s world (the shapes are shared).
void PhysicsWorld::Impl::AddStaticTo(Shard& shard, int body) const {
  const StaticSim& st = statics[static_cast<std::size_t>(body)];
  for (std::size_t k = 0; k < st.shapes.size(); ++k) {
    auto o = std::make_unique<btCollisionObject>();
    o->setCollisionShape(st.shapes[k].get());
    o->setWorldTransform(st.placements[k]);
    o->setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT | btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    o->setFriction(btScalar(st.material.lateral_friction));
    o->setRestitution(btScalar(st.material.restitution));
    o->setUserIndex(body);
    o->setUserIndex2(kTagStatic);
    shard.world->addCollisionObject(o.get(), btBroadphaseProxy::StaticFilter,
                                    btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    shard.statics.push_back(std::move(o));
  }
}

// The shard's robot-robot and robot-static contacts from its dispatcher's manifolds (sorted, one per pair).
void PhysicsWorld::Impl::CollectContacts(Shard& shard) {
  shard.contacts.clear();
  btDispatcher* d = shard.world->getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
    const int n = pm->getNumContacts();
    if (n == 0) continue;
    const btCollisionObject* o0 = pm->getBody0();
    const btCollisionObject* o1 = pm->getBody1();
    const int t0 = o0->getUserIndex2(), t1 = o1->getUserIndex2();
    if (t0 != kTagRobot && t1 != kTagRobot) continue;
    Contact c;
    if (t0 == kTagRobot && t1 == kTagRobot) {
      if (o0->getUserIndex() == o1->getUserIndex()) continue;
      c.kind = Contact::Kind::kRobotRobot;
      c.a = std::min(o0->getUserIndex(), o1->getUserIndex());
      c.b = std::max(o0->getUserIndex(), o1->getUserIndex());
    } else if (t0 == kTagStatic || t1 == kTagStatic) {
      c.kind = Contact::Kind::kRobotObstacle;
      c.a = t0 == kTagRobot ? o0->getUserIndex() : o1->getUserIndex();
      c.b = t0 == kTagStatic ? o0->getUserIndex() : o1->getUserIndex();
    } else {
      continue;  // the ground
    }
    double deepest = std::numeric_limits<double>::infinity(), impulse = 0.0;
    for (int k = 0; k < n; ++k) {
      const btManifoldPoint& p = pm->getContactPoint(k);
      deepest = std::min(deepest, double(p.getDistance()));
      impulse += double(p.getAppliedImpulse());
    }
    if (deepest > kContactDistanceM) continue;
    c.distance = deepest;
    c.impulse = impulse;
    shard.contacts.push_back(c);
  }
  MergeContacts(shard.contacts);
}

PhysicsWorld::Impl::~Impl() {
  for (int i = 0; i < static_cast<int>(robots.size()); ++i) {
    if (robots[i]->shard >= 0) Detach(i);
    delete robots[i]->mb;
  }
}

PhysicsWorld::~PhysicsWorld() = default;

// Adds a robot's multibody, colliders and constraints to a shard's world, in the order a single world
// has always received them (so a one-shard world is the world formsim had before shards).
void PhysicsWorld::Impl::Attach(int robot, int shard) {
  RobotSim& r = *robots[robot];
  Shard& s = *shards[shard];
  s.world->addMultiBody(r.mb);
  for (auto& c : r.colliders) s.world->addCollisionObject(c.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
  for (auto& c : r.constraints) s.world->addMultiBodyConstraint(c.get());
  s.robots.insert(std::upper_bound(s.robots.begin(), s.robots.end(), robot), robot);
  r.shard = shard;
}

void PhysicsWorld::Impl::Detach(int robot) {
  RobotSim& r = *robots[robot];
  Shard& s = *shards[r.shard];
  for (auto& c : r.constraints) s.world->removeMultiBodyConstraint(c.get());
  for (auto& c : r.colliders) s.world->removeCollisionObject(c.get());
  s.world->removeMultiBody(r.mb);
  s.robots.erase(std::lower_bound(s.robots.begin(), s.robots.end(), robot));
  r.shard = -1;
}

// Every robot's reach box: its colliders' AABBs at their current poses, grown by the contact breaking
// threshold (as Bullet grows its broadphase AABBs) and the slack.
void PhysicsWorld::Impl::ComputeBoxes() {
  const double grow = settings.contact_breaking_threshold + kShardSlackM;
  boxes.resize(robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) {
    detail::Box2 b{1e300, 1e300, -1e300, -1e300};
    for (const auto& c : robots[i]->colliders) {
      btVector3 lo, hi;
      c->getCollisionShape()->getAabb(c->getWorldTransform(), lo, hi);
      b = {std::min(b.min_x, double(lo.x())), std::min(b.min_y, double(lo.y())), std::max(b.max_x, double(hi.x())),
           std::max(b.max_y, double(hi.y()))};
    }
    if (robots[i]->colliders.empty()) {  // no geometry: its base position
      const btVector3 p = robots[i]->mb->getBasePos();
      b = {p.x(), p.y(), p.x(), p.y()};
    }
    boxes[i] = {b.min_x - grow, b.min_y - grow, b.max_x + grow, b.max_y + grow};
  }
}

// Puts robots added since the last call into shards (the first time: components packed by position), then
// moves robots so that every group of robots that may touch is in one shard.
void PhysicsWorld::Impl::Layout() {
  const int n = static_cast<int>(robots.size());
  if (attached == n && shards.size() <= 1) return;  // one world: nothing can span shards
  ComputeBoxes();
  detail::OverlapComponents(boxes, scratch, comp);
  if (attached < n) {
    if (attached == 0) {
      shard_of = detail::PackComponents(boxes, comp, settings.shard_capacity);
    } else {
      shard_of.resize(static_cast<std::size_t>(n));
      int last = static_cast<int>(shards.size()) - 1;
      for (int i = attached; i < n; ++i) {
        const int used = last < 0 ? settings.shard_capacity : static_cast<int>(shards[last]->robots.size()) + (i - attached);
        shard_of[i] = used < settings.shard_capacity ? last : ++last;
      }
    }
    for (int i = attached; i < n; ++i) {
      while (static_cast<int>(shards.size()) <= shard_of[i]) shards.push_back(MakeShard());
      Attach(i, shard_of[i]);
    }
    attached = n;
  }
  for (const auto& [robot, target] : detail::MergeMoves(comp, shard_of, scratch)) {
    Detach(robot);
    Attach(robot, target);
    shard_of[robot] = target;
  }
}

// Runs f(shard) for every non-empty shard: in turn (threads == 1), in the caller's TBB arena (0) or in
// the world's own arena. Shards share no mutable state, so the result does not depend on the order.
template <class F>
void PhysicsWorld::Impl::ForEachShard(const F& f) {
  const std::size_t n = shards.size();
  auto body = [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t k = range.begin(); k < range.end(); ++k)
      if (!shards[k]->robots.empty()) f(*shards[k]);
  };
  if (settings.threads == 1 || n <= 1) body(tbb::blocked_range<std::size_t>(0, n));
  else if (arena) arena->execute([&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), body); });
  else tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), body);
}

namespace {

// A Bullet shape for a model shape.
std::unique_ptr<btCollisionShape> MakeShape(const Shape& s) {
  std::unique_ptr<btCollisionShape> out;
  switch (s.type) {
    case ShapeType::kBox:
      out = std::make_unique<btBoxShape>(Bt(Eigen::Vector3d(0.5 * s.box_size)));
      break;
    case ShapeType::kCylinder:
      out = std::make_unique<btCylinderShapeZ>(btVector3(btScalar(s.radius), btScalar(s.radius), btScalar(0.5 * s.length)));
      break;
    case ShapeType::kSphere:
      return std::make_unique<btSphereShape>(btScalar(s.radius));
    case ShapeType::kConvexHull: {
      // Margins: Bullet's default 0.04 m would push every reduced vertex (and the AABB) 4 cm outwards.
      auto hull = std::make_unique<btConvexHullShape>();
      hull->setMargin(0);
      for (const auto& p : s.points) hull->addPoint(Bt(p), false);
      hull->recalcLocalAabb();
      if (hull->getNumPoints() > kMaxHullVertices) {
        btShapeHull reducer(hull.get());
        reducer.buildHull(0);
        auto reduced = std::make_unique<btConvexHullShape>();
        reduced->setMargin(0);
        for (int i = 0; i < reducer.numVertices(); ++i) reduced->addPoint(reducer.getVertexPointer()[i], false);
        hull = std::move(reduced);
      }
      hull->setMargin(btScalar(kHullMarginM));
      hull->recalcLocalAabb();
      return hull;
    }
  }
  out->setMargin(btScalar(kShapeMarginM));
  return out;
}

// Principal-axes COM frame of a body, in the body frame.
Eigen::Isometry3d PrincipalFrame(const Body& b, Eigen::Vector3d& principal) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia);
  Eigen::Matrix3d r = es.eigenvectors();
  if (r.determinant() < 0) r.col(2) = -r.col(2);
  principal = es.eigenvalues().cwiseMax(kMinInertia);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = b.com;
  return t;
}

void ReadState(RobotSim& r, double dt, double tip_angle, bool after_step);

// The collision shapes formsim gives a body: as in the model, except that with sphere_wheels a drive
// wheel's cylinder or mesh hull becomes a sphere of the wheel's radius (the one the kinematics use),
// centred on the joint axis where the shape is (a cylinder or a polygonal hull touches the ground on an
// edge: slip and erratic turning in Bullet).
std::vector<PlacedShape> CollisionShapes(const RobotModel& m, int body, bool sphere_wheels) {
  std::vector<PlacedShape> out = m.bodies[body].collisions;
  if (!sphere_wheels) return out;
  for (const auto& w : m.drive.wheels) {
    const Joint& j = m.joints[w.joint];
    if (j.child_body != body) continue;
    for (auto& ps : out) {
      if (ps.shape.type != ShapeType::kCylinder && ps.shape.type != ShapeType::kConvexHull) continue;
      Eigen::Vector3d centre = ps.pose.translation();
      if (ps.shape.type == ShapeType::kConvexHull && !ps.shape.points.empty()) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& p : ps.shape.points) mean += p;
        centre = ps.pose * Eigen::Vector3d(mean / static_cast<double>(ps.shape.points.size()));
      }
      Shape sphere;
      sphere.type = ShapeType::kSphere;
      sphere.radius = m.drive.wheel_radius;
      ps.shape = sphere;
      ps.pose = Eigen::Isometry3d::Identity();
      ps.pose.translation() = centre.dot(j.axis) * j.axis;  // on the axis through the wheel frame's origin
    }
  }
  return out;
}

SurfaceMaterial MaterialFor(const PlacedShape& ps, const RobotSurfaces& surf) {
  const SurfaceMaterial& group = ps.role == BodyRole::kWheel ? surf.wheel : ps.role == BodyRole::kCaster ? surf.caster : surf.body;
  const auto it = surf.per_link.find(ps.link);
  return it == surf.per_link.end() ? group : it->second.Apply(group);
}

}  // namespace

geom::Convex2 RobotFootprint(const RobotModel& m, bool sphere_wheels) {
  constexpr int kSides = 16;
  const double grow = 1.0 / std::cos(3.141592653589793 / kSides);  // circumscribed polygon
  const Eigen::Isometry3d robot_from_root = m.drive.root_to_robot.inverse();
  struct P {
    double x, y;
  };
  std::vector<P> pts;
  auto circle = [&](const Eigen::Vector3d& c, double r) {
    for (int k = 0; k < kSides; ++k) {
      const double a = 2.0 * 3.141592653589793 * k / kSides;
      pts.push_back({c.x() + grow * r * std::cos(a), c.y() + grow * r * std::sin(a)});
    }
  };
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    for (const PlacedShape& ps : CollisionShapes(m, static_cast<int>(b), sphere_wheels)) {
      const Eigen::Isometry3d t = robot_from_root * m.body_in_root[b] * ps.pose;
      const Shape& sh = ps.shape;
      switch (sh.type) {
        case ShapeType::kBox:
          for (int k = 0; k < 8; ++k) {
            const Eigen::Vector3d c(((k & 1) ? 0.5 : -0.5) * sh.box_size.x(), ((k & 2) ? 0.5 : -0.5) * sh.box_size.y(),
                                    ((k & 4) ? 0.5 : -0.5) * sh.box_size.z());
            const Eigen::Vector3d q = t * c;
            pts.push_back({q.x(), q.y()});
          }
          break;
        case ShapeType::kSphere:
          circle(t.translation(), sh.radius);
          break;
        case ShapeType::kCylinder:  // its two end discs (axis z of the shape frame), each as a 16-gon in 3-D
          for (double z : {-0.5 * sh.length, 0.5 * sh.length})
            for (int k = 0; k < kSides; ++k) {
              const double a = 2.0 * 3.141592653589793 * k / kSides;
              const Eigen::Vector3d q = t * Eigen::Vector3d(grow * sh.radius * std::cos(a), grow * sh.radius * std::sin(a), z);
              pts.push_back({q.x(), q.y()});
            }
          break;
        case ShapeType::kConvexHull:
          for (const auto& p : sh.points) {
            const Eigen::Vector3d q = t * p;
            pts.push_back({q.x(), q.y()});
          }
          break;
      }
    }
  }
  geom::Convex2 out;
  for (const P& p : ConvexHull2D(pts)) out.vertices.push_back({p.x, p.y});
  if (out.vertices.empty()) out.vertices.push_back({0.0, 0.0});  // no collision geometry: its origin
  return out;
}

SurfaceMaterial SurfaceOverride::Apply(SurfaceMaterial m) const {
  if (lateral_friction) m.lateral_friction = *lateral_friction;
  if (rolling_friction) m.rolling_friction = *rolling_friction;
  if (spinning_friction) m.spinning_friction = *spinning_friction;
  if (restitution) m.restitution = *restitution;
  return m;
}

int PhysicsWorld::AddRobot(const RobotModel& model, const Pose2& start, const RobotSurfaces& surfaces) {
  Impl& w = *impl_;
  auto r = std::make_unique<RobotSim>();
  r->model = &model;
  const int n_links = static_cast<int>(model.bodies.size()) - 1;
  std::vector<Eigen::Vector3d> principal(model.bodies.size());
  for (std::size_t b = 0; b < model.bodies.size(); ++b) r->com_in_body.push_back(PrincipalFrame(model.bodies[b], principal[b]));

  std::vector<std::vector<PlacedShape>> collisions;
  for (std::size_t b = 0; b < model.bodies.size(); ++b)
    collisions.push_back(CollisionShapes(model, static_cast<int>(b), settings_.sphere_wheels));

  // Lowest collision point at q = 0 in the robot frame, to stand on it.
  const Eigen::Isometry3d robot_from_root = model.drive.root_to_robot.inverse();
  double lowest = 0.0;
  bool any = false;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    for (const auto& ps : collisions[b]) {
      const double z = LowestPointZ(ps.shape, robot_from_root * model.body_in_root[b] * ps.pose);
      lowest = any ? std::min(lowest, z) : z;
      any = true;
    }
  }
  Eigen::Isometry3d world_robot = Eigen::Isometry3d::Identity();
  world_robot.translation() = Eigen::Vector3d(start.x, start.y, -lowest + kStartClearanceM);
  world_robot.linear() = Eigen::AngleAxisd(start.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d world_root = world_robot * robot_from_root;

  const Body& base = model.bodies[0];
  r->mb = new btMultiBody(n_links, btScalar(base.mass), Bt(principal[0]), false, false);
  r->mb->setBaseWorldTransform(Bt(world_root * r->com_in_body[0]));
  r->mb->setLinearDamping(0);
  r->mb->setAngularDamping(0);
  r->mb->setMaxCoordinateVelocity(btScalar(settings_.max_joint_speed));
  r->mb->setHasSelfCollision(false);
  r->mb->setCanSleep(false);

  for (int link = 0; link < n_links; ++link) {
    const int b = link + 1;
    const Body& body = model.bodies[b];
    const Joint& j = model.joints[body.parent_joint];
    const int parent_link = j.parent_body - 1;
    const Eigen::Isometry3d pcom_joint = r->com_in_body[j.parent_body].inverse() * j.parent_to_joint;
    const Eigen::Isometry3d ccom_child = r->com_in_body[b].inverse();
    const Eigen::Matrix3d rot_parent_to_this = ccom_child.linear() * pcom_joint.linear().transpose();
    const Eigen::Quaterniond q(rot_parent_to_this);
    const btQuaternion bq(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w()));
    const btVector3 axis = Bt(Eigen::Vector3d(ccom_child.linear() * j.axis));
    const btVector3 parent_com_to_pivot = Bt(pcom_joint.translation());
    const btVector3 pivot_to_com = Bt(Eigen::Vector3d(-ccom_child.translation()));
    if (j.type == JointType::kPrismatic)
      r->mb->setupPrismatic(link, btScalar(body.mass), Bt(principal[b]), parent_link, bq, axis, parent_com_to_pivot, pivot_to_com, true);
    else
      r->mb->setupRevolute(link, btScalar(body.mass), Bt(principal[b]), parent_link, bq, axis, parent_com_to_pivot, pivot_to_com, true);
    r->mb->getLink(link).m_jointDamping = btScalar(j.damping);
    r->mb->getLink(link).m_jointFriction = btScalar(j.friction);
  }
  r->mb->finalizeMultiDof();

  // Colliders: one per body; a single centred shape is used directly, several go into a compound.
  for (int b = 0; b <= n_links; ++b) {
    const std::vector<PlacedShape>& shapes = collisions[static_cast<std::size_t>(b)];
    if (shapes.empty()) continue;
    const Eigen::Isometry3d ccom_body = r->com_in_body[b].inverse();
    auto collider = std::make_unique<btMultiBodyLinkCollider>(r->mb, b - 1);
    std::vector<std::pair<btCollisionShape*, btTransform>> parts;
    for (const auto& ps : shapes) {
      auto shape = MakeShape(ps.shape);
      r->materials.push_back(MaterialFor(ps, surfaces));
      shape->setUserPointer(&r->materials.back());
      parts.push_back({shape.get(), Bt(ccom_body * ps.pose)});
      r->shapes.push_back(std::move(shape));
    }
    btCollisionShape* used;
    // A single shape at the COM is used directly (a sphere's orientation does not matter): a one-child
    // compound costs an extra collision-algorithm indirection and a less accurate contact.
    const bool is_sphere = parts.size() == 1 && parts[0].first->getShapeType() == SPHERE_SHAPE_PROXYTYPE;
    const bool identity = parts.size() == 1 &&
                          (is_sphere ? Eig(parts[0].second).translation().norm() < 1e-9
                                     : (Eig(parts[0].second).matrix() - Eigen::Matrix4d::Identity()).norm() < 1e-9);
    if (identity) {
      used = parts[0].first;
    } else {
      auto compound = std::make_unique<btCompoundShape>();
      for (auto& [shape, tr] : parts) compound->addChildShape(tr, shape);
      used = compound.get();
      r->shapes.push_back(std::move(compound));
    }
    collider->setCollisionShape(used);
    collider->setCollisionFlags(collider->getCollisionFlags() | btCollisionObject::CF_CUSTOM_MATERIAL_CALLBACK);
    collider->setFriction(btScalar(MaterialFor(shapes[0], surfaces).lateral_friction));
    collider->setUserIndex(static_cast<int>(w.robots.size()));  // the index this robot gets
    collider->setUserIndex2(kTagRobot);
    if (b == 0) r->mb->setBaseCollider(collider.get());
    else r->mb->getLink(b - 1).m_collider = collider.get();
    r->colliders.push_back(std::move(collider));
  }
  // The colliders enter the broadphase at their final poses: added at the origin (a new collider's
  // transform), every robot's AABBs would overlap every earlier robot's and the pair cache would grow as N^2.
  {
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_v;
    r->mb->forwardKinematics(scratch_q, scratch_v);
    r->mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  }

  // Motors: drive wheels are velocity-controlled with a torque limit; passive joints get their URDF
  // Coulomb friction as a zero-speed motor and their position limits.
  const double dt = settings_.dt;
  std::vector<bool> driven(model.joints.size(), false);
  for (const auto& wh : model.drive.wheels) {
    driven[wh.joint] = true;
    const int link = model.joints[wh.joint].child_body - 1;
    auto motor = std::make_unique<WheelMotor>(r->mb, link, 0, btScalar(model.drive.max_torque * dt));
    r->wheel_motors.push_back(motor.get());
    r->wheel_links.push_back(link);
    r->constraints.push_back(std::move(motor));
  }
  for (std::size_t ji = 0; ji < model.joints.size(); ++ji) {
    const Joint& j = model.joints[ji];
    const int link = j.child_body - 1;
    if (!driven[ji] && j.friction > 0) {
      auto fr = std::make_unique<btMultiBodyJointMotor>(r->mb, link, 0, btScalar(j.friction * dt));
      r->constraints.push_back(std::move(fr));
    }
    if (!driven[ji] && j.type != JointType::kContinuous && j.upper > j.lower) {  // a drive wheel turns freely
      auto lim = std::make_unique<btMultiBodyJointLimitConstraint>(r->mb, link, btScalar(j.lower), btScalar(j.upper));
      r->constraints.push_back(std::move(lim));
    }
  }

  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  r->mb->forwardKinematics(scratch_q, scratch_v);
  r->mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);

  const std::size_t nw = model.drive.wheels.size();
  r->command.assign(nw, 0.0);
  r->faults.assign(nw, WheelFault::kNone);
  r->lag_alpha = model.drive.motor_lag > 0 ? 1.0 - std::exp(-dt / model.drive.motor_lag) : 1.0;
  RobotState& st = r->state;
  st.wheel_target.assign(nw, 0.0);
  st.wheel_speed.assign(nw, 0.0);
  st.wheel_angle.assign(nw, 0.0);
  st.wheel_torque.assign(nw, 0.0);
  st.wheel_slip.assign(nw, 0.0);
  r->last_yaw = start.yaw;
  w.robots.push_back(std::move(r));
  const int id = static_cast<int>(w.robots.size()) - 1;
  ReadState(*w.robots.back(), settings_.dt, settings_.tip_angle, false);  // the state at tick 0
  return id;
}

void PhysicsWorld::SetWheelCommands(int robot, const std::vector<double>& joint_speeds) {
  RobotSim& r = *impl_->robots.at(robot);
  FORMSIM_ASSERT(joint_speeds.size() == r.command.size(), "one command per drive wheel");
  r.command = joint_speeds;
}

void PhysicsWorld::SetWheelFault(int robot, std::size_t wheel, WheelFault fault) {
  RobotSim& r = *impl_->robots.at(robot);
  FORMSIM_ASSERT(wheel < r.faults.size(), "SetWheelFault: no such drive wheel");
  r.faults[wheel] = fault;
  const double torque = r.model->drive.max_torque;
  const double limit = fault == WheelFault::kMotorOff ? 0.0 : fault == WheelFault::kStuck ? kStuckTorqueFactor * torque : torque;
  r.wheel_motors[wheel]->setMaxAppliedImpulse(btScalar(limit * settings_.dt));
}

int PhysicsWorld::RobotCount() const { return static_cast<int>(impl_->robots.size()); }

int PhysicsWorld::BodyCount() const {
  int n = 0;
  for (const auto& r : impl_->robots) n += 1 + r->mb->getNumLinks();
  return n;
}

const RobotState& PhysicsWorld::State(int robot) const { return impl_->robots.at(robot)->state; }

namespace {

void ReadState(RobotSim& r, double dt, double tip_angle, bool after_step) {
  const RobotModel& m = *r.model;
  btMultiBody* mb = r.mb;
  const Eigen::Isometry3d world_basecom = Eig(mb->getBaseWorldTransform());
  const Eigen::Isometry3d world_root = world_basecom * r.com_in_body[0].inverse();
  RobotState& s = r.state;
  s.robot_in_world = world_root * m.drive.root_to_robot;
  const Eigen::Matrix3d rot = s.robot_in_world.linear();
  const Eigen::Vector3d p = s.robot_in_world.translation();
  const double yaw = std::atan2(rot(1, 0), rot(0, 0));
  r.last_yaw = UnwrapNear(yaw, r.last_yaw);
  s.pose = {p.x(), p.y(), r.last_yaw};
  s.pitch = std::asin(std::clamp(-rot(2, 0), -1.0, 1.0));
  s.roll = std::atan2(rot(2, 1), rot(2, 2));
  s.tilt = std::acos(std::clamp(rot(2, 2), -1.0, 1.0));
  if (s.tilt > tip_angle) s.tipped = true;
  const Eigen::Vector3d v_com = Eig(mb->getBaseVel());
  const Eigen::Vector3d w = Eig(mb->getBaseOmega());
  s.velocity = v_com + w.cross(p - world_basecom.translation());
  s.twist = {s.velocity.dot(rot.col(0)), w.dot(rot.col(2))};
  for (std::size_t k = 0; k < r.wheel_links.size(); ++k) {
    const int link = r.wheel_links[k];
    const Wheel& wh = m.drive.wheels[k];
    s.wheel_speed[k] = mb->getJointVel(link);
    s.wheel_angle[k] = mb->getJointPos(link);
    // A motor an event switched off has no rows to solve (Bullet keeps the impulse of its last solve): 0.
    const bool motor = r.faults.empty() || r.faults[k] != WheelFault::kMotorOff;
    s.wheel_torque[k] = after_step && motor ? r.wheel_motors[k]->AppliedImpulseOrZero() / dt : 0.0;
    // Wheel centre (on the joint axis) moves with the parent body: use the chassis twist.
    const Eigen::Vector3d center = (world_root * wh.center_in_root);
    const Eigen::Vector3d v_center = v_com + w.cross(center - world_basecom.translation());
    const Eigen::Vector3d axle = world_root.linear() * Eigen::Vector3d::UnitY();
    Eigen::Vector3d forward = axle.cross(Eigen::Vector3d::UnitZ());
    const double fn = forward.norm();
    forward = fn > 1e-9 ? Eigen::Vector3d(forward / fn) : Eigen::Vector3d(rot.col(0));
    const double ground = v_center.dot(forward);
    const double rim = s.wheel_speed[k] * wh.axis_sign * m.drive.wheel_radius;
    s.wheel_slip[k] = (rim - ground) / std::max({std::abs(rim), std::abs(ground), kSlipSpeedFloorMps});
  }
}

}  // namespace

namespace {

// Motor lag and slew, joint damping and friction: what formsim adds to Bullet before each step.
void ApplyDrive(RobotSim& r, double dt) {
  const RobotModel& m = *r.model;
  for (std::size_t k = 0; k < r.command.size(); ++k) {
    double& target = r.state.wheel_target[k];
    double step = r.lag_alpha * (r.command[k] - target);
    if (m.drive.max_acceleration > 0) {  // the motor controller's acceleration limit
      const double max_step = m.drive.max_acceleration * dt;
      step = std::clamp(step, -max_step, max_step);
    }
    target += step;
    r.wheel_motors[k]->setVelocityTarget(btScalar(r.faults[k] == WheelFault::kStuck ? 0.0 : target));
  }
  // URDF <dynamics>: viscous damping on every joint; Coulomb friction on driven joints (the passive
  // ones have it as a zero-speed motor).
  for (std::size_t ji = 0; ji < m.joints.size(); ++ji) {
    const Joint& j = m.joints[ji];
    const int link = j.child_body - 1;
    const double qd = r.mb->getJointVel(link);
    double tau = -j.damping * qd;
    for (int wl : r.wheel_links)
      if (wl == link) tau -= j.friction * std::tanh(qd / kFrictionSmoothingRadps);
    if (tau != 0.0) r.mb->addJointTorque(link, btScalar(tau));
  }
}

}  // namespace

void PhysicsWorld::Step() {
  Impl& w = *impl_;
  const double dt = settings_.dt;
  w.Layout();
  gContactBreakingThreshold = btScalar(settings_.contact_breaking_threshold);  // the same for every shard
  w.ForEachShard([&](Shard& s) {
    for (int i : s.robots) ApplyDrive(*w.robots[i], dt);
    s.world->stepSimulation(btScalar(dt), 0, btScalar(dt));
    for (int i : s.robots) ReadState(*w.robots[i], dt, settings_.tip_angle, true);
    Impl::CollectContacts(s);
  });
  // Robots are in one shard each and robot pairs that touch share one, so the shards' lists are disjoint.
  w.contacts.clear();
  for (const auto& s : w.shards) w.contacts.insert(w.contacts.end(), s->contacts.begin(), s->contacts.end());
  if (w.shards.size() > 1) MergeContacts(w.contacts);
}

const std::vector<Contact>& PhysicsWorld::Contacts() const { return impl_->contacts; }

int PhysicsWorld::StaticCount() const { return static_cast<int>(impl_->statics.size()); }

int PhysicsWorld::AddStatic(const geom::StaticBodyDef& body) {
  Impl& w = *impl_;
  StaticSim& st = w.statics.emplace_back();
  st.material = {body.material.friction, 0.0, 0.0, body.material.restitution};
  const double c = std::cos(body.pose.yaw), sn = std::sin(body.pose.yaw);
  for (const geom::ShapeDef& sh : body.shapes) {
    std::unique_ptr<btCollisionShape> shape;
    const double hz = 0.5 * sh.height;
    geom::Vec2 centre{0.0, 0.0};  // the shape's origin in the body frame
    switch (sh.kind) {
      case geom::ShapeKind::kBox:
      case geom::ShapeKind::kWall:
        shape = std::make_unique<btBoxShape>(btVector3(btScalar(0.5 * sh.size.x), btScalar(0.5 * sh.size.y), btScalar(hz)));
        shape->setMargin(btScalar(kShapeMarginM));
        break;
      case geom::ShapeKind::kCylinder:
        shape = std::make_unique<btCylinderShapeZ>(btVector3(btScalar(sh.radius), btScalar(sh.radius), btScalar(hz)));
        shape->setMargin(btScalar(kShapeMarginM));
        break;
      case geom::ShapeKind::kPolygon: {
        auto hull = std::make_unique<btConvexHullShape>();
        hull->setMargin(0);
        for (const geom::Vec2& p : sh.points) {
          hull->addPoint(btVector3(btScalar(p.x), btScalar(p.y), btScalar(-hz)), false);
          hull->addPoint(btVector3(btScalar(p.x), btScalar(p.y), btScalar(hz)), false);
        }
        hull->setMargin(btScalar(kHullMarginM));
        hull->recalcLocalAabb();
        shape = std::move(hull);
        break;
      }
    }
    shape->setUserPointer(&st.material);
    btTransform t;
    t.setIdentity();
    t.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(body.pose.yaw)));
    t.setOrigin(btVector3(btScalar(body.pose.x + c * centre.x - sn * centre.y), btScalar(body.pose.y + sn * centre.x + c * centre.y),
                          btScalar(hz)));
    st.placements.push_back(t);
    st.shapes.push_back(std::move(shape));
  }
  const int id = static_cast<int>(w.statics.size()) - 1;
  for (auto& shard : w.shards) w.AddStaticTo(*shard, id);
  return id;
}

int PhysicsWorld::ShardCount() {
  impl_->Layout();
  int n = 0;
  for (const auto& s : impl_->shards) n += s->robots.empty() ? 0 : 1;
  return n;
}

int PhysicsWorld::ShardOf(int robot) {
  impl_->Layout();
  return impl_->robots.at(robot)->shard;
}

std::vector<std::pair<int, int>> PhysicsWorld::OverlappingRobots(double tolerance) {
  Impl& w = *impl_;
  w.Layout();  // robots that overlap share a shard
  std::unordered_map<const btMultiBody*, int> index;
  for (std::size_t i = 0; i < w.robots.size(); ++i) index.emplace(w.robots[i]->mb, static_cast<int>(i));
  auto robot_of = [&](const btCollisionObject* o) {
    const auto* link = btMultiBodyLinkCollider::upcast(o);
    const auto it = link ? index.find(link->m_multiBody) : index.end();
    return it == index.end() ? -1 : it->second;
  };
  std::vector<std::pair<int, int>> out;
  w.ForEachDeepManifold(tolerance, [&](const btCollisionObject* o0, const btCollisionObject* o1) {
    const int a = robot_of(o0), b = robot_of(o1);
    if (a < 0 || b < 0 || a == b) return;
    const std::pair<int, int> pair{std::min(a, b), std::max(a, b)};
    if (std::find(out.begin(), out.end(), pair) == out.end()) out.push_back(pair);
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<int, int>> PhysicsWorld::OverlappingStatics(double tolerance) {
  Impl& w = *impl_;
  w.Layout();
  std::vector<std::pair<int, int>> out;
  w.ForEachDeepManifold(tolerance, [&](const btCollisionObject* o0, const btCollisionObject* o1) {
    const bool r0 = o0->getUserIndex2() == kTagRobot, r1 = o1->getUserIndex2() == kTagRobot;
    const bool s0 = o0->getUserIndex2() == kTagStatic, s1 = o1->getUserIndex2() == kTagStatic;
    if (!((r0 && s1) || (r1 && s0))) return;
    const std::pair<int, int> pair{r0 ? o0->getUserIndex() : o1->getUserIndex(), s0 ? o0->getUserIndex() : o1->getUserIndex()};
    if (std::find(out.begin(), out.end(), pair) == out.end()) out.push_back(pair);
  });
  std::sort(out.begin(), out.end());
  return out;
}

void PhysicsWorld::StepEngineOnly() {
  impl_->Layout();
  gContactBreakingThreshold = btScalar(settings_.contact_breaking_threshold);
  impl_->ForEachShard([&](Shard& s) { s.world->stepSimulation(btScalar(settings_.dt), 0, btScalar(settings_.dt)); });
}

}  // namespace formsim::sim
