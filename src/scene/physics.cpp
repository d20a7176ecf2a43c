// Bullet wrapper: convex-hull bodies on a static plane in a btDiscreteDynamicsWorld. Bullet is
// tuned for bodies of 0.05-10 units, so the world runs in decimetres (lengths and gravity x10,
// which leaves the motion in time unchanged); collision margins are 0.5 mm instead of 4 cm.
#include "scene/physics.h"

#include <LinearMath/btConvexHullComputer.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace evorec::scene {
namespace {

constexpr double kScale = 10.0;     // simulation units per metre
constexpr double kMargin = 0.0005;  // metres

btVector3 Bt(const Eigen::Vector3d& v) {
  return btVector3(btScalar(v.x()), btScalar(v.y()), btScalar(v.z()));
}
Eigen::Vector3d Ei(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform ToBt(const Pose& p) {
  const Eigen::Quaterniond q(p.R);
  return btTransform(
      btQuaternion(btScalar(q.x()), btScalar(q.y()), btScalar(q.z()), btScalar(q.w())),
      Bt(p.t * kScale));
}

Pose FromBt(const btTransform& T) {
  const btQuaternion q = T.getRotation();
  return Pose::FromQuaternion(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized(),
                              Ei(T.getOrigin()) / kScale);
}

// Volume and centroid of the tetrahedra from the first vertex to every face.
void SetMassProperties(ConvexHull& h) {
  h.volume = 0.0;
  h.centroid.setZero();
  const Eigen::Vector3d& o = h.vertices[0];
  for (const auto& f : h.faces) {
    const Eigen::Vector3d a = h.vertices[f[0]] - o, b = h.vertices[f[1]] - o,
                          c = h.vertices[f[2]] - o;
    const double v = a.dot(b.cross(c)) / 6.0;
    h.volume += v;
    h.centroid += v * (a + b + c) / 4.0;
  }
  h.centroid = h.volume > 0 ? Eigen::Vector3d(o + h.centroid / h.volume) : o;
}

// The world, its bodies and their shapes, torn down in the right order.
struct World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape plane{btVector3(0, 0, 1), 0};
  std::vector<std::unique_ptr<btConvexHullShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btBoxShape>> wall_shapes;
  std::vector<std::unique_ptr<btRigidBody>> walls;

  void RemoveWalls() {
    for (auto& b : walls) world.removeRigidBody(b.get());
    walls.clear();
  }
  ~World() {
    RemoveWalls();
    for (auto& b : bodies) world.removeRigidBody(b.get());
    if (ground) world.removeRigidBody(ground.get());
  }
};

void Populate(World& w, const std::vector<Body>& bodies, const SettleOptions& o) {
  w.world.getSolverInfo().m_numIterations = 20;
  w.world.setGravity(btVector3(0, 0, btScalar(-9.81 * kScale)));
  w.plane.setMargin(btScalar(kMargin * kScale));
  btRigidBody::btRigidBodyConstructionInfo gi(0, nullptr, &w.plane);
  gi.m_friction = btScalar(o.friction);
  gi.m_rollingFriction = gi.m_spinningFriction = btScalar(o.rolling_friction * kScale);
  gi.m_restitution = btScalar(o.restitution);
  w.ground = std::make_unique<btRigidBody>(gi);
  w.world.addRigidBody(w.ground.get());
  for (const Body& b : bodies) {
    auto shape = std::make_unique<btConvexHullShape>();
    for (const auto& v : b.hull.vertices) shape->addPoint(Bt(v * kScale), false);
    shape->recalcLocalAabb();
    shape->setMargin(btScalar(kMargin * kScale));
    // Face clipping gives whole contact patches at once instead of one GJK point per step,
    // which is what lets stacked hulls come to rest.
    shape->initializePolyhedralFeatures();
    const btScalar mass = btScalar(std::max(1e-6, o.density * b.hull.volume));
    btVector3 inertia;
    shape->calculateLocalInertia(mass, inertia);
    btRigidBody::btRigidBodyConstructionInfo ci(mass, nullptr, shape.get(), inertia);
    ci.m_startWorldTransform = ToBt(b.pose);
    ci.m_friction = btScalar(o.friction);
    ci.m_rollingFriction = ci.m_spinningFriction = btScalar(o.rolling_friction * kScale);
    ci.m_restitution = btScalar(o.restitution);
    ci.m_linearDamping = btScalar(0.1);
    ci.m_angularDamping = btScalar(0.3);
    auto body = std::make_unique<btRigidBody>(ci);
    body->setActivationState(DISABLE_DEACTIVATION);  // rest is judged below, by speed
    w.world.addRigidBody(body.get());
    w.shapes.push_back(std::move(shape));
    w.bodies.push_back(std::move(body));
  }
}

// Four static walls, 2 m high, their inner faces at x, y = +-half.
void AddWalls(World& w, double half, const SettleOptions& o) {
  const double thick = 0.05, high = 2.0;
  for (int k = 0; k < 4; ++k) {
    const bool along_x = k < 2;
    const double sign = k % 2 ? 1.0 : -1.0;
    const Eigen::Vector3d extent = along_x ? Eigen::Vector3d(thick, half + thick, high)
                                           : Eigen::Vector3d(half + thick, thick, high);
    auto shape = std::make_unique<btBoxShape>(Bt(extent * kScale));
    shape->setMargin(btScalar(kMargin * kScale));
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, shape.get());
    const Eigen::Vector3d c = along_x ? Eigen::Vector3d(sign * (half + thick), 0, high)
                                      : Eigen::Vector3d(0, sign * (half + thick), high);
    ci.m_startWorldTransform = btTransform(btQuaternion::getIdentity(), Bt(c * kScale));
    ci.m_friction = btScalar(0.2);
    auto wall = std::make_unique<btRigidBody>(ci);
    w.world.addRigidBody(wall.get());
    w.wall_shapes.push_back(std::move(shape));
    w.walls.push_back(std::move(wall));
  }
}

