// `ompl-approach`: verifies that the whole probe assembly (ball, stylus, extension, head, ram, as
// the probe plugin describes them) can travel from a safe start to the probing pose with its
// orientation held fixed — or, for a transit (a request with a start), from that start to the
// point. The search space is the tip-centre position (R³); collision checks are FCL's, of the
// assembly's spheres and capsules against one BVH per body. The last move is the CMM's approach
// along the surface normal over `approach_distance`; a straight move from the start is tried
// first, then the chosen OMPL planner within its time limit. Every path is validated by
// conservative advancement (segmentCollides) before it is returned. Each request's search draws
// on random numbers of its own, seeded from `seed` and the request: a request gets the same path
// whichever process asks it, after whichever others (docs/planning.md, "Distributed runs").
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "vantage/Approach.h"
#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Solid.h"

namespace vantage::plugins {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Model = fcl::BVHModel<fcl::OBBRSSd>;
// How far above the least distance FCL's distance queries may stop (a share of it): the checks
// then advance by the distance found over 1 + this.
constexpr double kDistanceSlack = 0.25;

// FCL objects of every body, and the closed meshes among them as solids: FCL meets their
// surface only, so a part that meets no surface is tested for lying inside one.
struct Obstacles {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::unique_ptr<const solid::SolidIndex> solids;
};

// The probe assembly in world orientation: shapes with poses relative to the tip centre.
class Assembly {
 public:
  Assembly(const std::vector<ProbePrimitive>& parts, const ProbeState& state, double minRadius, double maxLength,
           double ballScale) {
    const Vec3 v1 = state.tipDirection.normalized();
    const Eigen::Matrix3d toWorld = Eigen::Quaterniond::FromTwoVectors(v1, Vec3::UnitZ()).inverse().toRotationMatrix();
    for (const auto& p : parts) {
      Part part;
      part.name = p.part;
      if (p.shape == ProbePrimitive::Shape::Sphere) {
        const double r = std::max(minRadius, p.radius * (p.part == "ball" ? ballScale : 1.0));
        part.shape = std::make_shared<fcl::Sphered>(r);
        part.local = fcl::Transform3d::Identity();
        part.local.translation() = toWorld * p.from;
        part.reach = (toWorld * p.from).norm() + r;
      } else {
        const Vec3 a = toWorld * p.from;
        Vec3 b = toWorld * p.to;
        // Half-lines (a straight probe's unbounded stylus, the ram) are cut at maxLength, and
        // count towards the reach only with their near end: they leave the scene anyway.
        const bool unbounded = (b - a).norm() > maxLength;
        if (unbounded) b = a + maxLength * (b - a).normalized();
        const double len = std::max((b - a).norm(), minRadius);
        const double r = std::max(minRadius, p.radius);
        part.shape = std::make_shared<fcl::Capsuled>(r, len);
        part.local = fcl::Transform3d::Identity();
        const Vec3 axis = (b - a).norm() > 0 ? Vec3((b - a).normalized()) : v1;
        part.local.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis).toRotationMatrix();
        part.local.translation() = 0.5 * (a + b);
        part.reach = unbounded || p.part == "ram" || p.part == "head" ? a.norm() + r : std::max(a.norm(), b.norm()) + r;
      }
      parts_.push_back(std::move(part));
    }
  }
  /// Largest distance from the tip centre of anything but the ram/head's far end.
  double reach() const {
    double r = 0;
    for (const auto& p : parts_) r = std::max(r, p.reach);
    return r;
  }
  /// A lower bound of the least distance from any part, with the tip centre at `tip`, to any
  /// body's surface, or `cap` where all are farther; for a position `collides` found free.
  /// FCL's distance queries skip what lies beyond the least so far, and stop within
  /// kDistanceSlack of it.
  double clearance(const Vec3& tip, const Obstacles& bodies, double cap) const {
    double least = cap * (1 + kDistanceSlack);
    fcl::DistanceRequestd request;
    request.rel_err = kDistanceSlack;
    for (const auto& p : parts_) {
      const fcl::CollisionObjectd object = p.at(tip);
      for (const auto& body : bodies.objects) {
        // The boxes' distance bounds the shapes' from below: a body that far is not asked.
        if (object.getAABB().distance(body->getAABB()) >= least) continue;
        fcl::DistanceResultd result;
        result.min_distance = least;
        fcl::distance(&object, body.get(), request, result);
        least = std::min(least, std::max(result.min_distance, 0.0));
        if (least <= 0) return 0;
      }
    }
    // What FCL found is within a factor (1 + slack) of the true least distance.
    return least / (1 + kDistanceSlack);
  }

