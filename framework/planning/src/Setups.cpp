// Setups a fixture can hold and points a CMM can probe (vantage/planning/Setups.h): resting
// poses from the convex hull (CGAL) and the centre of mass, the table and probing-angle rules,
// and the probing moves of each point, checked against every body.
#include "vantage/planning/Setups.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include "vantage/Parallel.h"
#include "vantage/planning/Inspection.h"
#include "vantage/planning/Steps.h"

namespace vantage::planning {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Hull = CGAL::Surface_mesh<Kernel::Point_3>;
namespace bg = boost::geometry;
using Point2 = bg::model::d2::point_xy<double>;
using Polygon2 = bg::model::polygon<Point2>;

Eigen::Matrix3d frameOf(const Vec3& tipDirection) {
  return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), tipDirection.normalized()).toRotationMatrix();
}

/// The lowest point of the probe's geometry at `tip` along `up`.
double lowest(std::span<const ProbePrimitive> geometry, const Vec3& tip, const Vec3& tipDirection, const Vec3& up) {
  const Eigen::Matrix3d toWorld = frameOf(tipDirection);
  double low = tip.dot(up);
  for (const auto& part : geometry) {
    const double a = (tip + toWorld * part.from).dot(up);
    const double b = part.shape == ProbePrimitive::Shape::Capsule ? (tip + toWorld * part.to).dot(up) : a;
    low = std::min(low, std::min(a, b) - part.radius);
  }
  return low;
}

double ballRadiusOf(std::span<const ProbePrimitive> geometry) {
  for (const auto& part : geometry)
    if (part.shape == ProbePrimitive::Shape::Sphere && part.part == "ball") return part.radius;
  return 0.0;
}

/// The smallest positive radius of the geometry's capsules (0 when none has one).
double smallestRadius(std::span<const ProbePrimitive> geometry) {
  double r = 0.0;
  for (const auto& part : geometry)
    if (part.radius > 0 && (r == 0.0 || part.radius < r)) r = part.radius;
  return r;
}

/// A unit vector with components within 1e-12 of zero set to zero (so that an axis pose is the axis).
Vec3 snapped(Vec3 v) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(v[k]) < 1e-12) v[k] = 0.0;
  return v.normalized();
}

}  // namespace

const char* toString(SetupSource source) {
  switch (source) {
    case SetupSource::Stable: return "stable";
    case SetupSource::Axes: return "axes";
    case SetupSource::List: return "list";
    case SetupSource::Any: return "any";
  }
  return "?";
}

std::vector<const Body*> restingBodies(const Scene& scene) {
  std::vector<const Body*> out;
  for (const auto& b : scene.bodies)
    if (b.role == BodyRole::Workpiece || b.role == BodyRole::Fixture) out.push_back(&b);
  return out;
}

Vec3 centreOfMass(const Scene& scene) {
  double volume = 0.0;
  Vec3 moment = Vec3::Zero();
  const auto bodies = restingBodies(scene);
  if (bodies.empty()) throw ProblemError("setups", "the scene has no workpiece or fixture to rest on the table");
  for (const Body* b : bodies) {
    if (!b->diagnostics.closed())
      throw ProblemError("setups", "body '" + b->name +
                                       "' is not closed, so it has no centre of mass to find its resting poses by; "
                                       "give setups: {from: axes} or {from: list, directions: [...]}");
    // Signed tetrahedra from the origin, taken about the body's first vertex for accuracy.
    const Vec3 o = b->mesh.vertices.empty() ? Vec3::Zero() : b->mesh.vertices.front();
    for (std::size_t t = 0; t < b->mesh.triangleCount(); ++t) {
      const Vec3 a = b->mesh.vertex(t, 0) - o, c1 = b->mesh.vertex(t, 1) - o, c2 = b->mesh.vertex(t, 2) - o;
      const double v = a.dot(c1.cross(c2)) / 6.0;
      volume += v;
      moment += v * ((a + c1 + c2) / 4.0 + o);
    }
  }
  if (!(volume > 0))
    throw ProblemError("setups", "the workpiece and fixtures enclose no volume (their triangles face inwards?), so they "
                                 "have no centre of mass; give setups: {from: axes} or {from: list, directions: [...]}");
  return moment / volume;
}

