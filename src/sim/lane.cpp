#include "sim/lane.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"
#include "sim/convex_hull.hpp"
#include "sim/internal/contact_event.hpp"
#include "sim/internal/units.hpp"

namespace breaksim::sim {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

btVector3 vec_bt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 from_bt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btMatrix3x3 mat_bt(const Mat3& m) { return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)}; }
Mat3 from_bt(const btMatrix3x3& m) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

// The Bullet world, timing its collision detection and its solver (both virtual steps of
// btDiscreteDynamicsWorld::internalSingleStepSimulation).
class TimedWorld : public btDiscreteDynamicsWorld {
public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  double collision_seconds = 0, solver_seconds = 0;
  void performDiscreteCollisionDetection() override {
    const auto t0 = Clock::now();
    btDiscreteDynamicsWorld::performDiscreteCollisionDetection();
    collision_seconds += seconds_since(t0);
  }
  void solveConstraints(btContactSolverInfo& info) override {
    const auto t0 = Clock::now();
    btDiscreteDynamicsWorld::solveConstraints(info);
    solver_seconds += seconds_since(t0);
  }
  // Bullet's swept boxes (SimSettings::broadphase_swept_boxes): a moving body's broadphase box
  // also covers the pose it would reach in the step at its velocity before the solver (its
  // "interpolation" transform, which nothing else here reads; Bullet's own CCD integrates its
  // own prediction).
  bool swept_boxes = true;
  // Bullet's pass before the collision detection, without its no-ops: damping at zero
  // (pow(1, dt) = 1, so the velocities are unchanged bit for bit; breaksim sets no damping) and,
  // without swept boxes, the predicted pose only they read.
  void predictUnconstraintMotion(btScalar dt) override {
    for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i) {
      btRigidBody* body = m_nonStaticRigidBodies[i];
      if (body->isStaticOrKinematicObject()) continue;
      if (body->getLinearDamping() != 0 || body->getAngularDamping() != 0) body->applyDamping(dt);
      if (swept_boxes) body->predictIntegratedTransform(dt, body->getInterpolationWorldTransform());
    }
  }
  // Bullet's pass over the boxes (btCollisionWorld::updateAabbs, updateSingleAabb). Without
  // swept boxes each box is the body's at its current pose, widened by Bullet's contact
  // breaking threshold on each side as Bullet's is, and a sleeping body's box is not
  // recomputed at every step: it does not move while it sleeps, and its box is set once more
  // when it falls asleep (update_box, after its last motion), so it is what the pass would
  // compute. (Bullet's own islands put a body to sleep only before the step's motion, after
  // its box was computed.)
  void updateAabbs() override {
    if (swept_boxes) {
      btDiscreteDynamicsWorld::updateAabbs();
      return;
    }
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      if (o->isActive() || o->isStaticObject()) update_box(o);
    }
  }
  // One body's box at its current pose (without swept boxes).
  void update_box(btCollisionObject* o) {
    const btVector3 pad(gContactBreakingThreshold, gContactBreakingThreshold, gContactBreakingThreshold);
    btVector3 lo, hi;
    o->getCollisionShape()->getAabb(o->getWorldTransform(), lo, hi);
    lo -= pad;
    hi += pad;
    // Bullet's guard for a box gone huge (a body flung away): its own pass handles it.
    if (!o->isStaticObject() && !((hi - lo).length2() < 1e12)) {
      updateSingleAabb(o);
      return;
    }
    getBroadphase()->setAabb(o->getBroadphaseHandle(), lo, hi, m_dispatcher1);
  }
  // Bullet's pass integrates every active body's whole transform (a quaternion round trip, a
  // sine and a cosine) only to compare the translation with the body's CCD threshold; the
  // sweep and its predictive manifold follow only past it. The translation is the same sum as
  // Bullet's (origin + v dt), so the same bodies reach Bullet's own per-body pass, in the same
  // order: the results are Bullet's bit for bit.
  void createPredictiveContacts(btScalar dt) override {
    releasePredictiveContacts();
    const bool ccd = getDispatchInfo().m_useContinuous;
    for (int i = 0; i < m_nonStaticRigidBodies.size(); ++i) {
      btRigidBody* body = m_nonStaticRigidBodies[i];
      body->setHitFraction(1.0);
      if (!ccd || !body->isActive() || body->isStaticOrKinematicObject()) continue;
      const btVector3& x = body->getWorldTransform().getOrigin();
      const double motion2 = ((x + body->getLinearVelocity() * dt) - x).length2();
      const double threshold2 = body->getCcdSquareMotionThreshold();
      if (threshold2 != 0 && threshold2 < motion2) createPredictiveContactsInternal(&body, 1, dt);
    }
  }
};

// A dispatcher that knows its lane (for the near callback; no global state) and may run the
// pass over the broadphase pairs itself (`dispatch_all`, else Bullet's).
class LaneDispatcher : public btCollisionDispatcher {
public:
  explicit LaneDispatcher(btCollisionConfiguration* c) : btCollisionDispatcher(c) {}
  void* lane = nullptr;
  void (*dispatch_all)(LaneDispatcher&, btOverlappingPairCache&, const btDispatcherInfo&) = nullptr;
  void dispatchAllCollisionPairs(btOverlappingPairCache* cache, const btDispatcherInfo& info, btDispatcher* d) override {
    if (dispatch_all && !info.m_deterministicOverlappingPairs) {
      dispatch_all(*this, *cache, info);
    } else {
      btCollisionDispatcher::dispatchAllCollisionPairs(cache, info, d);
    }
  }
};

// A lane's random generator as made from its seed, before any draw (Impl, and the fracture
// energy its first particle draws: Lane::first_fracture_energy).
model::Rng lane_rng(std::uint64_t seed) { return model::Rng(splitmix64(seed)); }

// Rotation angle between two orientations (rad), rounded up.
double rotation_angle(const btQuaternion& a, const btQuaternion& b) {
  const btQuaternion r = a.inverse() * b;
  const double xyz = std::sqrt(r.x() * r.x() + r.y() * r.y() + r.z() * r.z());
  return 2.0 * std::atan2(xyz, std::abs(r.w())) * (1 + 1e-12) + 1e-15;
}

}  // namespace

struct Lane::Impl {
  // One body of the lane. Bullet's body frame is the principal frame of the exact cell.
  struct Body {
    int id = 0, parent = -1, origin = 0, generation = 0;
    double size = 0.0;                 // sieve size (m)
    double size_class = 0.0;           // L used by the model (m)
    double mass = 0.0;                 // kg
    Vec3 inertia_diag = Vec3::Zero();  // principal moments (kg m^2)
    ConvexPolyhedron cell;             // exact cell in the body frame (m)
    double E0 = 0.0, En = 0.0;         // fracture energies (J/kg)
    double absorbed = 0.0;             // J/kg
    double rest_time = 0.0;            // s spent below rest thresholds
    // A body that separated from everything flies on in closed form, out of the Bullet world.
    bool ballistic = false;
    double t_free = 0.0;                                           // s
    Vec3 x0 = Vec3::Zero(), v0 = Vec3::Zero(), w0 = Vec3::Zero();  // SI at t_free
    Mat3 R0 = Mat3::Identity();
    double e_ballistic = 0.0;       // J: kinetic + potential at t_free (constant in closed form)
    btMatrix3x3 basis_at_creation;  // orientation when created (for scripted relaunches)
    std::unique_ptr<btConvexHullShape> shape;
    std::unique_ptr<btRigidBody> rb;
    // For the step bound and the pair separation bound (sim units): largest distance of a
    // collision-hull vertex from the centroid, the rotation angle accumulated over the run
    // (rad, from the actual orientations, split-impulse turns included) and the last orientation.
    double radius = 0.0;
    double turned = 0.0;
    btQuaternion q_last{0, 0, 0, 1};
    // Velocities before the current step (sim units).
    btVector3 v_pre{0, 0, 0}, w_pre{0, 0, 0};
    // Pose before the current step: where Bullet's collision detection found its contacts.
    btTransform tf_pre = btTransform::getIdentity();
    // Broke at this step: replaced once the step's events are recorded, in no further event.
    bool breaking = false;
  };

  model::Material mat;
  SimSettings s;
  std::uint64_t seed;
  model::Rng rng;
  double L_anvil;  // anvil half size (m)