  /// The name of the first part that meets a body with the tip centre at `tip`, or null.
  const std::string* collides(const Vec3& tip, const Obstacles& bodies) const {
    for (const auto& p : parts_) {
      const fcl::CollisionObjectd object = p.at(tip);
      for (const auto& body : bodies.objects) {
        if (!object.getAABB().overlap(body->getAABB())) continue;  // apart: they cannot meet
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        if (fcl::collide(&object, body.get(), request, result) > 0) return &p.name;
      }
    }
    // No part meets a surface, so each lies wholly inside or wholly outside each solid: its
    // centre decides (docs/design.md §2, Solids).
    if (bodies.solids)
      for (const auto& p : parts_)
        if (bodies.solids->inside(tip + p.local.translation())) return &p.name;
    return nullptr;
  }

 private:
  struct Part {
    std::string name;
    std::shared_ptr<fcl::CollisionGeometryd> shape;
    fcl::Transform3d local;
    double reach = 0;
    /// The part as an FCL object with the tip centre at `tip`.
    fcl::CollisionObjectd at(const Vec3& tip) const {
      fcl::Transform3d pose = local;
      pose.translation() += tip;
      return fcl::CollisionObjectd(shape, pose);
    }
  };
  std::vector<Part> parts_;
};

// The seed of one request's search: FNV-1a over the parameter's seed and every number and name of
// the request but its scene (which the verifier holds while it is asked about), never 0 (which
// OMPL takes for "seed from the clock").
std::uint_fast32_t requestSeed(std::uint64_t seed, const ApproachRequest& req) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const void* data, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  auto vec = [&mix](const Vec3& v) {
    for (int k = 0; k < 3; ++k) {
      const double x = v[k] == 0.0 ? 0.0 : v[k];  // -0 and 0 are one request
      mix(&x, sizeof x);
    }
  };
  mix(&seed, sizeof seed);
  vec(req.point);
  vec(req.normal);
  vec(req.state.setupDirection);
  vec(req.state.tipDirection);
  const unsigned char started = req.start ? 1 : 0;
  mix(&started, 1);
  if (req.start) vec(*req.start);
  for (const auto& p : req.probe) {
    const unsigned char shape = p.shape == ProbePrimitive::Shape::Sphere ? 1 : 2;
    mix(&shape, 1);
    mix(p.part.data(), p.part.size());
    vec(p.from);
    vec(p.to);
    mix(&p.radius, sizeof p.radius);
  }
  const auto folded = static_cast<std::uint32_t>(h ^ (h >> 32));
  return folded == 0 ? 1u : folded;
}

// A sampler whose numbers come from the request's stream (the k-th sampler a search allocates
// gets the request's seed + k), not from OMPL's process-wide sequence of seeds.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

// The part that meets a body on the straight move from `from` to `to`, or null; `lastFree`, where
// given, gets the share of the move made before the first position found in collision. The
// assembly only translates, so no point of it moves farther than the tip: from a free position
// whose clearance is d, the next d of the move is free too (conservative advancement). Positions
// are checked that far apart, at least a thousandth of `step` (a graze closer than that may go
// unseen); a part that crosses no surface keeps its side of each solid, so the positions' inside
// tests hold between them.
const std::string* segmentCollides(const Assembly& a, const Obstacles& bodies, const Vec3& from, const Vec3& to, double step,
                                   double* lastFree = nullptr) {
  const double length = (to - from).norm();
  const double least = 1e-3 * step;
  double free = 0;
  for (double t = 0;;) {
    const Vec3 at = length > 0 ? Vec3(from + (to - from) * (t / length)) : from;
    if (const auto* part = a.collides(at, bodies)) {
      if (lastFree) *lastFree = length > 0 ? free / length : 0;
      return part;
    }
    free = t;
    if (t >= length) return nullptr;
    // (FCL's distances are only asked where nothing meets: its solvers leave the distance of
    // meeting shapes unset.)
    t = std::min(length, t + std::max(a.clearance(at, bodies, length - t), least));
  }
}