std::vector<RestingPose> restingPoses(const Scene& scene, double margin) {
  const Vec3 com = centreOfMass(scene);
  std::vector<Kernel::Point_3> points;
  Box3 box;
  for (const Body* b : restingBodies(scene))
    for (const auto& v : b->mesh.vertices) {
      points.emplace_back(v.x(), v.y(), v.z());
      box.extend(v);
    }
  Hull hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  if (hull.number_of_faces() < 4)
    throw ProblemError("setups", "the workpiece and fixtures are flat (their convex hull has no volume): no resting pose");
  const double size = box.diagonal().norm();
  struct Plane {
    Vec3 normal;
    double offset;
    std::vector<Vec3> corners;
  };
  std::vector<Plane> planes;
  for (const auto f : hull.faces()) {
    std::vector<Vec3> corners;
    for (const auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const auto& p = hull.point(v);
      corners.emplace_back(p.x(), p.y(), p.z());
    }
    if (corners.size() < 3) continue;
    Vec3 n = Vec3::Zero();
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) n += (corners[i] - corners[0]).cross(corners[i + 1] - corners[0]);
    if (n.norm() < 1e-300) continue;
    n.normalize();
    const double offset = n.dot(corners[0]);
    auto same = std::find_if(planes.begin(), planes.end(), [&](const Plane& p) {
      return p.normal.dot(n) > 1 - 1e-9 && std::abs(p.offset - offset) < 1e-9 * size;
    });
    if (same == planes.end()) {
      planes.push_back({n, offset, corners});
    } else {
      same->corners.insert(same->corners.end(), corners.begin(), corners.end());
    }
  }
  // Each face as a canonical polygon of the input's own vertices (the hull's triangulation, and
  // the order CGAL visits it in, may vary: the report may not), its normal by Newell's method
  // over that polygon.
  auto lexLess = [](const Vec3& a, const Vec3& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() != b.y() ? a.y() < b.y() : a.z() < b.z();
  };
  std::vector<RestingPose> out;
  for (const Plane& p : planes) {
    std::vector<Vec3> corners = p.corners;
    std::sort(corners.begin(), corners.end(), lexLess);
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    const Vec3 e1 = p.normal.unitOrthogonal(), e2 = p.normal.cross(e1);
    bg::model::multi_point<Point2> flat;
    for (const auto& c : corners) bg::append(flat, Point2(c.dot(e1), c.dot(e2)));
    Polygon2 hull2;
    bg::convex_hull(flat, hull2);
    // Back to the 3-D corners (the same arithmetic gives the same 2-D points), counter-clockwise
    // seen from outside, from the lexicographically smallest.
    std::vector<Vec3> ring;
    for (const auto& q : hull2.outer())
      for (std::size_t k = 0; k < corners.size(); ++k)
        if (corners[k].dot(e1) == q.x() && corners[k].dot(e2) == q.y()) {
          if (ring.empty() || ring.back() != corners[k]) ring.push_back(corners[k]);
          break;
        }
    if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
    if (ring.size() < 3) continue;
    Vec3 n = Vec3::Zero();
    for (std::size_t i = 0; i < ring.size(); ++i) n += ring[i].cross(ring[(i + 1) % ring.size()]);
    if (n.dot(p.normal) < 0) {
      std::reverse(ring.begin(), ring.end());
      n = -n;
    }
    std::rotate(ring.begin(), std::min_element(ring.begin(), ring.end(), lexLess), ring.end());
    n = Vec3::Zero();  // again from the canonical start: the same sum in the same order
    for (std::size_t i = 0; i < ring.size(); ++i) n += ring[i].cross(ring[(i + 1) % ring.size()]);
    const double twiceArea = n.norm();
    n /= twiceArea;
    // The centre of mass's distance from the polygon's boundary, in the polygon's plane.
    const Vec3 g = com - (com - ring[0]).dot(n) * n;
    double distance = std::numeric_limits<double>::infinity();
    bool inside = true;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Vec3& a = ring[i];
      const Vec3& b = ring[(i + 1) % ring.size()];
      const Vec3 ab = b - a;
      const double t = std::clamp((g - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      distance = std::min(distance, (g - (a + t * ab)).norm());
      inside = inside && ab.cross(g - a).dot(n) >= 0;  // left of every edge, counter-clockwise
    }
    RestingPose pose;
    pose.up = snapped(-n);
    pose.area = 0.5 * twiceArea;
    pose.comMargin = inside ? distance : -distance;
    pose.stable = pose.comMargin >= margin;
    pose.support = std::move(ring);
    out.push_back(std::move(pose));
  }
  std::sort(out.begin(), out.end(), [&lexLess](const RestingPose& a, const RestingPose& b) {
    if (a.stable != b.stable) return a.stable;
    if (a.comMargin != b.comMargin) return a.comMargin > b.comMargin;
    return lexLess(a.up, b.up);
  });
  return out;
}