  // Bullet's default pools hold 4,096 manifolds and 4,096 collision algorithms (about 5 MB,
  // written through when made): building them was 6-9 % of `validate`, whose lanes hold one
  // particle. Past the pools Bullet allocates from the heap, so the size changes no result.
  static btDefaultCollisionConstructionInfo pool_sizes() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = kPoolSize;
    info.m_defaultMaxCollisionAlgorithmPoolSize = kPoolSize;
    return info;
  }
  static constexpr int kPoolSize = 256;
  btDefaultCollisionConfiguration config{pool_sizes()};
  LaneDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  TimedWorld world{&dispatcher, &broadphase, &solver, &config};
  // Per pair of bodies (found by their ids, the anvil -1: find_pair): a lower bound on the distance
  // of the raw hulls at a reference pose, with the centroids and accumulated rotations then,
  // side a the body with the smaller id (the anvil first). What the separation test's fast path
  // reads comes first, in one cache line.
  struct alignas(64) PairBound {
    btVector3 dc{0, 0, 0};  // c_a - c_b at the reference pose
    // distance + turned_a r_a + turned_b r_b - need: the motion the bound can absorb (sim
    // units; -inf without a bound)
    double budget = -INFINITY;
    int lo = -1, hi = -1;    // the two sides' body ids in id order (the anvil -1 first)
    bool points = true;      // the manifold held points when the pair was last skipped
    double distance = -1.0;  // sim units; < 0: touching or unknown
    btVector3 ca{0, 0, 0}, cb{0, 0, 0};
    double turned_a = 0.0, turned_b = 0.0;
    // The distance the bound must exceed for the pair to be skipped (sim units).
    double need = INFINITY;
    // The pair's last separating axis: unit, from the hull of the body with the smaller id
    // toward the other, in that body's frame (body_frame_axes: fragments turning together keep
    // their gap along it) or the world frame; zero until GJK or a manifold first gives one.
    btVector3 axis{0, 0, 0};
  };
  // What the separation test's fast path reads of each side (sim units), in one compact array
  // indexed by body id + 1 (the anvil at 0), written at the start of every step for the bodies
  // in the Bullet world: the fast path then reads no collision object, body or Bullet body.
  struct FastSide {
    btVector3 c{0, 0, 0};
    double turned_r = 0.0;  // angle turned x radius
  };
  std::vector<FastSide> fast_sides;
  // The pairs' entries: one per pair of ids, made when first needed, never erased, kept in place
  // (the broadphase pairs keep pointers to theirs).
  std::deque<PairBound> pair_store;
  // Where a pair's entry is, by the pair's lower id + 1 (the anvil, -1, at 0): the larger ids it
  // has an entry with (sorted) and the entries, side by side.
  struct PairIndex {
    std::vector<int> hi;
    std::vector<PairBound*> entry;
  };
  std::vector<PairIndex> pair_index;
  // The entry of the pair (a, b) of body ids (the anvil -1), or null when it has none.
  PairBound* find_pair(int a, int b) const {
    if (a > b) std::swap(a, b);
    const size_t k = static_cast<size_t>(a + 1);
    if (k >= pair_index.size()) return nullptr;
    const PairIndex& x = pair_index[k];
    const auto it = std::lower_bound(x.hi.begin(), x.hi.end(), b);
    return it != x.hi.end() && *it == b ? x.entry[static_cast<size_t>(it - x.hi.begin())] : nullptr;
  }
  // The entry of the pair (a, b), made if it has none.
  PairBound& pair_entry(int a, int b) {
    if (PairBound* e = find_pair(a, b)) return *e;
    if (a > b) std::swap(a, b);
    const size_t k = static_cast<size_t>(a + 1);
    if (k >= pair_index.size()) pair_index.resize(k + 1);
    PairIndex& x = pair_index[k];
    const auto at = std::lower_bound(x.hi.begin(), x.hi.end(), b) - x.hi.begin();
    PairBound& e = pair_store.emplace_back();
    x.hi.insert(x.hi.begin() + at, b);
    x.entry.insert(x.entry.begin() + at, &e);
    return e;
  }
  btManifoldArray manifold_scratch;
  std::unique_ptr<btBoxShape> anvil_shape;
  std::unique_ptr<btRigidBody> anvil;
  double anvil_mass = 0.0;
  btTransform anvil_tf_pre = btTransform::getIdentity();  // the anvil before the step

  std::vector<std::unique_ptr<Body>> bodies;  // in creation order (deterministic)
  int next_id = 0;
  double t = 0.0;
  double last_dt = 0.0;  // the last step (s)
  std::uint64_t nsteps = 0;
  std::vector<ContactEvent> events;
  std::vector<FinesRecord> fines;
  double fines_mass = 0.0, initial_mass = 0.0, max_mass_error = 0.0;
  double energy_created = 0.0, replacement_created = 0.0, fines_energy = 0.0;
  double last_energy = NAN;
  // Pairs touching at the last step, with their mean contact normal (unit, sim frame, pushing
  // the first body away from the second) and Bullet's deepest penetration then (sim units).
  struct ContactAxis {
    btVector3 n{0, 0, 0};
    double depth = 0.0;
  };
  std::map<std::pair<int, int>, ContactAxis> in_contact;
  std::vector<int> touching;  // per body index: touching anything
  int broken = 0;
  LaneTiming timing;
  std::vector<Body*> by_id;  // id -> body (nullptr once broken)
  bool collect_progeny = false;
  bool verify_skips = false;  // test aid: GJK checks every skipped narrowphase call

  Impl(const model::Material& m, const SimSettings& st, std::uint64_t sd, bool with_anvil, double half, double amass)
      : mat(m), s(st), seed(sd), rng(lane_rng(sd)), L_anvil(half), anvil_mass(amass) {
    world.setGravity(btVector3(0, 0, -s.gravity * units::kAcceleration));
    // Set before any proxy exists: a moving body's box in the broadphase tree reaches ahead of
    // its motion (settings.hpp), so the tree re-inserts it less often.
    broadphase.m_prediction = s.broadphase_prediction;
    world.swept_boxes = s.broadphase_swept_boxes;
    btContactSolverInfo& si = world.getSolverInfo();
    si.m_numIterations = s.solver_iterations;
    si.m_splitImpulse = 1;
    si.m_splitImpulsePenetrationThreshold = 0;  // engine-notes: restitution and spawning correct
    si.m_restitutionVelocityThreshold = units::velocity_to_sim(s.restitution_velocity_threshold);
    si.m_linearSlop = 0;
    // Bullet's residual is the largest squared velocity change of a row in an iteration (sim units).
    si.m_leastSquaresResidualThreshold = std::pow(units::velocity_to_sim(s.solver_tolerance), 2);
    dispatcher.lane = this;
    dispatcher.setNearCallback(&Impl::near_callback);
    dispatcher.dispatch_all = &Impl::dispatch_all;
    if (with_anvil) {
      const double h = units::length_to_sim(half);
      // Top face at z = 0; thickness h/2.
      anvil_shape = std::make_unique<btBoxShape>(btVector3(h, h, 0.25 * h));
      anvil_shape->setMargin(std::min(0.05 * h, units::length_to_sim(s.margin_fraction * s.d_min)));
      anvil_shape->initializePolyhedralFeatures();
      btVector3 inertia(0, 0, 0);
      const double am = anvil_mass;
      if (am > 0) anvil_shape->calculateLocalInertia(am, inertia);
      btRigidBody::btRigidBodyConstructionInfo ci(am, nullptr, anvil_shape.get(), inertia);
      ci.m_startWorldTransform.setIdentity();
      ci.m_startWorldTransform.setOrigin(btVector3(0, 0, -0.25 * h));
      ci.m_restitution = std::sqrt(s.restitution);  // Bullet multiplies the pair's restitutions
      ci.m_friction = std::sqrt(s.friction);
      anvil = std::make_unique<btRigidBody>(ci);
      anvil->setUserIndex(-1);
      anvil->setContactProcessingThreshold(0);
      if (am > 0) anvil->setActivationState(DISABLE_DEACTIVATION);
      world.addRigidBody(anvil.get());
    }
  }

  ~Impl() {
    for (auto& b : bodies)
      if (!b->ballistic) world.removeRigidBody(b->rb.get());
    if (anvil) world.removeRigidBody(anvil.get());
  }

  // Creates a body from an exact cell given in some frame F, with F -> world = (R, t).
  // build = false: recorded only (a collected fragment), not built as a Bullet body.
  // fragment = true: the collision hull is capped at fragment_hull_vertices too.
  Body& create(const ConvexPolyhedron& cell_in_F, const Mat3& R, const Vec3& tr, double density, bool build = true,
               bool fragment = false) {
    const MassProperties mp = mass_properties(cell_in_F);
    if (!(mp.volume > 0)) throw InputError("body with non-positive volume");
    const PrincipalFrame pf = principal_frame(mp.inertia_per_density);
    auto b = std::make_unique<Body>();
    b->id = next_id++;
    b->mass = density * mp.volume;
    b->inertia_diag = density * pf.moments;
    // Cell in the principal frame.
    b->cell = cell_in_F;
    for (Vec3& v : b->cell.vertices) v = pf.axes.transpose() * (v - mp.centroid);
    b->size = sieve_size(b->cell);
    if (static_cast<size_t>(b->id) >= by_id.size()) by_id.resize(static_cast<size_t>(b->id) + 1, nullptr);
    by_id[static_cast<size_t>(b->id)] = b.get();
    if (!build) {
      // Recorded, not built: it flies on in closed form from here (the caller sets v0, w0).
      b->ballistic = true;
      b->t_free = t;
      b->R0 = R * pf.axes;
      b->x0 = R * mp.centroid + tr;
      b->basis_at_creation = mat_bt(b->R0);
      bodies.push_back(std::move(b));
      return *bodies.back();
    }
    int cap = s.max_hull_vertices;
    if (fragment && s.fragment_hull_vertices > 0)
      cap = cap > 0 ? std::min(cap, s.fragment_hull_vertices) : s.fragment_hull_vertices;
    const ConvexPolyhedron hull = simplify_hull(b->cell, cap);
    b->shape = std::make_unique<btConvexHullShape>();
    for (const Vec3& v : hull.vertices) b->shape->addPoint(vec_bt(v * units::kLength), false);
    b->shape->recalcLocalAabb();
    // With polyhedral features Bullet clips the raw hulls against each other: the margin only
    // widens the detection band, it does not inflate the contact surface.
    b->shape->setMargin(units::length_to_sim(s.margin_fraction * b->size));
    b->shape->initializePolyhedralFeatures();
    const Vec3 I = units::inertia_to_sim(1.0) * b->inertia_diag;
    btRigidBody::btRigidBodyConstructionInfo ci(b->mass, nullptr, b->shape.get(), vec_bt(I));
    btTransform tf;
    tf.setBasis(mat_bt(R * pf.axes));
    tf.setOrigin(vec_bt(units::kLength * (R * mp.centroid + tr)));
    ci.m_startWorldTransform = tf;
    b->basis_at_creation = tf.getBasis();
    ci.m_restitution = std::sqrt(s.restitution);
    ci.m_friction = std::sqrt(s.friction);
    b->rb = std::make_unique<btRigidBody>(ci);
    b->rb->setUserIndex(b->id);
    b->rb->setUserPointer(b.get());
    for (const Vec3& v : hull.vertices) b->radius = std::max(b->radius, units::length_to_sim(v.norm()));
    b->q_last = b->rb->getOrientation();
    b->rb->setContactProcessingThreshold(0);
    b->rb->setSleepingThresholds(0, 0);  // sleeping is decided here (rest_time), not by Bullet's timer
    b->rb->setCcdMotionThreshold(units::length_to_sim(0.25 * b->size));
    b->rb->setCcdSweptSphereRadius(units::length_to_sim(0.2 * b->size));
    world.addRigidBody(b->rb.get());
    bodies.push_back(std::move(b));
    return *bodies.back();
  }

  Body* find(int id) { return id >= 0 && static_cast<size_t>(id) < by_id.size() ? by_id[static_cast<size_t>(id)] : nullptr; }

  Vec3 centroid(const Body& b) const {
    return b.rb ? Vec3(from_bt(b.rb->getCenterOfMassPosition()) / units::kLength) : state(b).x;
  }

  struct State {
    Vec3 x, v, w;  // SI
    Mat3 R;
  };
  // Current state of a body, SI; ballistic bodies in closed form (constant spin).
  State state(const Body& b) const {
    if (!b.ballistic) {
      return {centroid(b), from_bt(b.rb->getLinearVelocity()) / units::kVelocity, from_bt(b.rb->getAngularVelocity()),
              from_bt(b.rb->getWorldTransform().getBasis())};
    }
    const double dt = t - b.t_free;
    const Vec3 g(0, 0, -s.gravity);
    const double wn = b.w0.norm();
    const Mat3 spin = wn > 0 ? Eigen::AngleAxisd(wn * dt, b.w0 / wn).toRotationMatrix() : Mat3::Identity();
    return {b.x0 + b.v0 * dt + 0.5 * g * dt * dt, b.v0 + g * dt, b.w0, spin * b.R0};
  }

  // Outside the anvil's footprint by more than its radius on an axis along which it moves away
  // (or no anvil): only other bodies can deflect it back (SI state, sim-unit radius).
  bool beyond_anvil(const Body& b) const {
    if (!anvil) return true;
    if (anvil_mass > 0) return false;
    const State st = state(b);
    const double r = units::length_to_si(b.radius);
    for (int k = 0; k < 2; ++k) {
      if (std::abs(st.x[k]) > L_anvil + r && st.x[k] * st.v[k] >= 0) return true;
    }
    return false;
  }

  bool touches(const Body& b) const { return static_cast<size_t>(b.id) < touching.size() && touching[static_cast<size_t>(b.id)]; }

  // Takes bodies that separated from everything out of the Bullet world: they fly on in closed
  // form. Separated: no contact, no other body's box within 10 % of its size, and moving up
  // or off the anvil. The box test is a sweep over the boxes sorted by their lower x bound:
  // O(N log N + candidates) per step instead of O(N^2). Bodies are visited and released in
  // creation order, and a body released earlier in the pass no longer counts as a neighbour,
  // exactly as in a plain double loop.
  struct Box {
    btVector3 lo, hi;
    Body* b;
  };
  std::vector<Box> boxes;                                   // reused between steps
  std::vector<std::pair<Body*, State>> release_candidates;  // reused between steps
  void release_separated() {
    // The tests of a body alone come first (they read no other body); the boxes are built and
    // sorted only when some body passes them. The bodies are then tested against the others'
    // boxes in the same order as before, a body released earlier in the pass no longer counting
    // as a neighbour, so the same bodies are released at the same steps.
    release_candidates.clear();
    const bool fixed_anvil = anvil && anvil_mass == 0.0;
    for (auto& b : bodies) {
      if (b->ballistic || !b->rb->isActive() || touches(*b)) continue;
      const State st = state(*b);
      // Off a fixed anvil for good: past its edge by more than its radius and moving away (free
      // flight cannot bring it back to the side), or below the anvil and falling. (Until
      // 2026-12-20 a body whose centroid had just left the footprint was released even when
      // flying back toward the side, and then passed through it in closed form.) Without an
      // anvil, or with a moving one, the footprint test as before.
      const bool off_anvil =
          fixed_anvil ? beyond_anvil(*b) || (st.x.z() + units::length_to_si(b->radius) < -0.5 * L_anvil && !(st.v.z() > 0))
                      : std::abs(st.x.x()) > L_anvil || std::abs(st.x.y()) > L_anvil || st.x.z() < 0;
      if (!(st.v.z() > 0) && !off_anvil) continue;
      if (!off_anvil && st.x.z() - 0.5 * b->size < 0.1 * b->size) continue;  // still at the anvil
      if (fixed_anvil && !off_anvil) {
        // Moving up beside the anvil (its bounding sphere not wholly over the top face) with part
        // of it possibly below the top face: it could still fly into the side.
        const double r = units::length_to_si(b->radius);
        const bool over_top = std::abs(st.x.x()) + r <= L_anvil && std::abs(st.x.y()) + r <= L_anvil;
        if (!over_top && st.x.z() - r <= 0) continue;
      }
      release_candidates.push_back({b.get(), st});
    }
    if (release_candidates.empty()) return;
    boxes.clear();
    double widest = 0;
    for (auto& b : bodies) {
      if (b->ballistic) continue;
      Box x;
      b->rb->getAabb(x.lo, x.hi);
      x.b = b.get();
      widest = std::max(widest, x.hi.x() - x.lo.x());
      boxes.push_back(x);
    }
    std::sort(boxes.begin(), boxes.end(),
              [](const Box& p, const Box& q) { return p.lo.x() < q.lo.x() || (p.lo.x() == q.lo.x() && p.b->id < q.b->id); });
    for (const auto& [b, st] : release_candidates) {
      btVector3 lo, hi;
      b->rb->getAabb(lo, hi);
      const double gap = units::length_to_sim(0.1 * b->size);
      // Candidates: lower x bound in [lo.x - gap - widest, hi.x + gap].
      const double x_from = lo.x() - gap - widest, x_to = hi.x() + gap;
      auto it = std::lower_bound(boxes.begin(), boxes.end(), x_from, [](const Box& p, double x) { return p.lo.x() < x; });
      bool alone = true;
      for (; it != boxes.end() && it->lo.x() <= x_to; ++it) {
        const Body* o = it->b;
        if (o == b || o->ballistic) continue;
        const btVector3 &olo = it->lo, &ohi = it->hi;
        if (lo.x() - gap <= ohi.x() && olo.x() <= hi.x() + gap && lo.y() - gap <= ohi.y() && olo.y() <= hi.y() + gap &&
            lo.z() - gap <= ohi.z() && olo.z() <= hi.z() + gap) {
          alone = false;
          break;
        }
      }
      if (!alone) continue;
      b->ballistic = true;
      b->t_free = t;
      b->x0 = st.x;
      b->v0 = st.v;
      b->w0 = st.w;
      b->R0 = st.R;
      b->e_ballistic = kinetic_energy(*b, st) + b->mass * s.gravity * st.x.z();
      world.removeRigidBody(b->rb.get());
    }
  }

  // The world vertices of a body's collision hull before the step, where the contacts were
  // found (SI).
  std::vector<Vec3> world_vertices(const Body& b) const {
    const btTransform& tf = b.tf_pre;
    const btVector3* pts = b.shape->getUnscaledPoints();
    std::vector<Vec3> out;
    out.reserve(static_cast<size_t>(b.shape->getNumPoints()));
    for (int k = 0; k < b.shape->getNumPoints(); ++k) out.push_back(from_bt(tf * pts[k]) / units::kLength);
    return out;
  }
  // The anvil before the step (SI): its top face's four corners when `n` (pushing the body
  // away from the anvil) is within 25 degrees of the face's normal, else its eight corners.
  std::vector<Vec3> anvil_vertices(const Vec3& n, bool& top_face) const {
    std::vector<Vec3> out;
    top_face = false;
    if (!anvil) return out;
    const btTransform& tf = anvil_tf_pre;
    top_face = from_bt(tf.getBasis().getColumn(2)).dot(n) > 0.9;
    // make_box lists the corners with -z first: the last four are the top face.
    const std::vector<Vec3> corners = make_box(from_bt(anvil_shape->getHalfExtentsWithMargin())).vertices;
    for (size_t k = top_face ? 4 : 0; k < corners.size(); ++k) out.push_back(from_bt(tf * vec_bt(corners[k])) / units::kLength);
    return out;
  }
  // A world point `p` (SI) before the step, carried with body b to its pose after the step.
  Vec3 after_step(const Body& b, const Vec3& p) const {
    const btVector3 local = b.tf_pre.inverse() * vec_bt(p * units::kLength);
    return from_bt(b.rb->getWorldTransform() * local) / units::kLength;
  }

  // Body b as a contact event sees it (SI): velocities before the step; its pose before the
  // step, where the contacts were found (EventPoint::Patch), or after it (the rule before).
  detail::ContactSide contact_side(const Body& b) const {
    detail::ContactSide cs;
    cs.mass = b.mass;
    cs.inertia_diag = b.inertia_diag;
    if (s.event_point == EventPoint::Patch) {
      cs.rotation = from_bt(b.tf_pre.getBasis());
      cs.centroid = from_bt(b.tf_pre.getOrigin()) / units::kLength;
    } else {
      cs.rotation = from_bt(b.rb->getWorldTransform().getBasis());
      cs.centroid = centroid(b);
    }
    cs.velocity = from_bt(b.v_pre) / units::kVelocity;
    cs.angular_velocity = from_bt(b.w_pre);
    return cs;
  }

  double kinetic_energy(const Body& b) const { return kinetic_energy(b, state(b)); }  // J
  static double kinetic_energy(const Body& b, const State& st) {                      // J
    const Vec3 w = st.R.transpose() * st.w;
    return 0.5 * b.mass * st.v.squaredNorm() + 0.5 * w.cwiseProduct(w).dot(b.inertia_diag);
  }

  // Ballistic bodies carry their energy at release: constant in closed form, no per-step pose.
  double mechanical_energy() const {
    double e = 0;
    for (const auto& b : bodies) {
      if (b->ballistic) {
        e += b->e_ballistic;
        continue;
      }
      const State st = state(*b);
      e += kinetic_energy(*b, st) + b->mass * s.gravity * st.x.z();
    }
    return e;
  }

  double body_mass() const {
    double m = 0;
    for (const auto& b : bodies) m += b->mass;
    return m;
  }

  void check_ledger() {
    if (initial_mass > 0) {
      max_mass_error = std::max(max_mass_error, std::abs(body_mass() + fines_mass - initial_mass) / initial_mass);
    }
  }

  // Replaces body `b` by its fragments. `p` the contact point and `n` the normal pushing b
  // away from the other body (world, SI); `vn` the approach speed, `inv_m` of the pair.
  void break_body(Body& b, const Vec3& p, const Vec3& n, double vn, double inv_m_pair, double t10) {
    const auto t_frag0 = Clock::now();
    const Mat3 R = from_bt(b.rb->getWorldTransform().getBasis());
    const Vec3 c = centroid(b);
    // Velocity field given to the fragments.
    Vec3 v = from_bt(b.v_pre) / units::kVelocity;
    Vec3 w = from_bt(b.w_pre);
    if (s.spawn_velocity == SpawnVelocity::PostLoading) {
      // Plastic impulse J n at p removes the normal approach: J = vn / (1/m_eff).
      const double J = vn / inv_m_pair;
      v += J * n / b.mass;
      const Vec3 rn_body = R.transpose() * (p - c).cross(J * n);
      w += R * rn_body.cwiseQuotient(b.inertia_diag);
    }
    const Vec3 w_body = R.transpose() * w;
    const double ke_parent = 0.5 * b.mass * v.squaredNorm() + 0.5 * w_body.cwiseProduct(w_body).dot(b.inertia_diag);

    fragmenter::FragmentRequest req{b.cell, mat.density, model::progeny_distribution(mat, b.size_class, t10, s.progeny_model),
                                    R.transpose() * (p - c), fragment_seed(seed, static_cast<std::uint64_t>(b.id))};
    // The scene's [fragmenter] settings with the simulation's d_min and impact_refinement.
    const fragmenter::FragmentResult fr = fragmenter::fragment(req, fragmenter_settings(s));
    timing.fragmenter += seconds_since(t_frag0);

    const int parent_id = b.id, origin = b.origin, gen = b.generation;
    const double parent_E_ratio = b.E0 > 0 ? b.En / b.E0 : 1.0;
    world.removeRigidBody(b.rb.get());
    by_id[static_cast<size_t>(b.id)] = nullptr;
    const auto it = std::find_if(bodies.begin(), bodies.end(), [&](const auto& x) { return x.get() == &b; });
    std::unique_ptr<Body> dead = std::move(*it);
    bodies.erase(it);

    double ke_frag = 0;
    for (const fragmenter::Fragment& f : fr.fragments) {
      Body& nb = create(f.cell, R, c, mat.density, !collect_progeny, true);
      nb.parent = parent_id;
      nb.origin = origin;
      nb.generation = gen + 1;
      nb.size_class = nb.size;
      nb.E0 = model::sample_fracture_energy(mat, nb.size_class, rng);
      if (s.inherit_damage) nb.E0 *= parent_E_ratio;
      nb.En = nb.E0;
      const Vec3 cf = centroid(nb);
      const Vec3 vf = v + w.cross(cf - c);
      if (nb.rb) {
        nb.rb->setLinearVelocity(vec_bt(vf * units::kVelocity));
        nb.rb->setAngularVelocity(vec_bt(w));
        nb.v_pre = nb.rb->getLinearVelocity();
        nb.w_pre = nb.rb->getAngularVelocity();
      } else {
        nb.v0 = vf;
        nb.w0 = w;
        nb.v_pre = vec_bt(vf * units::kVelocity);
        nb.w_pre = vec_bt(w);
      }
      ke_frag += kinetic_energy(nb);
      if (!nb.rb) nb.e_ballistic = kinetic_energy(nb) + nb.mass * s.gravity * cf.z();
    }
    FinesRecord rec;
    rec.origin = origin;
    rec.sizes = fr.fines.sizes;
    rec.masses = fr.fines.masses;
    fines.push_back(std::move(rec));
    fines_mass += fr.fines.mass;
    // Fines leave with the rest of the parent's kinetic energy (rigid field: shares add up).
    const double ke_fines = ke_parent - ke_frag;
    if (ke_fines < -1e-12 * ke_parent) replacement_created += -ke_fines;
    fines_energy += std::max(0.0, ke_fines) + fr.fines.mass * s.gravity * c.z();
    ++broken;
  }

  // --- contact events, after each step, in four parts: manifold walking (gather_touches),
  // event energy and damage decision (record_new_loadings, with the pure functions of
  // sim/internal/contact_event.hpp), replacement of the bodies that broke (break_body).
  using Touches = std::map<std::pair<int, int>, detail::Touch>;

  // Bullet's manifolds as one touch per pair of bodies (key: the ids, a < b, the anvil -1 as b):
  // only the points the solver used, each the midpoint of its two witness points (SI).
  Touches gather_touches() {
    Touches now;
    const int nm = dispatcher.getNumManifolds();
    for (int i = 0; i < nm; ++i) {
      btPersistentManifold* m = dispatcher.getManifoldByIndexInternal(i);
      const int ia = m->getBody0()->getUserIndex(), ib = m->getBody1()->getUserIndex();
      const double thr = m->getContactProcessingThreshold();
      for (int k = 0; k < m->getNumContacts(); ++k) {
        const btManifoldPoint& pt = m->getContactPoint(k);
        if (pt.getDistance() > thr) continue;  // only points the solver used
        // m_normalWorldOnB points from body1 (B) to body0 (A).
        int a = ia, b = ib;
        Vec3 n = from_bt(pt.m_normalWorldOnB);
        if (a == -1 || (b != -1 && b < a)) {
          std::swap(a, b);
          n = -n;
        }
        const Vec3 p = 0.5 * (from_bt(pt.getPositionWorldOnA()) + from_bt(pt.getPositionWorldOnB())) / units::kLength;
        detail::Touch& touch = now[{a, b}];
        touch.a = a;
        touch.b = b;
        touch.add(p, n, pt.getAppliedImpulse());
        touch.depth = std::max(touch.depth, units::length_to_si(-pt.getDistance()));
      }
    }
    return now;
  }

  // A body that broke in an event, with what its replacement needs (break_body's arguments).
  struct Breakage {
    Body* body;
    Vec3 p, n;  // contact point and the normal pushing the body away from the other (SI)
    double vn, inv_m, t10;
  };

  // Applies a damage decision to the body and writes it into the event's fields of that body.
  static void apply_damage(Body& body, double e, const detail::DamageDecision& d, double& before, double& after, bool& broke,
                           double& t10) {
    if (d.loaded) body.absorbed += e;
    body.En = d.fracture_energy;
    before = d.damage_before;
    after = d.damage_after;
    broke = d.broke;
    t10 = d.t10;
  }

  static detail::DamageState damage_state(const Body& b) { return {b.E0, b.En, b.size_class, b.generation}; }

  // Records the events of the new loadings (pairs touching now that were not touching at the
  // previous step) and applies their damage; returns the breakages in event order.
  std::vector<Breakage> record_new_loadings(const Touches& now) {
    std::vector<Breakage> breakages;
    const detail::DamageRule rule = detail::damage_rule(s);
    for (const auto& [key, tc] : now) {
      if (in_contact.count(key)) continue;
      Body* A = find(tc.a);
      Body* B = tc.b >= 0 ? find(tc.b) : nullptr;
      if (!A || (tc.b >= 0 && !B)) continue;
      if (A->breaking || (B && B->breaking)) continue;  // a body of this pair already broke this step
      const Vec3 n = tc.normal();
      const detail::ContactSide side_a = contact_side(*A);
      std::optional<detail::ContactSide> side_b;
      if (B) side_b = contact_side(*B);
      const double share = detail::share_of_a(mat, s, B == nullptr);
      Vec3 p = tc.point();
      std::optional<detail::Loading> l =
          detail::measure_loading(side_a, side_b ? &*side_b : nullptr, p, n, s.contact_energy, share);
      if (s.event_point == EventPoint::Patch) {
        // The patch the approach reaches within the step (at the impulse point's approach
        // speed, or the centroids' when that point separates).
        const Vec3 vrel = side_a.velocity - (side_b ? side_b->velocity : Vec3::Zero());
        const double vn = l ? l->approach_speed : std::max(0.0, -vrel.dot(n));
        bool face = false;
        const std::vector<Vec3> vb = B ? world_vertices(*B) : anvil_vertices(n, face);
        p = detail::patch_centre(world_vertices(*A), vb, n, vn * last_dt, p, face);
        l = detail::measure_loading(side_a, side_b ? &*side_b : nullptr, p, n, s.contact_energy, share);
      }
      if (!l) continue;
      ContactEvent ev;
      ev.time = t;
      ev.body_a = A->id;
      ev.body_b = B ? B->id : -1;
      ev.approach_speed = l->approach_speed;
      ev.energy = l->energy;
      ev.specific_energy_a = l->specific_energy_a;
      ev.specific_energy_b = l->specific_energy_b;
      if (detail::below_threshold(*l, s.min_specific_energy)) continue;
      apply_damage(*A, ev.specific_energy_a, detail::decide_damage(mat, rule, damage_state(*A), ev.specific_energy_a),
                   ev.damage_before_a, ev.damage_after_a, ev.broke_a, ev.t10_a);
      if (B) {
        apply_damage(*B, ev.specific_energy_b, detail::decide_damage(mat, rule, damage_state(*B), ev.specific_energy_b),
                     ev.damage_before_b, ev.damage_after_b, ev.broke_b, ev.t10_b);
      }
      events.push_back(ev);
      // break_body works in the pose after the step: the patch point, found before it, moves
      // with each body (the rule before measured the event after the step).
      const bool moved = s.event_point == EventPoint::Patch;
      if (ev.broke_a) {
        A->breaking = true;
        breakages.push_back({A, moved ? after_step(*A, p) : p, n, l->approach_speed, l->inverse_mass, ev.t10_a});
      }
      if (ev.broke_b) {
        B->breaking = true;
        breakages.push_back({B, moved ? after_step(*B, p) : p, -n, l->approach_speed, l->inverse_mass, ev.t10_b});
      }
    }
    return breakages;
  }

  void process_contacts() {
    const Touches now = gather_touches();
    touching.assign(static_cast<size_t>(next_id), 0);
    for (const auto& [key, tc] : now) {
      if (tc.a >= 0) touching[static_cast<size_t>(tc.a)] = 1;
      if (tc.b >= 0) touching[static_cast<size_t>(tc.b)] = 1;
    }
    // Replacement, in event order, once every event of the step is recorded.
    const std::vector<Breakage> broke = record_new_loadings(now);
    for (const Breakage& x : broke) break_body(*x.body, x.p, x.n, x.vn, x.inv_m, x.t10);
    broke_last_step = !broke.empty();  // in_contact below still names the parents
    in_contact.clear();
    for (const auto& [key, tc] : now) {
      const Vec3 n = tc.n.norm() > 0 ? Vec3(tc.n.normalized()) : Vec3::Zero();
      in_contact[key] = {vec_bt(n), units::length_to_sim(tc.depth)};
    }
  }

  // --- pair separation bound (narrowphase skipping)
  // The anvil's part of a pair: static, so no motion (a dynamic anvil disables the bound).
  struct Side {
    btVector3 c{0, 0, 0};
    double turned = 0.0, radius = 0.0;
  };
  // A collision object's body id (the anvil: -1).
  static int object_id(const btCollisionObject* o) {
    const Body* b = static_cast<const Body*>(o->getUserPointer());
    return b ? b->id : -1;
  }
  Side side(const btCollisionObject* o) const {
    const Body* b = static_cast<const Body*>(o->getUserPointer());
    if (!b) return {o->getWorldTransform().getOrigin(), 0.0, 0.0};
    return {b->rb->getCenterOfMassPosition(), b->turned, b->radius};
  }
  // Lower bound now on the raw-hull distance of a pair from its cached bound: every point of a
  // body moves at most |centroid displacement| + (angle turned) x radius (chord <= arc).
  static double bound_now(const PairBound& e, const Side& a, const Side& b) {
    if (!(e.distance >= 0)) return -1.0;
    const double linear = ((a.c - e.ca) - (b.c - e.cb)).length();
    return e.distance - linear - (a.turned - e.turned_a) * a.radius - (b.turned - e.turned_b) * b.radius;
  }
  // bound_now(e, a, b) > e.need without the square root (the test made for every broadphase
  // pair at every step), from the sides' centroids and angles turned x radius: the rotations'
  // share first, then the squared displacement.
  static bool bound_exceeds(const PairBound& e, const btVector3& ca, double turned_r_a, const btVector3& cb, double turned_r_b) {
    const double room = e.budget - turned_r_a - turned_r_b;
    if (!(room > 0)) return false;
    return ((ca - cb) - e.dc).length2() < room * room;
  }
  // Sets the pair's bound: `d` at the sides' current poses (sim units; < 0: none).
  static void set_bound(PairBound& e, double d, const Side& a, const Side& b) {
    e.distance = d;
    e.ca = a.c;
    e.cb = b.c;
    e.dc = a.c - b.c;
    e.turned_a = a.turned;
    e.turned_b = b.turned;
    set_budget(e, a.radius, b.radius);
  }
  // The fast path's budget from the pair's bound, `need` and the sides' radii (sim units). A
  // bound that does not exceed `need` (the narrowphase runs) gets none: the rewritten sum could
  // round to a tiny positive room at an unchanged pose, and the fast path must not skip a pair
  // whose manifold the narrowphase may just have filled.
  static void set_budget(PairBound& e, double radius_a, double radius_b) {
    e.budget = e.distance > e.need ? e.distance + e.turned_a * radius_a + e.turned_b * radius_b - e.need : -INFINITY;
  }
  // Raw-hull distance by GJK (as btConvexConvexAlgorithm measures it: margins added back, a
  // box's margin is inside its extents); -1 when the hulls overlap or GJK gives no answer.
  // `normal_on_1`, when given, receives GJK's unit normal (from o1's closest point toward o0's).
  static double gjk_distance(const btCollisionObject* o0, const btCollisionObject* o1, btVector3* normal_on_1 = nullptr) {
    const auto* s0 = static_cast<const btConvexShape*>(o0->getCollisionShape());
    const auto* s1 = static_cast<const btConvexShape*>(o1->getCollisionShape());
    btVoronoiSimplexSolver simplex;
    btGjkPairDetector gjk(s0, s1, &simplex, nullptr);
    btGjkPairDetector::ClosestPointInput in;
    in.m_transformA = o0->getWorldTransform();
    in.m_transformB = o1->getWorldTransform();
    in.m_maximumDistanceSquared = BT_LARGE_FLOAT;
    struct Result : btDiscreteCollisionDetectorInterface::Result {
      bool found = false;
      double depth = 0.0;
      btVector3 normal{0, 0, 0};
      void setShapeIdentifiersA(int, int) override {}
      void setShapeIdentifiersB(int, int) override {}
      void addContactPoint(const btVector3& n, const btVector3&, btScalar d) override {
        found = true;
        depth = d;
        normal = n;
      }
    } r;
    gjk.getClosestPoints(in, r, nullptr);
    if (!r.found) return -1.0;
    if (normal_on_1) *normal_on_1 = r.normal;
    const double m0 = s0->getShapeType() == BOX_SHAPE_PROXYTYPE ? 0.0 : s0->getMargin();
    const double m1 = s1->getShapeType() == BOX_SHAPE_PROXYTYPE ? 0.0 : s1->getMargin();
    const double d = r.depth + m0 + m1;
    return d > 0 ? d : -1.0;
  }
  // The separation test's fast path, without touching the pair's algorithm or manifold, its
  // collision objects or bodies (a cache miss each, for every broadphase pair at every step): a
  // bound that still exceeds what it must was set at a visit that skipped the pair (a visit
  // that ran the narrowphase leaves it at most `need`), and nothing has run the narrowphase
  // since; with no point in the manifold then (the caller checks `points`), separated() would
  // skip it again, with nothing to refresh.
  bool fast_skip(const PairBound& f) const {
    const FastSide& a = fast_sides[static_cast<size_t>(f.lo + 1)];
    const FastSide& b = fast_sides[static_cast<size_t>(f.hi + 1)];
    return bound_exceeds(f, a.c, a.turned_r, b.c, b.turned_r);
  }
  // True when the narrowphase of this pair can be skipped. Without band skipping: its manifold
  // is empty and a lower bound on its raw-hull distance exceeds the contact breaking threshold
  // (Bullet adds a point only below that distance), so the narrowphase could add no point. With
  // it (skip_band_pairs): no point of its manifold reached the solver and the bound is positive:
  // the narrowphase could add only points at a positive distance, which the solver ignores (the
  // contact processing threshold is 0), and the points it holds are such points. The bound is
  // refreshed when the motion since the last refresh has used it up: bounding spheres, then
  // (band skipping) the projections on a separating axis (the pair's last one, or its
  // manifold's normal) or the lowest vertex above a fixed anvil, then GJK.
  bool separated(btBroadphasePair& pair, const btCollisionObject* o0, const btCollisionObject* o1) {
    // (The fast path, fast_skip(), ran before.) The entry's sides are in id order (the anvil,
    // -1, first), whatever the broadphase's order.
    const bool swapped = object_id(o0) > object_id(o1);
    const btCollisionObject* lo_obj = swapped ? o1 : o0;
    const btCollisionObject* hi_obj = swapped ? o0 : o1;
    manifold_scratch.resizeNoInitialize(0);
    pair.m_algorithm->getAllContactManifolds(manifold_scratch);
    const bool band = s.skip_band_pairs;
    // Without band skipping, a pair's manifold is created by Bullet first (as before).
    if (manifold_scratch.size() > 1 || (manifold_scratch.size() == 0 && !band)) return false;
    const btPersistentManifold* m = manifold_scratch.size() == 1 ? manifold_scratch[0] : nullptr;
    const Body* A = static_cast<const Body*>(o0->getUserPointer());
    const Body* B = static_cast<const Body*>(o1->getUserPointer());
    if ((!A || !B) && anvil_mass > 0) return false;  // a moving anvil: no bound
    // The broadphase pair keeps a pointer to its entry (its user data, moved with the pair;
    // entries are never erased and pair_store keeps them in place), found once per pair.
    auto*& slot = reinterpret_cast<PairBound*&>(pair.m_internalInfo1);
    if (!slot) {
      slot = &pair_entry(object_id(o0), object_id(o1));
      slot->lo = object_id(lo_obj);
      slot->hi = object_id(hi_obj);
    }
    PairBound& e = *slot;
    const bool has_points = m && m->getNumContacts() > 0;
    if (has_points) {
      // With band skipping a point counts with its distance at the current poses (as Bullet's
      // refresh measures it: the body-fixed witness points along the stored normal), not the one
      // it was last stored with.
      bool solved = !band;
      const btTransform& ta = m->getBody0()->getWorldTransform();
      const btTransform& tb = m->getBody1()->getWorldTransform();
      for (int k = 0; k < m->getNumContacts() && !solved; ++k) {
        const btManifoldPoint& pt = m->getContactPoint(k);
        solved = (ta * pt.m_localPointA - tb * pt.m_localPointB).dot(pt.m_normalWorldOnB) <= m->getContactProcessingThreshold();
      }
      if (solved) {
        e.distance = -1.0;
        e.budget = -INFINITY;
        return false;
      }
    }
    // A skipped pair's manifold is refreshed as Bullet's narrowphase would at the end of the
    // call: its points get their current distances and those past the breaking threshold or
    // drifted apart are dropped, so it keeps no point of an earlier contact (with its impulse)
    // to resume with. (Refreshed only when skipped: when the narrowphase runs, Bullet adds the
    // new points before it refreshes the old ones, and which point a full manifold gives up
    // depends on that order.)
    auto skip = [&] {
      if (band && has_points) {
        manifold_scratch[0]->refreshContactPoints(m->getBody0()->getWorldTransform(), m->getBody1()->getWorldTransform());
      }
      e.points = m && m->getNumContacts() > 0;
      return true;
    };
    const Side a = side(lo_obj), b = side(hi_obj);
    const double rounding = band ? 1e-6 : 1e-9;
    const double need = (band ? 0.0 : m->getContactBreakingThreshold() * (1 + 1e-6)) + rounding * (a.radius + b.radius);
    if (need != e.need) {  // the first visit (need is a constant of the pair)
      e.need = need;
      set_budget(e, a.radius, b.radius);
    }
    if (bound_exceeds(e, a.c, a.turned * a.radius, b.c, b.turned * b.radius)) return skip();
    double d = A && B ? (a.c - b.c).length() - a.radius - b.radius : -1.0;
    if (!(d > need) && band) d = std::max(d, cheap_gap(A, B, m, e));
    if (!(d > need)) {
      btVector3 n;
      d = gjk_distance(o0, o1, &n);
      ++timing.pairs_probed;
      if (band && d > 0 && n.length2() > 0) {
        // GJK's distance is an upper bound, tight only where it converged: the bound kept is
        // the gap of the projections on GJK's normal (a lower bound for any axis), at most d.
        // The normal points from o1's closest point toward o0's; the pair's axis runs from the
        // body with the smaller id toward the other.
        n.normalize();
        d = std::min(d, -reach(o1, n) - reach(o0, -n));
        if (A && B) set_axis(e, A->id < B->id ? *A : *B, A->id < B->id ? -n : n);
      }
    }
    set_bound(e, d, a, b);
    return d > need && skip();
  }
  // The largest d . x over a collision object's raw hull (a body's hull, or the anvil's box
  // with its margin inside its extents), world frame, sim units.
  static double reach(const btCollisionObject* o, const btVector3& d) {
    const btTransform& tf = o->getWorldTransform();
    const btVector3 dl = tf.getBasis().transpose() * d;
    const auto* b = static_cast<const Body*>(o->getUserPointer());
    double m = 0;
    if (b) {
      const btVector3* pts = b->shape->getUnscaledPoints();
      m = -INFINITY;
      for (int k = 0; k < b->shape->getNumPoints(); ++k) m = std::max(m, pts[k].dot(dl));
    } else {
      const btVector3 h = static_cast<const btBoxShape*>(o->getCollisionShape())->getHalfExtentsWithMargin();
      m = std::abs(dl.x()) * h.x() + std::abs(dl.y()) * h.y() + std::abs(dl.z()) * h.z();
    }
    return m + d.dot(tf.getOrigin());
  }
  // Height of a body's lowest collision-hull vertex (sim units): over a fixed anvil, which fills
  // z <= 0, a lower bound on its distance to it.
  static double lowest_vertex_height(const Body& b) { return -reach(b.rb.get(), btVector3(0, 0, -1)); }
  // A lower bound on the distance of a body's hull from the fixed anvil's box (|x|, |y| <= h,
  // -h/2 <= z <= 0, sim units), from its bounding sphere (centroid c, radius r): the centroid's
  // distance from the box less r. Over the top face it is at most the lowest vertex's height
  // (up to rounding: the step bound uses it there only to skip bodies out of reach, as the
  // centroid's height less r did before); past the anvil's edge, where that height says nothing
  // (it is negative once the body is below the top face), it is the gap to the side.
  // The centroid c (sim units) is over the anvil's footprint and not below its bottom.
  bool over_anvil_top(const btVector3& c) const {
    const double h = units::length_to_sim(L_anvil);
    return std::abs(c.x()) <= h && std::abs(c.y()) <= h && c.z() >= -0.5 * h;
  }
  double anvil_sphere_gap(const btVector3& c, double r) const {
    const double h = units::length_to_sim(L_anvil);
    const double dx = std::max(0.0, std::abs(c.x()) - h), dy = std::max(0.0, std::abs(c.y()) - h);
    const double dz = std::max({0.0, c.z(), -0.5 * h - c.z()});
    return std::sqrt(dx * dx + dy * dy + dz * dz) - r;
  }
  // A lower bound on the raw-hull distance of a pair without GJK (sim units; -1 when none):
  // for two bodies the gap of their projections on the pair's last separating axis, or else on
  // the normal of a point of its manifold; for a body and the fixed anvil (which fills z <= 0)
  // the height of the body's lowest hull vertex.
  double cheap_gap(const Body* A, const Body* B, const btPersistentManifold* m, PairBound& e) const {
    if (!A || !B) return lowest_vertex_height(A ? *A : *B);
    const Body* lo = A->id < B->id ? A : B;
    const Body* hi = lo == A ? B : A;
    if (e.axis.isZero() && m && m->getNumContacts() > 0) {
      // m_normalWorldOnB points from body 1 toward body 0 of the manifold.
      const btVector3 n = m->getContactPoint(0).m_normalWorldOnB;
      if (n.length2() > 0) set_axis(e, *lo, (m->getBody0() == lo->rb.get() ? -n : n).normalized());
    }
    if (e.axis.isZero()) return -1.0;
    return axis_gap(*lo, *hi, axis_world(e, *lo));
  }
  // The pass over the broadphase pairs: Bullet's (the near callback for every pair, in the
  // cache's order; none is removed, as the near callback never asks for it), with what the
  // separation test's fast path reads fetched ahead: a pair's entry some pairs ahead, its two
  // sides fewer pairs ahead, once the entry has arrived. The order of the calls, so every
  // result, is Bullet's.
  static void dispatch_all(LaneDispatcher& d, btOverlappingPairCache& cache, const btDispatcherInfo& info) {
    const Impl* self = static_cast<const Impl*>(d.lane);
    btBroadphasePair* pairs = cache.getOverlappingPairArrayPtr();
    const int n = cache.getNumOverlappingPairs();
    constexpr int kEntryAhead = 16, kSidesAhead = 8;
    for (int i = 0; i < n; ++i) {
      if (i + kEntryAhead < n) __builtin_prefetch(pairs[i + kEntryAhead].m_internalInfo1);
      if (i + kSidesAhead < n) {
        // A pair's user data is null until separated() sets it to the pair's entry (Bullet's
        // pair constructor zeroes it, the hashed cache writes nothing else there), and entries
        // live as long as the lane: reading the entry's ids here is safe.
        if (const auto* f = static_cast<const PairBound*>(pairs[i + kSidesAhead].m_internalInfo1)) {
          __builtin_prefetch(&self->fast_sides[static_cast<size_t>(f->lo + 1)]);
          __builtin_prefetch(&self->fast_sides[static_cast<size_t>(f->hi + 1)]);
        }
      }
      near_callback(pairs[i], d, info);
    }
  }
  // Bullet's default near callback with the separation bound in front of the narrowphase.
  static void near_callback(btBroadphasePair& pair, btCollisionDispatcher& d, const btDispatcherInfo& info) {
    Impl* self = static_cast<Impl*>(static_cast<LaneDispatcher&>(d).lane);
    // The separation test's fast path first (see separated()): a pair it skips is skipped
    // whether or not Bullet would collide it, with nothing to refresh.
    // (Counted as skipped even when both bodies sleep and Bullet would not collide them.)
    auto skipped = [&] {
      ++self->timing.pairs_skipped;
      if (self->verify_skips) {
        ++self->timing.skips_verified;
        const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
        if (!(gjk_distance(a, static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject)) > 0)) {
          ++self->timing.skip_violations;
        }
      }
    };
    if (const auto* f = reinterpret_cast<const PairBound*>(pair.m_internalInfo1); f && !f->points && self->fast_skip(*f)) {
      skipped();
      return;
    }
    auto* o0 = static_cast<btCollisionObject*>(pair.m_pProxy0->m_clientObject);
    auto* o1 = static_cast<btCollisionObject*>(pair.m_pProxy1->m_clientObject);
    if (!d.needsCollision(o0, o1)) return;
    btCollisionObjectWrapper w0(nullptr, o0->getCollisionShape(), o0, o0->getWorldTransform(), -1, -1);
    btCollisionObjectWrapper w1(nullptr, o1->getCollisionShape(), o1, o1->getWorldTransform(), -1, -1);
    if (!pair.m_algorithm) pair.m_algorithm = d.findAlgorithm(&w0, &w1, nullptr, BT_CONTACT_POINT_ALGORITHMS);
    if (!pair.m_algorithm) return;
    if (self->s.skip_separated_pairs && self->separated(pair, o0, o1)) {
      skipped();
      return;
    }
    ++self->timing.pairs_processed;
    btManifoldResult result(&w0, &w1);
    if (info.m_dispatchFunc == btDispatcherInfo::DISPATCH_DISCRETE) {
      pair.m_algorithm->processCollision(&w0, &w1, info, &result);
    } else {
      const btScalar toi = pair.m_algorithm->calculateTimeOfImpact(o0, o1, info, &result);
      if (info.m_timeOfImpact > toi) info.m_timeOfImpact = toi;
    }
  }

  // --- time step
  // Gap of the collision hulls of A and B along the unit axis n (from A toward B): the distance
  // between their projections on n, a lower bound on their distance for any n (separating-axis
  // theorem); negative when the projections overlap (sim units).
  static double axis_gap(const Body& A, const Body& B, const btVector3& n) {
    return -reach(B.rb.get(), -n) - reach(A.rb.get(), n);
  }
  // A lower bound on the gap of a pair that is not touching, better than its bounding spheres:
  // the gap along the pair's last separating axis and, when that still lets the pair set a step
  // below `dt_limit` (through `step_of`), along GJK's axis now (kept for the next steps).
  // Pairs touching at the last step get 0 without a query (GJK gives no gap for overlapping
  // hulls).
  template <class StepOf>
  double refined_gap(Body& A, Body& B, double g, double dt_limit, const StepOf& step_of) {
    Body* lo = A.id < B.id ? &A : &B;
    Body* hi = lo == &A ? &B : &A;
    if (in_contact.count({lo->id, hi->id})) return g;
    PairBound& e = pair_entry(lo->id, hi->id);
    if (!e.axis.isZero()) {
      g = std::max(g, axis_gap(*lo, *hi, axis_world(e, *lo)));
      if (!(step_of(g) < dt_limit)) return g;
    }
    btVector3 n;
    ++timing.step_bound_probes;
    if (gjk_distance(lo->rb.get(), hi->rb.get(), &n) < 0 || !(n.length2() > 0)) return g;
    n.normalize();
    // GJK's normal points from hi's closest point toward lo's: the axis from lo to hi is -n.
    const double g_minus = axis_gap(*lo, *hi, -n), g_plus = axis_gap(*lo, *hi, n);
    set_axis(e, *lo, g_minus >= g_plus ? -n : n);
    return std::max(g, std::max(g_minus, g_plus));
  }
  // A pair's separating axis, kept in the frame of its body with the smaller id `lo`
  // (body_frame_axes) or in the world frame (world frame in and out, unit).
  void set_axis(PairBound& e, const Body& lo, const btVector3& w) const {
    e.axis = s.body_frame_axes ? lo.rb->getWorldTransform().getBasis().transpose() * w : w;
  }
  btVector3 axis_world(const PairBound& e, const Body& lo) const {
    return s.body_frame_axes ? lo.rb->getWorldTransform().getBasis() * e.axis : e.axis;
  }

  // StepBound::Approach, all in sim units. The rule before issue 10 (every body moves at most
  // max_motion_fraction f of its own size per step, spin at its rim) is kept only for bodies
  // that can reach something within the step. For a pair (two bodies, or a body and the
  // anvil) with a lower bound g on its gap (bounding spheres, the cached GJK bound, the lowest
  // hull vertex above the anvil) and a bound U on the speed at which that gap can close, the
  // pair allows the larger of
  //   (g + a) / U                  a = f x the smaller size: it penetrates by at most a, and
  //   min(own step of each body)   the old rule for both bodies;
  // the lane's step is the smallest over all pairs that can meet within max_time_step. A body
  // far from everything (and pairs moving together) no longer holds the step down, and the
  // step is never smaller than the old rule's. Free flight: the step may exceed max_time_step
  // (the cap c), up to max_free_time_step H, as long as no pair can touch within it: a pair
  // allows max(g / U_H - 2.5 c, min(c, the pair's step above)), g / U_H the earliest it can
  // touch (U_H its closing-speed bound over H): a free step ends at least 2.5 caps of approach
  // before the pair can touch, so the approach ends in capped steps as before, its first
  // contact half a step deep, not systematically at zero depth (where Bullet's first manifold
  // of a face-on contact is partial and its solver spins the body: a face-on bounce then
  // came off at 219 rad/s). A body spinning at w allows max(c, 2 f / |w|) (it
  // turns at most 2 f rad per step; the rim moves f x its size). While any active body is in
  // contact the step is at most c. With H = c this is the rule above bit for bit. U is the smallest of three bounds on the rate
  // at which the distance of two rigid bodies (velocities v, spins w, centroids c, radii r
  // of the hulls about the centroids) can decrease:
  //   |v_A - v_B| + |w_A| r_A + |w_B| r_B   (any two points), and, for both labellings,
  //   |v_A - v_B - w_B x (c_A - c_B)| + |w_A - w_B| r_A + |w_B| (|v_A - v_B| dt_max + g + a)
  // (the two rigid fields differ by the first two terms at a point of A; the witness point of
  // B is at most the distance away, and the centroids drift by |v_A - v_B| dt). Fragments
  // spawned with one rigid field have a zero first term: they do not limit each other until
  // they interact.
  static constexpr double kFreeApproachCaps = 2.5;
  struct Item {
    Body* b;
    btVector3 c, v, w;
    double lo, hi, speed, own;
    bool active;
    // For the exact pair filter of pair_steps: the speed bound relative to the lane's mean
    // velocity, |v - v_mean| + |w| r, and f x the body's size (sim units).
    double rel = 0.0, fa = 0.0;
    double wl = 0.0, wr = 0.0;  // |w| and |w| r
    // Copies of the body's radius and id: the sweep reads them for every candidate pair
    // without reaching into the body.
    double r = 0.0;
    int id = 0;
  };
  std::vector<Item> items;  // reused between steps
  // pair_steps' sweep: the items' order by lower x bound, and what its first filters read, one
  // array per quantity in that order (the filters run over a block of candidates at a time).
  struct Sweep {
    std::vector<double> lo, x, y, z, r, speed, rel, fa;
    std::vector<double> active;  // 1 or 0
    std::vector<double> keep;    // a block's filter results: nonzero where a pair passed
    void resize(size_t n) {
      for (auto* v : {&lo, &x, &y, &z, &r, &speed, &rel, &fa, &active, &keep}) v->resize(n);
    }
  };
  std::vector<size_t> order;
  Sweep sweep;
  // The sweep's first filters for item i against the items i + 1 .. e - 1 (in x order) at once,
  // branch-free (the compiler vectorises it); keep[j - i - 1] is nonzero for the pairs that pass:
  //   one of the two is active;
  //   the box test (|dy|, |dz| within the radii plus the reach over the horizon);
  //   not beyond the reach by a clear margin (squared centroid distance, no square root; the
  //   exact sphere test follows for the pairs that pass);
  //   not rejected by the exact filter on rel at `rel_dt` (a step at least the current one, or
  //   infinity for none: the filter rejects fewer pairs at a longer step, and it runs again at
  //   the current step for the pairs that pass).
  // Every rejection here is one the sweep's exact filters make (the same expressions in the same
  // order, so the same values), so the pairs that reach them, and their order, are those of a
  // plain loop over the candidates.
  static void sweep_block(Sweep& S, size_t i, size_t e, double g_free, double horizon, double rel_dt) {
    const double xa = S.x[i], ya = S.y[i], za = S.z[i], ra = S.r[i], sa = S.speed[i], act = S.active[i];
    const double rela = S.rel[i], faa = S.fa[i];
    const double* __restrict x = S.x.data();
    const double* __restrict y = S.y.data();
    const double* __restrict z = S.z.data();
    const double* __restrict r = S.r.data();
    const double* __restrict speed = S.speed.data();
    const double* __restrict active = S.active.data();
    const double* __restrict rel = S.rel.data();
    const double* __restrict fa = S.fa.data();
    double* __restrict keep = S.keep.data();
    for (size_t j = i + 1; j < e; ++j) {
      const double g_rel = act != active[j] ? g_free : 0.0;
      const double reach = (sa + speed[j] + g_rel) * horizon;
      const double rr = ra + r[j] + reach;
      const double dx = xa - x[j], dy = ya - y[j], dz = za - z[j];
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double far = rr * (1 + 1e-12);         // far beyond the rounding of |dc| - r_A - r_B
      const double a = fa[j] < faa ? fa[j] : faa;  // std::min(fa_A, fa_B), NaN included
      double k = act + active[j] > 0 ? 1.0 : 0.0;
      k = std::fabs(dy) > rr ? 0.0 : k;
      k = std::fabs(dz) > rr ? 0.0 : k;
      k = d2 > far * far ? 0.0 : k;
      k = a >= rel_dt * (rela + rel[j]) * (1 + 1e-9) ? 0.0 : k;
      keep[j - i - 1] = k;
    }
  }

  double own_step(const Body& b, const btVector3& v, const btVector3& w) const {
    const double size = units::length_to_sim(b.size);
    const double u = v.length() + 0.5 * size * w.length();
    return u > 0 ? s.max_motion_fraction * size / u : INFINITY;
  }
  bool broke_last_step = false;  // a body was replaced at the last step: its fragments touch
  bool active_contact() {
    for (const auto& entry : in_contact) {
      for (int id : {entry.first.first, entry.first.second}) {
        const Body* b = id >= 0 ? find(id) : nullptr;
        if (b && b->rb && b->rb->isActive()) return true;
      }
    }
    return false;
  }
  double choose_dt_approach(double max_dt) {
    const double cap = std::min(max_dt, s.max_time_step);
    const double H = std::min(max_dt, std::max(s.max_free_time_step, s.max_time_step));
    // While any active body is in contact (Bullet's manifold held points at the last step, even
    // if it is separating now) the whole step is capped: those contacts are solved in it.
    double dt = H > cap && (broke_last_step || active_contact()) ? cap : H;
    // How far ahead a pair must be unable to reach for a free step to ignore it: the step and
    // the 2.5 caps of approach kept after it.
    const double ahead = H > cap ? H + kFreeApproachCaps * cap : H;
    const double f = s.max_motion_fraction;
    const double g_dv = s.gravity * units::kAcceleration * H;  // speed gravity adds in the longest step
    items.clear();
    for (const auto& bp : bodies) {
      Body* b = bp.get();
      if (b->ballistic) continue;
      Item it{b,
              b->rb->getCenterOfMassPosition(),
              b->rb->getLinearVelocity(),
              b->rb->getAngularVelocity(),
              0,
              0,
              0,
              0,
              b->rb->isActive()};
      it.wl = it.w.length();
      it.wr = it.wl * b->radius;
      it.speed = it.v.length() + it.wr;
      it.own = it.active ? own_step(*b, it.v, it.w) : INFINITY;
      if (it.active && H > cap && it.wl > 0) dt = std::min(dt, std::max(cap, 2 * f / it.wl));
      it.fa = f * units::length_to_sim(b->size);
      it.r = b->radius;
      it.id = b->id;
      items.push_back(it);
      if (!it.active || !anvil) continue;
      // The anvil fills z <= 0 (top face at z = 0): the lowest hull vertex's height bounds the
      // gap, and past the anvil's edge the bounding sphere's gap to the box's side.
      double U = it.speed + g_dv;
      double Uc = U;  // the same bound within the cap (the spin's chord term is over a shorter turn)
      if (anvil_mass == 0.0 && s.anvil_normal_approach) {
        // Over the anvil's top face for the whole step (its box cannot be reached from a side):
        // only the downward speed of the lowest point closes the gap, at most the centroid's
        // downward speed (gravity's share in the step included) plus the spin at the radius
        // (axis_closing_rate: the spin's share along the anvil's normal, spin_along, over the
        // horizon and over the cap).
        const double h = units::length_to_sim(L_anvil), reach_full = b->radius + U * ahead;
        if (std::abs(it.c.x()) + reach_full < h && std::abs(it.c.y()) + reach_full < h) {
          const double descent = std::max(0.0, -it.v.z()) + g_dv;
          if (s.axis_closing_rate) {
            const btVector3 up(0, 0, 1);
            U = descent + spin_along(up, it, ahead);
            Uc = descent + spin_along(up, it, cap);
          } else {
            U = Uc = descent + it.w.length() * b->radius;
          }
        }
      }
      // The bounding sphere's gap to the anvil's box (the centroid's height less the radius over
      // the top face); 0 for a moving anvil.
      const double sphere_gap = anvil_mass == 0.0 ? anvil_sphere_gap(it.c, b->radius) : 0.0;
      if (anvil_mass == 0.0 && sphere_gap > U * ahead) continue;  // cannot reach the anvil in a step
      const double a = f * units::length_to_sim(b->size);
      // cannot limit the step, whatever its gap (the bound below at a zero gap)
      if (!(Uc > 0) || !(std::min(cap, std::max(a / Uc, it.own)) < dt)) continue;
      double gap = 0.0;
      if (anvil_mass == 0.0) {
        gap = std::max(0.0, lowest_vertex_height(*b));
        // Past the edge (or below the anvil) the side's gap; over the top face the vertex's
        // height alone, as before.
        if (!over_anvil_top(it.c)) gap = std::max(gap, sphere_gap);
      }
      double pair_dt = std::min(cap, std::max((gap + a) / Uc, it.own));
      if (H > cap && U > 0) pair_dt = std::max(gap / U - kFreeApproachCaps * cap, pair_dt);  // free until near the anvil
      dt = std::min(dt, pair_dt);
    }
    // Pairs that can meet within `horizon`: first within the cap; only if the step is still
    // longer than the cap, within H. A pair that cannot meet within the cap allows more than the
    // cap (its sphere gap exceeds its closing-rate bound times the cap), so once the step is at
    // most the cap the farther pairs cannot lower it.
    pair_steps(cap, cap, H, dt);
    if (dt > cap) pair_steps(ahead, cap, H, dt);
    return dt;
  }
  void pair_steps(double horizon, double cap, double H, double& dt) {
    const double g_free = H > cap ? s.gravity * units::kAcceleration * H : 0.0;  // toward a sleeping body
    btVector3 v_mean(0, 0, 0);
    for (const Item& it : items) v_mean += it.v;
    if (!items.empty()) v_mean /= static_cast<double>(items.size());
    for (Item& it : items) {
      const double reach = it.r + (it.speed + g_free) * horizon;
      it.lo = it.c.x() - reach;
      it.hi = it.c.x() + reach;
      it.rel = (it.v - v_mean).length() + it.wr;
    }
    // The sweep visits the items in order of their lower x bound (ties by id) and reads, for
    // every candidate pair, only a compact copy of what its first filters need (72 bytes per
    // item, in that order); the filters are exact and independent, so their order does not
    // change the result.
    order.resize(items.size());
    for (size_t k = 0; k < items.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t p, size_t q) {
      const Item &P = items[p], &Q = items[q];
      return P.lo < Q.lo || (P.lo == Q.lo && P.id < Q.id);
    });
    const size_t n = items.size();
    sweep.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const Item& it = items[order[k]];
      sweep.lo[k] = it.lo;
      sweep.x[k] = it.c.x();
      sweep.y[k] = it.c.y();
      sweep.z[k] = it.c.z();
      sweep.r[k] = it.r;
      sweep.speed[k] = it.speed;
      sweep.rel[k] = it.rel;
      sweep.fa[k] = it.fa;
      sweep.active[k] = it.active ? 1.0 : 0.0;
    }
    const Sweep& S = sweep;
    for (size_t i = 0; i < n; ++i) {
      const Item& A = items[order[i]];
      // The candidates: the items after i whose lower x bound is at most A's upper one (the
      // loop's condition, lo <= A.hi, over the sorted lower bounds).
      const auto first = S.lo.begin() + static_cast<std::ptrdiff_t>(i) + 1;
      const size_t end =
          static_cast<size_t>(std::partition_point(first, S.lo.end(), [&](double l) { return l <= A.hi; }) - S.lo.begin());
      sweep_block(sweep, i, end, g_free, horizon, dt <= cap ? dt : INFINITY);
      for (size_t j = i + 1; j < end; ++j) {
        if (S.keep[j - i - 1] == 0.0) continue;
        // Passed in sweep_block: one of the two is active, and the box test (|dy|, |dz| at most
        // the radii plus the reach). A sleeping body does not fall: an active one closes on it by
        // gravity too (free steps).
        const double g_rel = S.active[i] != S.active[j] ? g_free : 0.0;
        const double reach = (S.speed[i] + S.speed[j] + g_rel) * horizon;
        // Exact filter, once the step is at most the cap: the pair's step is at least
        // min(cap, a / U) with U <= |v_A - v_B| + |w_A| r_A + |w_B| r_B <= rel_A + rel_B, so a
        // pair with a >= dt (rel_A + rel_B) cannot lower dt (a small factor covers rounding).
        if (dt <= cap && std::min(S.fa[i], S.fa[j]) >= dt * (S.rel[i] + S.rel[j]) * (1 + 1e-9)) continue;
        const btVector3 dc(S.x[i] - S.x[j], S.y[i] - S.y[j], S.z[i] - S.z[j]);  // A.c - B.c
        const double sphere_gap = dc.length() - S.r[i] - S.r[j];
        if (sphere_gap > reach) continue;  // cannot meet within the horizon
        const Item& B = items[order[j]];
        const btVector3 dv = A.v - B.v;
        const double a = std::min(A.fa, B.fa);  // f x the smaller size
        const double dvl = dv.length();
        const double crude = dvl + A.wr + B.wr;
        const double g0 = std::max(0.0, sphere_gap);
        // The same exact filter with the pair's own crude rate: its step is at least
        // min(cap, (g0 + a) / crude).
        if (dt <= cap && g0 + a >= dt * crude * (1 + 1e-9)) continue;
        const double own = std::min(A.own, B.own);
        // U over a step of length `len` that may close the gap g and penetrate by `allowance`.
        // (The parts that do not depend on the step are computed once per pair.)
        const double dwl = (A.w - B.w).length();
        const double field_ab = (dv - B.w.cross(dc)).length() + dwl * A.r;
        const double field_ba = (dv - A.w.cross(dc)).length() + dwl * B.r;
        auto closing_rate = [&](double len, double g, double allowance) {
          const double drift = dvl * len + g + allowance;
          const double tight_ab = field_ab + B.wl * drift;
          const double tight_ba = field_ba + A.wl * drift;
          return std::min({crude, tight_ab, tight_ba});
        };
        auto pair_step = [&](double g) {
          const double U = closing_rate(cap, g, a);
          const double contact = U > 0 ? std::min(cap, std::max((g + a) / U, own)) : INFINITY;
          if (!(H > cap)) return contact;
          const double UH = closing_rate(H, g, 0.0) + g_rel;  // the earliest the pair can touch: g / UH
          return UH > 0 ? std::max(g / UH - kFreeApproachCaps * cap, contact) : INFINITY;
        };
        // The step does not decrease with g ((g + a) / U and g / UH grow with it: each term of U
        // grows with a slope |w| at most its offset over a, or over g): a pair that does not
        // limit the step with the sphere gap does not with a larger cached bound either, and its
        // bound is not looked up.
        double pair_dt = pair_step(g0);
        if (!(pair_dt < dt)) continue;
        double g = g0;
        if (s.skip_separated_pairs) {
          if (const PairBound* e = find_pair(A.id, B.id)) {
            // The entry's sides are in id order (see separated()).
            const Side sa{A.c, A.b->turned, A.r}, sb{B.c, B.b->turned, B.r};
            g = std::max(g, A.id < B.id ? bound_now(*e, sa, sb) : bound_now(*e, sb, sa));
            if (g > g0) pair_dt = pair_step(g);
          }
        }
        if (pair_dt < dt && s.refine_gaps) {
          g = refined_gap(*A.b, *B.b, g, dt, pair_step);
          pair_dt = pair_step(g);
        }
        if (pair_dt < dt && s.axis_closing_rate) pair_dt = std::max(pair_dt, axis_step(A, B, a, cap));
        dt = std::min(dt, pair_dt);
      }
    }
  }

  // The largest rate at which body X's hull can advance along the unit axis n by its spin over a
  // step of at most `len` (sim units). A point at r from the centroid turned by theta about a
  // fixed w moves along n by at most theta |n x w^| r + (1 - cos theta) r <= r (|n x w| t +
  // |w|^2 t^2 / 2). Bullet turns the body with its spin after the step's gyroscopic term (and
  // contacts): torque-free, Euler's equations give |dw/dt| <= |w|^2 / sqrt(3) (each
  // |I_j - I_k| <= I_i), so |n x w| may grow by |w|^2 t / sqrt(3) within the step. Both
  // second-order terms are covered by 1.5 |w|^2 len; never more than the arc, |w| r.
  static double spin_along(const btVector3& n, const Item& X, double len) {
    const double wn = n.cross(X.w).length();
    return X.r * std::min(X.wl, wn + 1.5 * X.wl * X.wl * len);
  }
  // axis_closing_rate: the step a pair allows along one axis n from A toward B, its contact
  // normal (touching at the last step) or its last separating axis, at most `cap`. The gap of
  // their projections on n, s_n (a lower bound on their distance when positive; its overlap an
  // upper bound on their penetration), closes at most at (v_A - v_B).n plus both spins along n.
  // The overlap along n ends the step at most at the allowance a past the pair's penetration at
  // the last step (Bullet's deepest point; 0 for a pair not touching then), as the full bound's
  // pair penetrates at most a past touching: an axis along which they overlap by more than that
  // (a stale axis, say, while they close along another) gives 0, the full bound alone.
  double axis_step(const Item& A, const Item& B, double a, double cap) const {
    const Body* lo = A.id < B.id ? A.b : B.b;
    const Body* hi = lo == A.b ? B.b : A.b;
    btVector3 n(0, 0, 0);  // from lo toward hi
    double depth = 0.0;
    if (const auto it = in_contact.find({lo->id, hi->id}); it != in_contact.end()) {
      n = -it->second.n;  // the normal pushes lo away from hi
      depth = it->second.depth;
    } else if (const PairBound* e = find_pair(lo->id, hi->id); e && !e->axis.isZero()) {
      n = axis_world(*e, *lo);
    }
    if (!(n.length2() > 0.5)) return 0.0;
    if (lo != A.b) n = -n;                                    // from A toward B
    const double room = axis_gap(*A.b, *B.b, n) + depth + a;  // how far the overlap may grow
    if (!(room > 0)) return 0.0;
    const double mu = (A.v - B.v).dot(n) + spin_along(n, A, cap) + spin_along(n, B, cap);
    if (!(mu > 0)) return cap;
    return std::min(cap, room / mu);
  }

  double choose_dt(double max_dt) {
    if (s.step_bound == StepBound::Approach) return choose_dt_approach(max_dt);
    return choose_dt_own_size(max_dt);
  }

  double choose_dt_own_size(double max_dt) const {
    // Each body moves at most max_motion_fraction of its own size per step (spin counted at
    // its rim), so contacts are resolved before any body can pass through a neighbour.
    double dt = std::min(max_dt, s.max_time_step);
    for (const auto& b : bodies) {
      if (b->ballistic || !b->rb->isActive()) continue;
      const double v =
          b->rb->getLinearVelocity().length() / units::kVelocity + 0.5 * b->size * b->rb->getAngularVelocity().length();
      if (v > 0) dt = std::min(dt, s.max_motion_fraction * b->size / v);
    }
    return dt;
  }

  void update_rest(double dt) {
    for (auto& b : bodies) {
      if (b->ballistic || !b->rb->isActive()) continue;
      const double v = b->rb->getLinearVelocity().length() / units::kVelocity;
      const double w = b->rb->getAngularVelocity().length();
      if (touches(*b) && v < s.rest_linear_speed && w < s.rest_angular_speed) {
        // Counted at most the cap per step: one long free step that ends at a contact does not
        // put the body to sleep on its first slow sample.
        b->rest_time += std::min(dt, s.max_time_step);
        if (b->rest_time >= s.rest_time) {
          b->rb->setLinearVelocity(btVector3(0, 0, 0));
          b->rb->setAngularVelocity(btVector3(0, 0, 0));
          b->rb->setActivationState(ISLAND_SLEEPING);
          if (!world.swept_boxes) world.update_box(b->rb.get());
        }
      } else {
        b->rest_time = 0;
      }
    }
  }

  double step(double max_dt) {
    const double dt_motion = choose_dt(INFINITY);
    const double dt = std::min(dt_motion, max_dt);
    if (dt_motion < s.min_time_step) {
      std::ostringstream m;
      m << "settings.min_time_step: the time step " << dt << " s fell below min_time_step (" << s.min_time_step
        << " s) at t = " << t << " s (a body too fast for its size: lower the energy, or raise max_motion_fraction or "
        << "lower min_time_step)";
      throw InputError(m.str());
    }
    // The separation test's fast path reads these during this step's collision detection: one
    // internal Bullet step per Lane::step (stepSimulation(dt, 0)), at these poses. (Sub-steps or
    // another collision pass would need them rewritten first.)
    fast_sides.resize(static_cast<size_t>(next_id) + 1);
    for (auto& b : bodies) {
      if (b->ballistic) continue;
      b->v_pre = b->rb->getLinearVelocity();
      b->w_pre = b->rb->getAngularVelocity();
      b->tf_pre = b->rb->getWorldTransform();
      fast_sides[static_cast<size_t>(b->id) + 1] = {b->tf_pre.getOrigin(), b->turned * b->radius};
    }
    if (anvil) {
      anvil_tf_pre = anvil->getWorldTransform();
      fast_sides[0] = {anvil_tf_pre.getOrigin(), 0.0};
    }
    const auto t0 = Clock::now();
    world.stepSimulation(dt, 0);  // one internal step of exactly dt
    timing.bullet += seconds_since(t0);
    timing.collision = world.collision_seconds;
    timing.solver = world.solver_seconds;
    for (auto& b : bodies) {
      if (b->ballistic) continue;
      const btQuaternion q = b->rb->getOrientation();
      b->turned += rotation_angle(b->q_last, q);
      b->q_last = q;
    }
    t += dt;
    last_dt = dt;  // the simulation keeps seconds
    ++nsteps;
    const auto t1 = Clock::now();
    const double frag_before = timing.fragmenter;
    process_contacts();
    for (const auto& b : bodies) {
      if (b->ballistic) continue;
      const btTransform& tf = b->rb->getWorldTransform();
      if (!std::isfinite(tf.getOrigin().length2()) || !std::isfinite(b->rb->getLinearVelocity().length2()) ||
          !std::isfinite(b->rb->getAngularVelocity().length2())) {
        std::ostringstream m;
        m << "the state of body " << b->id << " became NaN at t = " << t << " s (numerically unstable input: check "
          << "settings.max_time_step, max_motion_fraction, solver settings and the material)";
        throw InputError(m.str());
      }
    }
    release_separated();
    check_ledger();
    const double e = mechanical_energy() + fines_energy;
    if (std::isfinite(last_energy) && e > last_energy) energy_created += e - last_energy;
    last_energy = e;
    update_rest(dt);
    timing.breakage += seconds_since(t1) - (timing.fragmenter - frag_before);
    return dt;
  }
};