// OMPL's check of a planner's moves, the same as the path's final validation: a motion is valid
// where segmentCollides finds it free.
class AssemblyMotions final : public ob::MotionValidator {
 public:
  AssemblyMotions(const ob::SpaceInformationPtr& si, const Assembly& assembly, const Obstacles& bodies, double step)
      : ob::MotionValidator(si), assembly_(assembly), bodies_(bodies), step_(step) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    if (segmentCollides(assembly_, bodies_, point(s1), point(s2), step_)) {
      ++invalid_;
      return false;
    }
    ++valid_;
    return true;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& lastValid) const override {
    double free = 1;
    if (!segmentCollides(assembly_, bodies_, point(s1), point(s2), step_, &free)) {
      ++valid_;
      return true;
    }
    if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, free, lastValid.first);
    lastValid.second = free;
    ++invalid_;
    return false;
  }

 private:
  static Vec3 point(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return {v->values[0], v->values[1], v->values[2]};
  }
  const Assembly& assembly_;
  const Obstacles& bodies_;
  double step_;
};

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "RRT") return std::make_shared<og::RRT>(si);
  if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  if (name == "PRM") return std::make_shared<og::PRM>(si);
  if (name == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
  if (name == "EST") return std::make_shared<og::EST>(si);
  throw PluginError("ompl-approach: unknown planner '" + name + "'");
}

class OmplApproach final : public ApproachVerifier {
 public:
  explicit OmplApproach(const ParamValues& p)
      : planner_(p.getString("planner")), timeLimit_(p.getDouble("time_limit_s")),
        approach_(p.getDouble("approach_distance")), resolution_(p.getDouble("resolution")),
        simplify_(p.getBool("simplify")), contactTolerance_(p.getDouble("contact_tolerance")),
        retract_(p.getDouble("retract_distance")), direct_(p.getBool("direct")),
        seed_(static_cast<std::uint64_t>(p.getInt("seed"))) {
    static std::once_flag once;
    std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
  }

  ApproachResult verify(const ApproachRequest& req, const Termination& stop) override {
    if (!req.scene) throw PluginError("ompl-approach: the request has no scene");
    // A NaN normal would read as "no normal" (its norm is not > 0) and the goal be verified along
    // the tip direction (found by the conformance kit's approach suite).
    if (!req.point.allFinite() || !req.normal.allFinite() || !req.state.tipDirection.allFinite() ||
        !req.state.setupDirection.allFinite())
      throw PluginError("ompl-approach: the request has a non-finite point, normal or direction");
    for (const auto& p : req.probe)
      if (!p.from.allFinite() || !p.to.allFinite() || !std::isfinite(p.radius) || p.radius < 0)
        throw PluginError("ompl-approach: the probe's " + p.part + " has a non-finite position or a bad radius");
    ApproachResult out;
    out.planner = planner_;
    // The scene as FCL models (cached while the same scene is asked about).
    if (scene_ != req.scene) build(*req.scene);
    const Box3 box = req.scene->bounds();
    const double size = std::max(box.diagonal().norm(), 1e-9);
    const Assembly full(req.probe, req.state, 1e-6 * size, 4 * size, 1.0);
    const Assembly contact(req.probe, req.state, 1e-6 * size, 4 * size, 1.0 - contactTolerance_);
    const double step = resolution_ * size;

    // A transit: from the given start to the point, the orientation held, no move along the normal.
    if (req.start) {
      if (!req.start->allFinite()) throw PluginError("ompl-approach: the request's start is not finite");
      if (const auto* part = full.collides(*req.start, bodies_))
        return fail(out, ApproachStatus::InvalidStart, "the " + *part + " collides at the start of the transit");
      if (const auto* part = full.collides(req.point, bodies_))
        return fail(out, ApproachStatus::InvalidGoal, "the " + *part + " collides at the end of the transit");
      std::vector<Vec3> path;
      if (auto failed = route(full, *req.start, req.point, box, full.reach(), size, step, stop, "a transit",
                              requestSeed(seed_, req), path, out))
        return *failed;
      out.path = path;
      out.length = 0;
      for (std::size_t i = 0; i + 1 < path.size(); ++i) out.length += (path[i + 1] - path[i]).norm();
      out.status = ApproachStatus::Verified;
      return out;
    }

    // Goal: the probing pose; the approach starts `approach_distance` out along the normal (or
    // along the tip direction for points without a normal).
    const Vec3 n = req.normal.norm() > 0 ? Vec3(req.normal.normalized()) : Vec3(req.state.tipDirection.normalized());
    const Vec3 goal = req.point, pre = req.point + approach_ * n;
    if (const auto* part = contact.collides(goal, bodies_)) return fail(out, ApproachStatus::InvalidGoal, "the " + *part + " collides at the probing pose");
    if (const auto* part = segmentCollides(contact, bodies_, pre, goal, step))
      return fail(out, ApproachStatus::InvalidGoal, "the " + *part + " collides on the approach move along the normal");
    const Vec3 off = req.point + retract_ * n;
    if (const auto* part = segmentCollides(contact, bodies_, goal, off, step))
      return fail(out, ApproachStatus::InvalidGoal, "the " + *part + " collides on the retract move along the normal");
    // Start: out of the scene's box along the ram direction, with the probe's reach to spare.
    const Vec3 v2 = req.state.setupDirection.normalized();
    const double reach = full.reach();
    // The ray from the approach's start leaves the box through the first face it reaches.
    double exitAt = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      if (std::abs(v2[k]) < 1e-12) continue;
      const double bound = v2[k] > 0 ? box.max()[k] : box.min()[k];
      exitAt = std::min(exitAt, (bound - pre[k]) / v2[k]);
    }
    if (!std::isfinite(exitAt)) exitAt = 0;
    const Vec3 start = pre + (std::max(exitAt, 0.0) + reach + 0.05 * size) * v2;
    if (const auto* part = full.collides(start, bodies_))
      return fail(out, ApproachStatus::InvalidStart, "the " + *part + " collides at the safe start");