// Steps in windows of rest_steps until, over one window, no body moved more than rest_move or
// turned more than rest_turn (contact jitter does not add up to a displacement), or max_steps.
bool StepToRest(World& w, const SettleOptions& o, int max_steps, int* steps) {
  const btScalar dt = btScalar(o.time_step);
  for (int done = 0; done < max_steps;) {
    std::vector<btTransform> start;
    for (const auto& b : w.bodies) start.push_back(b->getWorldTransform());
    for (int n = 0; n < o.rest_steps && done < max_steps; ++n, ++done) {
      w.world.stepSimulation(dt, 0, dt);  // one fixed step, no interpolation
      ++*steps;
    }
    bool still = true;
    for (size_t i = 0; i < w.bodies.size() && still; ++i) {
      const btTransform& now = w.bodies[i]->getWorldTransform();
      const double moved = (now.getOrigin() - start[i].getOrigin()).length() / kScale;
      const double turned = now.getRotation().angleShortestPath(start[i].getRotation());
      still = moved < o.rest_move && turned < o.rest_turn;
    }
    if (still) return true;
  }
  return false;
}

double MaxPenetration(World& w) {
  w.world.performDiscreteCollisionDetection();
  double deepest = 0.0;
  btDispatcher* d = w.world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    for (int k = 0; k < m->getNumContacts(); ++k)
      deepest = std::max(deepest, -double(m->getContactPoint(k).getDistance()) / kScale);
  }
  return deepest;
}

}  // namespace

ConvexHull ComputeHull(const std::vector<Eigen::Vector3d>& points) {
  ConvexHull h;
  if (points.size() < 4) return h;
  btConvexHullComputer c;
  c.compute(points.data()->data(), int(sizeof(Eigen::Vector3d)), int(points.size()), 0, 0);
  if (c.vertices.size() < 4) return h;
  for (int i = 0; i < c.vertices.size(); ++i) h.vertices.push_back(Ei(c.vertices[i]));
  for (int f = 0; f < c.faces.size(); ++f) {
    // Each face is a loop of edges; fan it from its first vertex.
    const btConvexHullComputer::Edge* first = &c.edges[c.faces[f]];
    const uint32_t v0 = uint32_t(first->getSourceVertex());
    for (const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace();
         e->getTargetVertex() != int(v0); e = e->getNextEdgeOfFace())
      h.faces.push_back({v0, uint32_t(e->getSourceVertex()), uint32_t(e->getTargetVertex())});
  }
  if (h.faces.empty()) return ConvexHull{};
  SetMassProperties(h);
  if (h.volume < 0) {  // the computer's face loops run clockwise seen from outside
    for (auto& f : h.faces) std::swap(f[1], f[2]);
    SetMassProperties(h);
  }
  return h;
}

ConvexHull SupportHull(const std::vector<Eigen::Vector3d>& points, int directions) {
  std::vector<uint32_t> chosen;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < directions; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / directions, r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d d(r * std::cos(golden * k), r * std::sin(golden * k), z);
    uint32_t best = 0;
    for (uint32_t i = 1; i < points.size(); ++i)
      if (points[i].dot(d) > points[best].dot(d)) best = i;
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<Eigen::Vector3d> support;
  for (uint32_t i : chosen) support.push_back(points[i]);
  return ComputeHull(support);
}

double HullDistance(const ConvexHull& hull, const Eigen::Vector3d& p) {
  double d = -1e300;
  for (const auto& f : hull.faces) {
    const Eigen::Vector3d& a = hull.vertices[f[0]];
    const Eigen::Vector3d n = (hull.vertices[f[1]] - a).cross(hull.vertices[f[2]] - a);
    if (n.norm() > 1e-18) d = std::max(d, n.normalized().dot(p - a));
  }
  return d;
}

SettleResult Settle(const std::vector<Body>& bodies, const SettleOptions& o) {
  World w;
  Populate(w, bodies, o);
  SettleResult r;
  if (o.bin_half > 0) {
    AddWalls(w, o.bin_half, o);
    StepToRest(w, o, o.max_steps / 2, &r.steps);
    w.RemoveWalls();
  }
  // Bodies still creeping (a cylinder rolling in circles, a rocking ewer) after two thirds of
  // the budget get heavy damping for the rest of it.
  const int free_steps = std::max(0, (o.max_steps - r.steps) * 2 / 3);
  r.at_rest = StepToRest(w, o, free_steps, &r.steps);
  if (!r.at_rest) {
    for (auto& b : w.bodies) b->setDamping(btScalar(0.9), btScalar(0.95));
    r.at_rest = StepToRest(w, o, o.max_steps - r.steps, &r.steps);
  }
  for (const auto& b : w.bodies) r.poses.push_back(FromBt(b->getWorldTransform()));
  r.max_penetration = MaxPenetration(w);
  return r;
}

}  // namespace evorec::scene