namespace {
// Settings and anvil checked before any Bullet object exists (a Poisson ratio of 1 would divide
// by zero in the contact stiffness, a NaN step never ends).
const SimSettings& checked(const SimSettings& settings, const AnvilDefinition& anvil) {
  validate_settings(settings, "lane");
  if (anvil.present && !(anvil.half_size > 0 && std::isfinite(anvil.half_size))) {
    throw InputError("lane: anvil half size must be positive");
  }
  if (!(anvil.mass >= 0 && std::isfinite(anvil.mass))) throw InputError("lane: anvil mass must be >= 0 (0 = fixed)");
  return settings;
}
}  // namespace

Lane::Lane(const model::Material& material, const SimSettings& settings, std::uint64_t seed, const AnvilDefinition& anvil)
    : impl_(std::make_unique<Impl>(material, checked(settings, anvil), seed, anvil.present, anvil.half_size, anvil.mass)) {}
Lane::~Lane() = default;

double Lane::first_fracture_energy(const model::Material& material, std::uint64_t seed, double size_class) {
  model::Rng rng = lane_rng(seed);
  return model::sample_fracture_energy(material, size_class, rng);
}

int Lane::add(const InitialBody& ib) {
  if (auto why = check_convex_polyhedron(ib.shape, 1e-6); !why.empty()) throw InputError("particle shape: " + why);
  Impl::Body& b = impl_->create(ib.shape, Mat3::Identity(), Vec3::Zero(), impl_->mat.density);
  b.origin = b.id;
  b.size_class = ib.size > 0 ? ib.size : b.size;
  b.E0 = ib.fracture_energy >= 0 ? ib.fracture_energy : model::sample_fracture_energy(impl_->mat, b.size_class, impl_->rng);
  b.En = b.E0;
  b.rb->setLinearVelocity(vec_bt(ib.velocity * units::kVelocity));
  b.rb->setAngularVelocity(vec_bt(ib.angular_velocity));
  impl_->initial_mass += b.mass;
  impl_->last_energy = NAN;
  return b.id;
}