namespace {

SetupDirections directionsOf(const Scene& scene, const SetupOptions& options) {
  SetupDirections out;
  out.from = options.from;
  switch (options.from) {
    case SetupSource::Stable:
      out.poses = restingPoses(scene, options.margin);
      for (const auto& p : out.poses)
        if (p.stable) out.directions.push_back(p.up);
      if (out.directions.empty()) {
        double best = -std::numeric_limits<double>::infinity();
        for (const auto& p : out.poses) best = std::max(best, p.comMargin);
        throw ProblemError("setups", "the part has no stable resting pose with the centre of mass " + std::to_string(options.margin) +
                                         " inside its support (the best is " + std::to_string(best) +
                                         "); lower setups.margin, or give setups: {from: list, directions: [...]}");
      }
      break;
    case SetupSource::Axes:
      out.directions = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
      break;
    case SetupSource::List:
      for (std::size_t i = 0; i < options.directions.size(); ++i) {
        const Vec3& d = options.directions[i];
        if (!d.allFinite() || d.norm() < 1e-12)
          throw ProblemError("setups", "setup direction " + std::to_string(i) + " is not a direction (zero or not finite)");
        out.directions.push_back(d.normalized());
      }
      if (out.directions.empty()) throw ProblemError("setups", "setups from: list needs at least one direction");
      break;
    case SetupSource::Any: break;
  }
  return out;
}

}  // namespace

SetupDirections setupDirections(const Scene& scene, const SetupOptions& options) {
  try {
    return directionsOf(scene, options);
  } catch (const ProblemError& e) {
    if (options.from != SetupSource::Stable || !options.fallBackToAny) throw;
    SetupDirections any;
    any.from = SetupSource::Any;
    // A scene of obstacles only has no part to fixture: any direction goes without saying.
    if (!restingBodies(scene).empty())
      any.warning = std::string("no stable resting pose to plan setups from (") + e.what() +
                    "); setup directions are any direction the cones propose (setups: {from: any})";
    return any;
  }
}

namespace {

/// The corners of the points' convex hull (extremes along any direction are among them), or
/// the points themselves when they span no volume.
std::vector<Vec3> hullCorners(const std::vector<Vec3>& points) {
  if (points.size() < 4) return points;
  std::vector<Kernel::Point_3> in;
  for (const auto& p : points) in.emplace_back(p.x(), p.y(), p.z());
  Hull hull;
  CGAL::convex_hull_3(in.begin(), in.end(), hull);
  if (hull.number_of_faces() < 4) return points;
  std::vector<Vec3> out;
  for (const auto v : hull.vertices()) out.emplace_back(hull.point(v).x(), hull.point(v).y(), hull.point(v).z());
  return out;
}

}  // namespace

SetupRules::SetupRules(const Scene& scene, const MachineModel& machine, const SetupOptions& options)
    : machine_(machine), maxAngleDeg_(options.maxProbeAngleDeg) {
  for (const Body* b : restingBodies(scene)) resting_.insert(resting_.end(), b->mesh.vertices.begin(), b->mesh.vertices.end());
  for (const auto& b : scene.bodies) all_.insert(all_.end(), b.mesh.vertices.begin(), b.mesh.vertices.end());
  resting_ = hullCorners(resting_);
  all_ = hullCorners(all_);
  tolerance_ = 1e-6 * scene.bounds().diagonal().norm();
}

double SetupRules::tableHeight(const Vec3& up) const {
  if (resting_.empty()) return -std::numeric_limits<double>::infinity();  // nothing rests on a table
  double h = std::numeric_limits<double>::infinity();
  for (const auto& v : resting_) h = std::min(h, v.dot(up));
  return h;
}