    std::vector<Vec3> path;
    if (auto failed = route(full, start, pre, box, reach, size, step, stop, "an approach", requestSeed(seed_, req), path, out))
      return *failed;
    path.push_back(goal);
    out.path = path;
    out.retract = {goal, off};
    out.length = 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) out.length += (path[i + 1] - path[i]).norm();
    out.status = ApproachStatus::Verified;
    return out;
  }

  std::vector<ApproachObstacle> obstacles(const Scene& scene) override {
    std::vector<ApproachObstacle> out;
    for (const auto& b : scene.bodies) {
      std::string model = asSolid(b) ? std::string("solid ") + toString(b.solid.kind)
                              : "mesh BVH (" + std::to_string(b.mesh.triangleCount()) + " triangles" +
                                    (isClosedSolid(b.mesh) ? ", closed: a solid)" : ", open: its surface)");
      out.push_back({b.name, toString(b.role), std::move(model)});
    }
    return out;
  }

 private:
  // The path from `from` to `to` for the assembly: straight where that is free (and `direct` is
  // on), else the OMPL planner's, simplified, validated by segmentCollides. The search checks
  // its moves at `step` samples first (quick; it may cut a corner between samples); a path that
  // fails the validation is searched for again with every move checked as the validation checks
  // it. A failure is the result to return.
  std::optional<ApproachResult> route(const Assembly& full, const Vec3& from, const Vec3& to, const Box3& box, double reach,
                                      double size, double step, const Termination& stop, const std::string& what,
                                      std::uint_fast32_t seed, std::vector<Vec3>& path, ApproachResult& out) const {
    if (direct_ && !segmentCollides(full, bodies_, from, to, step)) {
      out.planner = "direct";
      path = {from, to};
      return std::nullopt;
    }
    Box3 space = box;
    space.extend(from);
    space.extend(to);
    space.min().array() -= reach + 0.05 * size;
    space.max().array() += reach + 0.05 * size;
    const char* collided = nullptr;
    for (const bool sound : {false, true}) {
      path.clear();
      if (auto failed = search(full, from, to, space, step, stop, what, seed, sound, path, out)) return failed;
      collided = nullptr;
      for (std::size_t i = 0; i + 1 < path.size() && !collided; ++i)
        if (const auto* part = segmentCollides(full, bodies_, path[i], path[i + 1], step)) collided = part->c_str();
      if (!collided) return std::nullopt;
    }
    return fail(out, ApproachStatus::NoPath, std::string("the ") + collided + " collides on the path at its validation");
  }

  // One OMPL search from `from` to `to` within `space`, its random numbers from `seed`, its
  // moves checked at `step` samples or (`sound`) by segmentCollides; the path's states into
  // `path`. A failure is the result to return.
  std::optional<ApproachResult> search(const Assembly& full, const Vec3& from, const Vec3& to, const Box3& space, double step,
                                       const Termination& stop, const std::string& what, std::uint_fast32_t seed, bool sound,
                                       std::vector<Vec3>& path, ApproachResult& out) const {
    auto rv = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int k = 0; k < 3; ++k) {
      bounds.setLow(k, space.min()[k]);
      bounds.setHigh(k, space.max()[k]);
    }
    rv->setBounds(bounds);
    auto allocated = std::make_shared<std::uint_fast32_t>(0);
    rv->setStateSamplerAllocator([seed, allocated](const ob::StateSpace* sampled) -> ob::StateSamplerPtr {
      return std::make_shared<SeededSampler>(sampled, static_cast<std::uint_fast32_t>(seed + ++*allocated));
    });
    // The objects that keep a random generator of their own (the planner, its nearest-neighbour
    // structure, the path simplifier) take its seed from OMPL's process-wide sequence when they
    // are made: that sequence restarts from the request's seed, and they are all made here, one
    // request at a time.
    static std::mutex seeding;
    std::unique_lock<std::mutex> seeded(seeding);
    ompl::RNG::setSeed(seed);
    og::SimpleSetup ss(rv);
    const auto* bodies = &bodies_;
    ss.setStateValidityChecker([&full, bodies](const ob::State* s) {
      const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
      return full.collides(Vec3(v->values[0], v->values[1], v->values[2]), *bodies) == nullptr;
    });
    ss.getSpaceInformation()->setStateValidityCheckingResolution(std::min(0.5, step / std::max(rv->getMaximumExtent(), 1e-12)));
    if (sound)
      ss.getSpaceInformation()->setMotionValidator(std::make_shared<AssemblyMotions>(ss.getSpaceInformation(), full, bodies_, step));
    ob::ScopedState<> a(rv), b(rv);
    for (int k = 0; k < 3; ++k) {
      a[static_cast<unsigned>(k)] = from[k];
      b[static_cast<unsigned>(k)] = to[k];
    }
    ss.setStartAndGoalStates(a, b);
    ss.setPlanner(makePlanner(planner_, ss.getSpaceInformation()));
    ss.setup();
    seeded.unlock();
    const auto ptc = ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(timeLimit_),
                                                       ob::PlannerTerminationCondition([&stop] { return stop(); }));
    const ob::PlannerStatus status = ss.solve(ptc);
    if (stop()) throw InterruptedError("stopped while planning " + what);
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      return fail(out, status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION
                           ? ApproachStatus::Timeout
                           : ApproachStatus::NoPath,
                  std::string("no collision-free path found within ") + std::to_string(timeLimit_) + " s (" +
                      status.asString() + ")");
    }
    if (simplify_) ss.simplifySolution(std::max(0.01, 0.2 * timeLimit_));
    for (const auto* s : ss.getSolutionPath().getStates()) {
      const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
      path.emplace_back(v->values[0], v->values[1], v->values[2]);
    }
    return std::nullopt;
  }

  static ApproachResult fail(ApproachResult r, ApproachStatus status, std::string reason) {
    r.status = status;
    r.reason = std::move(reason);
    r.path.clear();
    r.retract.clear();
    r.length = 0;
    return r;
  }

  // Boxes (whose tessellation is exact) and keep-out volumes are checked as the solid primitive,
  // so their inside collides too; other bodies as their triangles, the surface that features
  // and probing points were taken from (a round cylinder would sit outside its chords), closed
  // ones as the solids those triangles bound.
  static bool asSolid(const Body& b) {
    return b.solid.kind == SolidPrimitive::Kind::Box ||
           (b.role == BodyRole::KeepOut && b.solid.kind != SolidPrimitive::Kind::None);
  }

  // Every body becomes an FCL object; none is left out.
  void build(const Scene& scene) {
    bodies_.objects.clear();
    bodies_.solids.reset();
    ObstacleSet meshes;
    scene_ = nullptr;
    for (const auto& b : scene.bodies) {
      if (asSolid(b)) {
        std::shared_ptr<fcl::CollisionGeometryd> shape;
        const Vec3& sz = b.solid.size;
        if (!(sz.array() > 0).all() || !sz.allFinite())
          throw PluginError("ompl-approach: body '" + b.name + "' has a degenerate " + toString(b.solid.kind));
        switch (b.solid.kind) {
          case SolidPrimitive::Kind::Box: shape = std::make_shared<fcl::Boxd>(sz.x(), sz.y(), sz.z()); break;
          case SolidPrimitive::Kind::Sphere: shape = std::make_shared<fcl::Sphered>(sz.x()); break;
          case SolidPrimitive::Kind::Cylinder: shape = std::make_shared<fcl::Cylinderd>(sz.x(), sz.z()); break;
          case SolidPrimitive::Kind::None: break;
        }
        fcl::Transform3d pose = fcl::Transform3d::Identity();
        pose.linear() = b.solid.pose.linear();
        pose.translation() = b.solid.pose.translation();
        bodies_.objects.push_back(std::make_unique<fcl::CollisionObjectd>(shape, pose));
        continue;
      }
      if (b.mesh.triangles.empty())
        throw PluginError("ompl-approach: body '" + b.name + "' has no triangles to check the probe against");
      auto model = std::make_shared<Model>();
      std::vector<fcl::Vector3d> v(b.mesh.vertices.begin(), b.mesh.vertices.end());
      std::vector<fcl::Triangle> t;
      for (const auto& tri : b.mesh.triangles)
        t.emplace_back(static_cast<std::size_t>(tri[0]), static_cast<std::size_t>(tri[1]), static_cast<std::size_t>(tri[2]));
      model->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
      model->addSubModel(v, t);
      model->endModel();
      bodies_.objects.push_back(std::make_unique<fcl::CollisionObjectd>(model, fcl::Transform3d::Identity()));
      meshes.bodies.push_back(&b);
    }
    bodies_.solids = std::make_unique<const solid::SolidIndex>(meshes);
    scene_ = &scene;
  }

  std::string planner_;
  double timeLimit_, approach_, resolution_;
  bool simplify_;
  double contactTolerance_, retract_;
  bool direct_;
  std::uint64_t seed_;
  const Scene* scene_ = nullptr;
  Obstacles bodies_;
};

}  // namespace