void Lane::relaunch(int id, const Vec3& position, const Vec3& velocity, bool initial_orientation) {
  Impl::Body* b = impl_->find(id);
  if (!b) throw std::invalid_argument("relaunch: no such body");
  if (!b->rb) throw std::invalid_argument("relaunch: a collected fragment is not simulated");
  btTransform tf = b->rb->getWorldTransform();
  if (b->ballistic) {  // back into the Bullet world, in its current orientation
    tf.setBasis(mat_bt(impl_->state(*b).R));
    b->ballistic = false;
    impl_->world.addRigidBody(b->rb.get());
  }
  if (initial_orientation) tf.setBasis(b->basis_at_creation);
  tf.setOrigin(vec_bt(position * units::kLength));
  b->rb->setWorldTransform(tf);
  b->turned += M_PI;  // any change of orientation turns by at most pi: the pair bounds stay valid
  b->q_last = b->rb->getOrientation();
  b->rb->setLinearVelocity(vec_bt(velocity * units::kVelocity));
  b->rb->setAngularVelocity(btVector3(0, 0, 0));
  b->rb->activate(true);
  b->rest_time = 0;
  impl_->last_energy = NAN;  // a scripted change of state is not energy created
}

double Lane::step(double max_dt) { return impl_->step(max_dt); }
double Lane::time() const { return impl_->t; }
std::uint64_t Lane::steps() const { return impl_->nsteps; }
const std::vector<ContactEvent>& Lane::events() const { return impl_->events; }
const std::vector<FinesRecord>& Lane::fines() const { return impl_->fines; }
double Lane::fines_mass() const { return impl_->fines_mass; }
double Lane::body_mass() const { return impl_->body_mass(); }
double Lane::initial_mass() const { return impl_->initial_mass; }
double Lane::max_mass_error() const { return impl_->max_mass_error; }
double Lane::mechanical_energy() const { return impl_->mechanical_energy(); }
double Lane::kinetic_energy() const {
  double e = 0;
  for (const auto& b : impl_->bodies) e += impl_->kinetic_energy(*b);
  return e;
}
double Lane::energy_created() const { return impl_->energy_created; }
double Lane::replacement_energy_created() const { return impl_->replacement_created; }
int Lane::broken_count() const { return impl_->broken; }
const LaneTiming& Lane::timing() const { return impl_->timing; }
void Lane::set_verify_skips(bool verify) { impl_->verify_skips = verify; }