double SetupRules::clearanceHeight(const Vec3& up) const {
  double h = -std::numeric_limits<double>::infinity();
  for (const auto& v : all_) h = std::max(h, v.dot(up));
  return h + machine_.clearance;
}

std::optional<std::string> SetupRules::outOfVolume(const Vec3& direction) const {
  if (resting_.empty()) return std::nullopt;
  const Vec3 up = direction.normalized();
  const Vec3 u = up.unitOrthogonal(), w = up.cross(u);
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& v : resting_) {
    low = std::min(low, v.dot(up));
    high = std::max(high, v.dot(up));
  }
  const Vec3& travel = machine_.volume;
  const double height = high - low + machine_.clearance;
  const double travelWide = std::max(travel.x(), travel.y()), travelNarrow = std::min(travel.x(), travel.y());
  // The operator may turn the part about the vertical: its footprint at 0.5° steps, the one that
  // fits (or the one that comes nearest, for the message).
  double bestWide = 0, bestNarrow = 0, bestExcess = std::numeric_limits<double>::infinity();
  for (int step = 0; step < 180; ++step) {
    const double a = step * M_PI / 360;
    const Vec3 e1 = std::cos(a) * u + std::sin(a) * w, e2 = up.cross(e1);
    double l1 = std::numeric_limits<double>::infinity(), h1 = -l1, l2 = l1, h2 = -l1;
    for (const auto& v : resting_) {
      l1 = std::min(l1, v.dot(e1));
      h1 = std::max(h1, v.dot(e1));
      l2 = std::min(l2, v.dot(e2));
      h2 = std::max(h2, v.dot(e2));
    }
    const double wide = std::max(h1 - l1, h2 - l2), narrow = std::min(h1 - l1, h2 - l2);
    const double excess = std::max(wide - travelWide, narrow - travelNarrow);
    // A part as tall as the travel allows that fits at this turn fits: no need to look further
    // (the message, which would name the nearest turn, is not written).
    if (height <= travel.z() + tolerance_ && excess <= tolerance_) return std::nullopt;
    if (excess < bestExcess) {
      bestExcess = excess;
      bestWide = wide;
      bestNarrow = narrow;
    }
  }
  std::ostringstream o;
  o << std::setprecision(6) << "the part (" << bestWide << " x " << bestNarrow << " across at its best turn about the vertical, "
    << high - low << " high, " << height << " with the clearance plane) does not fit the measuring volume " << travel.x() << " x "
    << travel.y() << " x " << travel.z() << " (machine.volume)";
  return o.str();
}

double SetupRules::probeAngleDeg(const Vec3& tipDirection, const Feature& feature) {
  double worst = 0.0;
  const Vec3 v = tipDirection.normalized();
  for (const auto& p : feature.points) {
    if (p.normal.norm() < 0.5) continue;
    worst = std::max(worst, std::acos(std::clamp(v.dot(p.normal.normalized()), -1.0, 1.0)) * 180.0 / M_PI);
  }
  return worst;
}

bool SetupRules::belowTable(std::span<const ProbePrimitive> geometry, const Vec3& up, const Vec3& tipDirection,
                            const std::vector<Vec3>& tips) const {
  if (!machine_.table || resting_.empty()) return false;
  const double table = tableHeight(up) + tolerance_;
  return std::any_of(tips.begin(), tips.end(), [&](const Vec3& tip) { return lowest(geometry, tip, tipDirection, up) < table; });
}

RuleBreak SetupRules::check(const ProbeModel& probe, const Vec3& up, const ProbeState& state, const Feature& feature,
                            const std::vector<Vec3>& tips) const {
  if (probeAngleDeg(state.tipDirection, feature) > maxAngleDeg_ + 1e-9) return RuleBreak::ProbeAngle;
  if (!machine_.table || resting_.empty()) return RuleBreak::None;  // no geometry needed
  return belowTable(probe.geometry(state), up, state.tipDirection, tips) ? RuleBreak::Table : RuleBreak::None;
}

RuleBreak SetupRules::check(std::span<const ProbePrimitive> geometry, const Vec3& up, const ProbeState& state,
                            const Feature& feature, const std::vector<Vec3>& tips) const {
  if (probeAngleDeg(state.tipDirection, feature) > maxAngleDeg_ + 1e-9) return RuleBreak::ProbeAngle;
  return belowTable(geometry, up, state.tipDirection, tips) ? RuleBreak::Table : RuleBreak::None;
}

