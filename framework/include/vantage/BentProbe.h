#pragma once
// Bent probes (docs/design.md §1-2): a tip segment of length d along v1 from the tip centre to the
// joint, then the ram, a half-line along v2 from the joint. What the `bent` and
// `articulating-head` plugins share: D1 and D2 from any backend with truncated cones, the
// orthographic depth test that gives D1' for a chosen v2 (the 1998 paper's Figure 19), the
// head's orientation lattice, and an exact check of one state.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <boost/dynamic_bitset.hpp>

#include "vantage/Probe.h"
#include "vantage/TriangleTree.h"

namespace vantage {

/// Orthographic depth map of an obstacle set seen from far out along a direction v. Each square
/// cell holds an upper bound of v·x over the obstacle points x that project into it (every
/// triangle covers every cell its projection touches, at the largest depth its plane reaches
/// there). A ram half-line from a joint j along v is therefore certainly free when every cell
/// within the ram's radius of j's projection lies below v·j: the test never accepts a blocked
/// ram, and may refuse a free one that passes within a cell of an obstacle.
class RamDepthMap {
 public:
  RamDepthMap(const ObstacleSet& obstacles, const Vec3& direction, int resolution);
  /// True when no obstacle point within `radius` of the ram axis lies beyond the joint along v.
  bool free(const Vec3& joint, double radius = 0.0) const;
  double cellSize() const { return h_; }
  const Vec3& direction() const { return w_; }
  int width() const { return nu_; }
  int height() const { return nv_; }

 private:
  void rasterize(const Vec3& p0, const Vec3& p1, const Vec3& p2);
  Vec3 w_, u_, v_;
  double u0_ = 0, v0_ = 0, h_ = 1;
  int nu_ = 0, nv_ = 0;
  std::vector<double> depth_;  ///< row-major, -inf where nothing projects
  static constexpr int kBlock = 8;
  int bu_ = 0, bv_ = 0;
  std::vector<double> blocks_;  ///< largest depth of each kBlock x kBlock block of cells
};

namespace bent {

/// The geometry and sampling parameters of a bent probe.
struct Geometry {
  double tipLength = 20.0;   ///< d, tip centre to joint
  double offset = 0.0;       ///< tip centre offset along the surface normal (ball radius)
  double ramRadius = 0.0;    ///< radius of the ram/head (the depth test honours it)
  double stylusRadius = 0.0;     ///< radius of the stylus stem from the tip centre (D1 honours it)
  double stylusLength = 0.0;     ///< where the stem ends and an extension bar begins (0: at the joint)
  double extensionRadius = 0.0;  ///< radius of the extension bar from stylusLength to the joint
  std::size_t samples = 10;  ///< directions of D1 whose joints give D2
  int depthResolution = 1024;
  std::size_t batch = 4096;  ///< points per backend call
};

/// The tip assembly along v1 as dilated segments from the tip centre: the stem (0, stylusLength
/// or d) of the stylus radius, then the extension bar up to the joint, if any. D1 is the
/// intersection of their cones (docs/design.md §2, Probe volume).
std::vector<Segment> tipSections(const Geometry& geometry);

/// D1 (tipCone), D2 (gac) and the weak D2 (wgac: some point, some sampled tip direction) of
/// every feature. Needs a backend with truncated cones, and dilated ones when the stylus has a
/// radius; `probe` names the plugin in errors.
std::vector<FeatureAccessibility> analyse(const ProbeContext& context, std::span<const Feature> features,
                                          const Geometry& geometry, const std::string& probe);

/// Per feature, which states are usable with ram direction v2: v1 in D1 and, at every point,
/// the ram from the joint along v2 free by the depth test. Polls `stop` every 4,096 states
/// (InterruptedError).
std::vector<boost::dynamic_bitset<>> usableStates(const RamDepthMap& map, std::span<const FeatureAccessibility> results,
                                                  std::span<const ProbeState> states, const Geometry& geometry,
                                                  const Termination& stop = Termination());

/// The obstacles' triangles in a bounding-box tree, for exact segment tests.
class SegmentIndex {
 public:
  explicit SegmentIndex(const ObstacleSet& obstacles);
  /// The body whose triangles the open segment (a, b) crosses first found, or null.
  const Body* hit(const Vec3& a, const Vec3& b) const;
  const Box3& bounds() const { return tree_.bounds(); }

 private:
  std::vector<const Body*> bodies_;
  TriangleTree tree_;
};

/// D1' = {v1 in D1 : the ram along v2 from every joint is free}, as a cone of D1's representation:
/// the D1 pixels whose centre direction passes the depth test or, for a ram of radius 0 that the
/// depth test refuses (it refuses rams passing within a cell of an obstacle), the exact test of
/// the ram half-line against `exact`'s triangles — the test D2's cones were made with.
ConePtr primeCone(const RamDepthMap& map, const FeatureAccessibility& result, const ConeRepresentation& cones,
                  const Geometry& geometry, int resolution, const SegmentIndex* exact = nullptr);

/// Exact check of one state at one tip centre: the tip segment (from just off the tip centre to
/// the joint) and the ram axis (from the joint out of the obstacles' bounds) against every
/// triangle. Returns the name of the first body hit, or an empty string.
std::string collision(const SegmentIndex& obstacles, const Vec3& tip, const Vec3& tipDirection,
                      const Vec3& setupDirection, double tipLength);

/// The head frame of a ram direction v2: e1 is the part's +x axis made perpendicular to v2
/// (+y when v2 is within 1e-6 of ±x), e2 = v2 × e1. B = 0 tilts the stylus towards e1.
std::pair<Vec3, Vec3> headFrame(const Vec3& setupDirection);
/// v1 for head angles: cos A · v2 + sin A · (cos B · e1 + sin B · e2). A = 0 is the stylus
/// hanging straight down the ram axis (v1 = v2); A = 90° a horizontal stylus.
Vec3 headTipDirection(const Vec3& setupDirection, double aDeg, double bDeg);

/// The lattice of an indexed head: A and B over their ranges in steps (the ends included when
/// they fall on a step), B = ±180° kept once when the range spans the full turn, and A = 0 once.
struct Lattice {
  double aMin = 0, aMax = 105, bMin = -180, bMax = 180, step = 7.5;
  std::vector<std::pair<double, double>> angles() const;
};

}  // namespace bent
}  // namespace vantage