int Lane::body_count() const { return static_cast<int>(impl_->bodies.size()); }
void Lane::set_collect_progeny(bool collect) { impl_->collect_progeny = collect; }

int Lane::bodies_in_contact() const {
  int n = 0;
  for (int v : impl_->touching) n += v;
  return n;
}

bool Lane::all_asleep() const {
  for (const auto& b : impl_->bodies)
    if (!b->ballistic && b->rb->isActive()) return false;
  return true;
}

bool Lane::quiescent() const {
  const double g = impl_->s.gravity;
  const double thr = impl_->s.min_specific_energy;
  for (const auto& b : impl_->bodies) {
    if (b->ballistic || !b->rb->isActive()) continue;
    const Vec3 v = from_bt(b->rb->getLinearVelocity()) / units::kVelocity;
    if (!impl_->touches(*b) && v.z() >= 0) continue;  // flying away from the anvil: separated
    const double w = b->rb->getAngularVelocity().length();
    if (impl_->beyond_anvil(*b)) {
      // Past the anvil's edge and moving away from it: it can meet only the other bodies,
      // and they fall with it, so their relative speed and spins bound the event (J/kg).
      for (const auto& o : impl_->bodies) {
        if (o.get() == b.get() || o->ballistic) continue;
        const double u = (v - from_bt(o->rb->getLinearVelocity()) / units::kVelocity).norm() + w * b->size +
                         o->rb->getAngularVelocity().length() * o->size;
        if (u * u >= thr) return false;
      }
      continue;
    }
    // Fastest this body can meet anything: its speed, the rim speed of its spin, and the
    // speed a fall from its height adds. A pair of such bodies gives each at most u^2 (J/kg).
    const double u = v.norm() + w * b->size + std::sqrt(2.0 * g * std::max(0.0, impl_->centroid(*b).z()));
    if (u * u >= thr) return false;
  }
  return true;
}