VANTAGE_PLUGINS("ompl-approach",
    factoryOf<ApproachVerifier>(
        "ompl-approach", "1.0.0",
        "Approach-path verification: the whole probe assembly (FCL) moved with its orientation fixed "
        "from a safe start to the probing pose, straight if it can, else by an OMPL planner.",
        {ParamSpec::choice("planner", "RRTConnect",
                           {"RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "KPIECE1", "EST"},
                           "OMPL planner used when the straight move from the start collides"),
         ParamSpec::real("time_limit_s", 1.0, 0.001, 3600.0, "planner time limit per point", "s"),
         ParamSpec::real("approach_distance", 5.0, 0.0, 1e6,
                         "length of the final approach move along the surface normal", "length"),
         ParamSpec::real("retract_distance", 5.0, 0.0, 1e6,
                         "length of the retract move back along the surface normal", "length"),
         ParamSpec::boolean("direct", true,
                            "try the straight move from the start before planning (off: always plan, "
                            "as the planner benchmark does)"),
         ParamSpec::real("resolution", 0.002, 1e-6, 0.5,
                         "the planner's collision-check step along its moves, as a fraction of the scene's "
                         "diagonal (the validation's least stride is a thousandth of it)"),
         ParamSpec::boolean("simplify", true, "shorten and smooth the planner's path"),
         ParamSpec::real("contact_tolerance", 0.05, 0.0, 0.5,
                         "share of the ball radius it may overlap the mesh at and near contact (a "
                         "tessellated concave surface lies inside the true one)"),
         ParamSpec::integer("seed", 1, 0, 4294967295.0,
                            "seed of the planners' random numbers: each request's search is seeded from it and the "
                            "request, so a request gets the same path in any run, on any process, after any others")},
        [](const ParamValues& p) { return new OmplApproach(p); }))

}  // namespace vantage::plugins