double MachineModel::moveSeconds(double length) const {
  if (!(length > 0)) return 0.0;
  // Accelerating to v takes v/a over v^2/(2a); a move shorter than v^2/a never reaches v.
  const double v = moveSpeed, a = acceleration;
  return length >= v * v / a ? length / v + v / a : 2.0 * std::sqrt(length / a);
}

MoveCheck::MoveCheck(std::span<const ProbePrimitive> geometry, const ProbeCheck& check, const SetupRules& rules, const Vec3& up,
                     const Vec3& tipDirection)
    : geometry_(geometry.begin(), geometry.end()),
      check_(check),
      up_(up.normalized()),
      v1_(tipDirection.normalized()),
      ball_(ballRadiusOf(geometry)),
      capsule_(smallestRadius(geometry)),
      table_(rules.machine().table ? rules.tableHeight(up_) : -std::numeric_limits<double>::infinity()),
      // A hundred-thousandth of the approach distance: how much closer than its radius the ball
      // may come to a surface it touches (in a corner it touches two).
      slack_(1e-5 * std::max(rules.machine().approachDistance, 1e-9)),
      lowestOffset_(lowest(geometry, Vec3::Zero(), tipDirection, up_)) {}

bool MoveCheck::free(const Vec3& a, const Vec3& b, bool fromContact, std::string* why) const {
  const double length = (b - a).norm();
  if (length <= 0) return true;
  const Vec3 dir = (b - a) / length;
  const Vec3 start = fromContact ? a + std::min(length, slack_) * dir : a;
  const double ballGap = check_.segmentClearance(start, b, ball_ + 1.0);
  // In contact the ball may lie a little nearer than its radius to a facet beside the one it
  // touches (a tessellated bore's facets lean towards it): the move may not come nearer.
  const double allowed = fromContact ? std::min(ball_, check_.segmentClearance(a, a, ball_ + 1.0)) : ball_;
  if (ball_ > 0 ? ballGap < allowed - slack_ : ballGap <= 0.0) {
    if (why) *why = "the ball hits a body";
    return false;
  }
  const double step = std::max(length / 100.0, capsule_ > 0 ? std::min(capsule_, length / 8.0) : length / 100.0);
  const int samples = std::min(400, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= samples; ++i) {
    const Vec3 at = a + (length * i / samples) * dir;
    if (i == 0 && fromContact) continue;  // the contact itself: the planned, checked state
    if (at.dot(up_) + lowestOffset_ < table_) {
      if (why) *why = "the probe reaches below the table";
      return false;
    }
    if (!check_.free(geometry_, at, v1_)) {
      if (why) *why = "the stylus hits a body";
      return false;
    }
  }
  return true;
}