std::vector<BodyView> Lane::bodies() const {
  std::vector<BodyView> out;
  for (const auto& b : impl_->bodies) {
    BodyView v;
    v.id = b->id;
    v.parent = b->parent;
    v.origin = b->origin;
    v.generation = b->generation;
    v.size = b->size;
    v.mass = b->mass;
    v.absorbed_specific_energy = b->absorbed;
    v.fracture_energy = b->En;
    v.initial_fracture_energy = b->E0;
    v.asleep = !b->ballistic && !b->rb->isActive();
    v.ballistic = b->ballistic;
    const Impl::State st = impl_->state(*b);
    v.position = st.x;
    v.rotation = st.R;
    v.velocity = st.v;
    v.angular_velocity = st.w;
    v.local_shape = b->cell;
    out.push_back(std::move(v));
  }
  return out;
}

std::uint64_t Lane::state_hash() const {
  Fnv1a h;
  for (const auto& b : impl_->bodies) {
    h.add(static_cast<std::int64_t>(b->id));
    if (!b->rb) {  // collected fragment: its state at spawning
      for (int i = 0; i < 3; ++i) {
        h.add(b->x0[i]);
        h.add(b->v0[i]);
        h.add(b->w0[i]);
      }
      h.add(b->mass);
      continue;
    }
    const btTransform& tf = b->rb->getWorldTransform();
    for (int i = 0; i < 3; ++i) {
      h.add(tf.getOrigin()[i]);
      h.add(b->rb->getLinearVelocity()[i]);
      h.add(b->rb->getAngularVelocity()[i]);
      for (int j = 0; j < 3; ++j) h.add(tf.getBasis()[i][j]);
    }
    h.add(b->En);
    h.add(b->mass);
    h.add(static_cast<std::int64_t>(b->ballistic));
  }
  h.add(impl_->fines_mass);
  for (const ContactEvent& e : impl_->events) {
    h.add(e.time);
    h.add(e.specific_energy_a);
    h.add(static_cast<std::int64_t>(e.body_a * 2 + e.broke_a));
  }
  return h.h;
}

}  // namespace breaksim::sim