std::vector<PointProbing> probingMoves(std::span<const ProbePrimitive> geometry, double tipLength, const ProbeCheck& check,
                                       const SetupRules& rules, const Vec3& up, const ProbeState& state, const Feature& feature,
                                       const std::vector<Vec3>& tips) {
  const MoveCheck moves(geometry, check, rules, up, state.tipDirection);
  const double ball = moves.ballRadius();
  const Vec3 v1 = state.tipDirection.normalized();
  const double top = rules.clearanceHeight(up);
  auto sweepFree = [&](const Vec3& a, const Vec3& b, bool fromContact, std::string& why) { return moves.free(a, b, fromContact, &why); };
  std::vector<PointProbing> out;
  for (std::size_t i = 0; i < tips.size() && i < feature.points.size(); ++i) {
    PointProbing p;
    const SurfacePoint& sp = feature.points[i];
    p.tip = tips[i];
    if (sp.normal.norm() > 0.5) {
      p.normal = sp.normal.normalized();
      p.surface = p.tip - ball * *p.normal;
    } else {
      p.surface = p.tip;  // explicit points are tip centres: approached along the stylus
    }
    p.angleDeg = p.normal ? std::acos(std::clamp(v1.dot(*p.normal), -1.0, 1.0)) * 180.0 / M_PI : 0.0;
    const Vec3 along = p.normal ? *p.normal : v1;
    std::string why;
    double s = rules.machine().approachDistance;
    bool normalFree = false;
    for (int halvings = 0; halvings < 4 && s > 0; ++halvings, s *= 0.5) {
      why.clear();
      if (sweepFree(p.tip, p.tip + s * along, true, why)) {
        normalFree = true;
        break;
      }
    }
    if (!normalFree) s = rules.machine().approachDistance * 0.125;
    p.approachDistance = s;
    p.approach = p.tip + s * along;
    p.clear = p.approach + std::max(0.0, top - p.approach.dot(up)) * up;
    p.verified = normalFree;
    if (!normalFree) {
      p.collision = "approach along the normal: " + why;
    } else if (!sweepFree(p.approach, p.clear, false, why)) {
      // A bent stylus (tip direction off the ram) first backs out along itself, the ball
      // where the joint was (down a bore, say), then rises up the ram.
      std::string backing;
      if ((v1 - up.normalized()).norm() > 1e-9 && tipLength > 0) {
        const Vec3 out1 = p.approach + tipLength * v1;
        const Vec3 clear = out1 + std::max(0.0, top - out1.dot(up)) * up;
        if (sweepFree(p.approach, out1, false, backing) && sweepFree(out1, clear, false, backing)) {
          p.exit = {out1};
          p.clear = clear;
          why.clear();
        }
      }
      if (p.exit.empty()) {
        p.verified = false;
        p.collision = "move up to the clearance plane: " + why;
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace vantage::planning

namespace vantage::planning {

namespace {

MovesCache::key_type movesKey(std::size_t feature, const Vec3& up, const Vec3& tip) {
  return {feature, up.x(), up.y(), up.z(), tip.x(), tip.y(), tip.z()};
}

}  // namespace

PipCheck movesCheck(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones, const SetupRules& rules,
                    const ProbeCheck& check, MovesCache* cache) {
  return [&problem, &cones, &rules, &check, cache](std::size_t f, const ProbeState& st) -> std::optional<std::string> {
    const auto geometry = problem.probe->geometry(st);
    auto moves = probingMoves(geometry, problem.probe->tipLength(), check, rules, st.setupDirection, st, problem.features[f], cones[f].points);
    std::optional<std::string> failure;
    for (std::size_t i = 0; i < moves.size() && !failure; ++i)
      if (!moves[i].verified) failure = "point " + std::to_string(i) + ": " + moves[i].collision;
    if (cache) (*cache)[movesKey(f, st.setupDirection, st.tipDirection)] = std::move(moves);
    return failure;
  };
}

void planProbing(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones, const SetupRules& rules,
                 const ProbeCheck& check, SetupPlan& plan, const MovesCache* cache) {
  // The moves the cover checked are taken as they are; the others are computed, the probe's
  // geometry asked for in this thread (plugins need not be thread-safe), the moves on every core.
  std::vector<std::size_t> missing;
  std::vector<std::vector<ProbePrimitive>> geometry;
  for (std::size_t k = 0; k < plan.pips.size(); ++k) {
    Pip& pip = plan.pips[k];
    const auto found = cache ? cache->find(movesKey(pip.feature, pip.setupDirection, pip.state.tipDirection)) : MovesCache::const_iterator{};
    if (cache && found != cache->end()) {
      pip.probing = found->second;
      continue;
    }
    missing.push_back(k);
    geometry.push_back(problem.probe->geometry(pip.state));
  }
  const double tipLength = problem.probe->tipLength();
  parallelFor(missing.size(), 0, Termination(), NullProgress::instance(), [&](std::size_t i) {
    Pip& pip = plan.pips[missing[i]];
    pip.probing = probingMoves(geometry[i], tipLength, check, rules, pip.setupDirection, pip.state, problem.features[pip.feature],
                               cones[pip.feature].points);
  });
  for (auto& pip : plan.pips) {
    pip.probeAngleDeg = 0.0;
    for (const auto& p : pip.probing) pip.probeAngleDeg = std::max(pip.probeAngleDeg, p.angleDeg);
  }
  for (const auto& pip : plan.pips)
    for (std::size_t i = 0; i < pip.probing.size(); ++i)
      if (!pip.probing[i].verified)
        plan.warnings.push_back("feature '" + problem.features[pip.feature].name + "' point " + std::to_string(i) + ": " +
                                pip.probing[i].collision);
}

}  // namespace vantage::planning
