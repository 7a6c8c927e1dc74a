// Conformance suite of the AccessibilityBackend interface, run against every backend named in
// kBackends: cones against the reference caster of tests/support (written independently of
// every backend), each sampling policy's promise, truncated and dilated segments, and the set
// identities of docs/design.md §2.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>

#include "support/Fixtures.h"
#include "support/PixelScenes.h"
#include "support/ExactPixels.h"
#include "support/Reference.h"
#include "support/Subdivide.h"
#include "vantage/Error.h"
#include "vantage/Feature.h"

using namespace vantage;
using namespace vantage::test;

namespace {

const std::vector<std::string> kBackends = {"discrete-gl", "embree", "raster"};
const std::vector<std::string> kParts = {"nist_ctc01.stl", "cgal_anchor.off", "gmsh_lever.stl"};

struct Problem {
  Scene scene;      ///< as the program's loader reads the part: what the backends see
  Scene reference;  ///< the part as the reference reads it itself (empty: the scene, built in code)
  std::vector<Vec3> points;
  double diagonal = 0;
};

// The part as the reference reads the file (its own reader, not the program's loaders).
Scene referenceScene(const std::string& part) { return readScene(dataDir() / part); }

// Whether the reference read the very triangles the loader did (a binary STL's floats), corner
// for corner.
bool sameTriangles(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.triangleCount() != b.triangleCount()) return false;
  for (std::size_t t = 0; t < a.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k)
      if (a.vertex(t, k) != b.vertex(t, k)) return false;
  return true;
}

// Where the two readings differ (a text file's decimals become slightly other floats in each
// reader), the backends are given the reference's, with the loader's face ids (the triangles
// come in the file's order in both; test_reference.cpp checks that the loader reads the same
// triangles), so that both judge the same triangles from the same points.
void useBackendsOnReference(Problem& p) {
  TriangleMesh& loaded = p.scene.bodies.at(0).mesh;
  const TriangleMesh& mine = p.reference.bodies.at(0).mesh;
  if (sameTriangles(loaded, mine)) return;
  ASSERT_EQ(loaded.triangleCount(), mine.triangleCount());
  std::vector<int> ids = loaded.faceIds;
  loaded = mine;
  loaded.faceIds = ids;
}

// Surface points of a few faces (the real use) and two points in free space near the part.
Problem makeProblem(const std::string& part) {
  Problem p;
  p.scene = loadScene(part);
  p.reference = referenceScene(part);
  useBackendsOnReference(p);
  const auto& mesh = p.scene.bodies[0].mesh;
  const Box3 box = mesh.bounds();
  p.diagonal = box.diagonal().norm();
  const int faces = mesh.faceCount();
  for (int f : {0, faces / 3, (2 * faces) / 3, faces - 1}) {
    FaceSamplingOptions opt;
    opt.samples = 1;
    opt.inset = 0.0;
    opt.seed = 7;
    p.points.push_back(sampleFace(mesh, f, opt).front().position);
  }
  p.points.push_back(box.center() + Vec3(0.1, 0.05, 0.6) * box.diagonal().norm());
  p.points.push_back(box.center() + Vec3(0.5, 0.1, 0.0).cwiseProduct(box.sizes()) + Vec3(0, 0, 0.01));
  return p;
}

// Every part is read at the first call, before any backend has run: the loader reads in a forked
// child, and a child forked after a backend has started its thread pool (Embree's) once hung in
// the sanitizer build (its allocator, clang 14, is not locked across fork), timing the reader out.
const Problem& problem(const std::string& part) {
  static const std::map<std::string, Problem> cache = [] {
    std::map<std::string, Problem> all;
    for (const auto& name : kParts) all.emplace(name, makeProblem(name));
    return all;
  }();
  return cache.at(part);
}

struct Stats {
  std::size_t checked = 0, mismatched = 0, mixedMismatch = 0, violations = 0;
  std::size_t loose = 0;  ///< pixels on the safe side of the promise where the centre ray disagrees
  std::size_t exact = 0;  ///< blocked pixels of an optimistic cone checked exactly (the others sampled)
};

// Under the sanitizers shares are estimated from 300 random pixels a point: bounds on them
// allow twice the share for the sampling's spread.
constexpr double kSlack = kSanitized ? 2.0 : 1.0;

std::vector<std::size_t> pixelsToCheck(int n, std::uint32_t seed) {
  const std::size_t total = 6u * static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  std::vector<std::size_t> out;
  if (n <= 32 && !kSanitized) {
    for (std::size_t k = 0; k < total; ++k) out.push_back(k);
    return out;
  }
  std::mt19937 rng(seed);
  for (int i = 0; i < (kSanitized ? 300 : 2500); ++i) out.push_back(rng() % total);
  return out;
}

std::shared_ptr<AccessibilityBackend> makeBackend(const std::string& name, int n, const std::string& policy) {
  return host().create<AccessibilityBackend>("accessibility", name,
                                             params("accessibility", name, {{"resolution", std::int64_t{n}}, {"policy", policy}}));
}

std::shared_ptr<ConeRepresentation> cubemapRep() {
  static auto rep = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  return rep;
}

// Points of every kind a backend may treat apart, on and around a part: on a face, at a vertex,
// on an edge, outside a face by less and by more than the backends' epsilon, inside it by more,
// deep inside the solid, and just outside it.
Problem pointKinds(const std::string& part) {
  Problem p;
  p.scene = loadScene(part);
  p.reference = referenceScene(part);
  useBackendsOnReference(p);
  const auto& mesh = p.scene.bodies[0].mesh;
  p.diagonal = mesh.bounds().diagonal().norm();
  const double eps = 1e-6 * p.diagonal;
  const int faces = mesh.faceCount();
  for (int f : {faces / 4, faces / 2}) {
    FaceSamplingOptions opt;
    opt.samples = 1;
    opt.inset = 0.01 * p.diagonal;
    opt.seed = 11;
    SurfacePoint s;
    try {
      s = sampleFace(mesh, f, opt).front();
    } catch (const InputError&) {  // a face too narrow for the inset
      opt.inset = 0;
      s = sampleFace(mesh, f, opt).front();
    }
    // (Not inside by less than epsilon: there directions at grazing angles meet the face just
    // beyond epsilon, and the answer is the backends' tolerance zone; discrete-gl differs.)
    for (double off : {0.0, 0.3 * eps, 3 * eps, -3 * eps, 1e-3 * p.diagonal, -1e-3 * p.diagonal})
      p.points.push_back(s.position + off * s.normal);
  }
  const std::size_t t = mesh.triangleCount() / 3;
  p.points.push_back(mesh.vertex(t, 0));
  p.points.push_back(0.5 * (mesh.vertex(t, 1) + mesh.vertex(t, 2)));
  return p;
}

// Checks one configuration; returns statistics of the comparison with the reference.
Stats check(const std::string& backendName, const Problem& pb, int n, const std::string& policy, Segment seg) {
  auto backend = makeBackend(backendName, n, policy);
  backend->setObstacles(ObstacleSet::all(pb.scene));
  AccessibilityQuery q{pb.points, seg};
  auto cones = backend->pointCones(q, *cubemapRep(), Termination(), NullProgress::instance());
  EXPECT_EQ(cones.size(), pb.points.size());
  const Scene& truth = pb.reference.bodies.empty() ? pb.scene : pb.reference;
  const ReferenceCaster ref(truth);
  const double eps = 1e-6 * pb.diagonal;  // the backends' documented default epsilon
  const double t0 = std::max(seg.near, eps);
  // A half-line ends beyond the scene.
  const double t1 = std::isinf(seg.far) ? 10 * pb.diagonal : seg.far;
  auto blocked = [&](const Vec3& o, const Vec3& d) {
    return seg.radius > 0 ? ref.tubeBlocked(o, d, t0, t1, seg.radius) : ref.segmentBlocked(o, d, t0, t1);
  };
  // Directions exactly in the plane of a triangle a surface point lies on run along that face and
  // may just touch an edge of its neighbour (the reference counts a touch as a hit): a set of
  // no measure, on which a pixel's border sample says nothing of the pixel. Such samples are
  // not taken as violations of the promises.
  const TriangleMesh& mesh0 = truth.bodies.at(0).mesh;
  std::vector<std::vector<Vec3>> planes(pb.points.size());
  for (std::size_t i = 0; i < pb.points.size(); ++i)
    for (std::size_t t = 0; t < mesh0.triangleCount(); ++t)
      if (ReferenceCaster::pointTriangleDistance(pb.points[i], {mesh0.vertex(t, 0), mesh0.vertex(t, 1), mesh0.vertex(t, 2), 0}) <
          1e-9 * pb.diagonal)
        planes[i].push_back(mesh0.areaNormal(t).normalized());
  auto tangent = [&](std::size_t i, const Vec3& d) {
    return std::any_of(planes[i].begin(), planes[i].end(), [&](const Vec3& nrm) { return std::abs(d.dot(nrm)) < 1e-12; });
  };
  Stats st;
  for (std::size_t i = 0; i < pb.points.size(); ++i) {
    const CubeBitmap bits = cones[i]->rasterize(n);
    for (std::size_t k : pixelsToCheck(n, static_cast<std::uint32_t>(i * 7 + static_cast<std::size_t>(n)))) {
      const int face = static_cast<int>(k / (static_cast<std::size_t>(n) * n));
      const int row = static_cast<int>((k / n) % n), col = static_cast<int>(k % n);
      const bool isFree = bits.test(k);
      std::optional<bool> exact;
      ++st.checked;
      if (policy == "center") {
        const bool refFree = !blocked(pb.points[i], pixelDirection(face, row, col, n));
        if (refFree != isFree) {
          ++st.mismatched;
          bool sawFree = false, sawBlocked = false;
          for (const auto& d : pixelSamples(face, row, col, n, 5)) (blocked(pb.points[i], d) ? sawBlocked : sawFree) = true;
          if (sawFree && sawBlocked) ++st.mixedMismatch;
          else if (std::getenv("VANTAGE_DEBUG")) std::printf("  point %zu pix %d/%d/%d refFree=%d isFree=%d\n", i, face, row, col, refFree, isFree);
        }
      } else if (policy == "pessimistic" && isFree && seg.radius == 0) {
        // Exactly: no triangle blocks any part of the pixel (docs/design.md §2's promise).
        if (!pixelWhollyFree(ref, pb.points[i], face, row, col, n, t0, t1)) {
          if (std::getenv("VANTAGE_DEBUG")) std::printf("  violation point %zu pix %d/%d/%d\n", i, face, row, col);
          ++st.violations;
        }
      } else if (policy == "pessimistic" && isFree) {
        for (const auto& d : pixelSamples(face, row, col, n, 4))
          if (!tangent(i, d) && blocked(pb.points[i], d)) {
            ++st.violations;
            break;
          }
      } else if (policy == "optimistic" && !isFree && seg.radius == 0 &&
                 (exact = pixelWhollyBlocked(ref, pb.points[i], face, row, col, n, t0, std::isinf(seg.far) ? std::numeric_limits<double>::infinity() : t1))) {
        // Exactly: the triangles' images cover the pixel, or its segments lie inside a solid
        // (undecided pixels are sampled below).
        ++st.exact;
        if (!*exact) {
          if (std::getenv("VANTAGE_DEBUG")) std::printf("  violation point %zu pix %d/%d/%d\n", i, face, row, col);
          ++st.violations;
        }
      } else if (policy == "optimistic" && !isFree) {
        for (const auto& d : pixelSamples(face, row, col, n, 4))
          if (!tangent(i, d) && !blocked(pb.points[i], d)) {
            if (std::getenv("VANTAGE_DEBUG")) std::printf("  violation point %zu pix %d/%d/%d\n", i, face, row, col);
            ++st.violations;
            break;
          }
      } else if (policy != "center" && isFree == blocked(pb.points[i], pixelDirection(face, row, col, n))) {
        ++st.loose;  // pessimistic: blocked though the centre is free; optimistic: the reverse
      }
    }
  }
  return st;
}

Stats check(const std::string& backendName, const std::string& part, int n, const std::string& policy, Segment seg) {
  return check(backendName, problem(part), n, policy, seg);
}

class Conformance : public ::testing::TestWithParam<std::string> {};

// Where a point lies (on a face, an edge, a vertex, within epsilon of a face, inside the solid)
// may change how a backend computes its cone, never the answer.
TEST_P(Conformance, EveryKindOfPointAgreesWithTheReference) {
  for (const auto& part : kParts) {
    const Problem pb = pointKinds(part);
    const double d = pb.diagonal;
    for (const Segment& seg : {Segment{}, Segment{0.02 * d, 0.3 * d, 0.0}}) {
      if (!supports(GetParam(), "center", seg)) continue;
      const Stats st = check(GetParam(), pb, 32, "center", seg);
      const double fraction = static_cast<double>(st.mismatched) / static_cast<double>(st.checked);
      std::printf("center %s, %zu points of every kind, near %g: %.4f%% of pixels differ\n", part.c_str(), pb.points.size(),
                  seg.near, 100 * fraction);
      EXPECT_LE(fraction, kSlack * 0.15 / 32) << part << " near " << seg.near;
      EXPECT_EQ(st.mixedMismatch, st.mismatched) << part << " near " << seg.near;
      // (pessimistic only: optimistic cones of discrete-gl and raster let a few pixels through
      // at a point exactly on a mesh vertex; see docs/accessibility.md.)
      if (supports(GetParam(), "pessimistic", seg)) {
        EXPECT_EQ(check(GetParam(), pb, 32, "pessimistic", seg).violations, 0u) << part << " near " << seg.near;
      }
    }
  }
}

// One body of two overlapping closed shells, and a mesh turned inside out: a point on one
// shell's face lies inside the other; neither body encloses its volume the usual way.
TEST_P(Conformance, OverlappingShellsAndInvertedMeshesAgreeWithTheReference) {
  Problem pb;
  Body body;
  body.name = "two-boxes";
  body.mesh = TriangleMesh::box(Vec3(0, 0, 0), Vec3(10, 10, 10));
  body.mesh.append(TriangleMesh::box(Vec3(5, 5, 5), Vec3(15, 15, 15)));
  pb.scene.bodies.push_back(body);
  Body inverted;
  inverted.name = "inverted";
  inverted.mesh = TriangleMesh::box(Vec3(-20, 0, 0), Vec3(-12, 8, 8));
  for (auto& tri : inverted.mesh.triangles) std::swap(tri[1], tri[2]);
  pb.scene.bodies.push_back(inverted);
  pb.diagonal = pb.scene.bounds().diagonal().norm();
  pb.points = {Vec3(7, 7, 10), Vec3(2, 3, 10), Vec3(-16, 4, 8), Vec3(-16, 4, 4), Vec3(8, 8, 8)};
  const Stats st = check(GetParam(), pb, 32, "center", Segment{});
  const double fraction = static_cast<double>(st.mismatched) / static_cast<double>(st.checked);
  EXPECT_LE(fraction, 0.15 / 32);
  EXPECT_EQ(st.mixedMismatch, st.mismatched);
  // (pessimistic only: the optimistic contour argument needs bodies whose surfaces do not cross.)
  if (supports(GetParam(), "pessimistic", Segment{})) {
    EXPECT_EQ(check(GetParam(), pb, 32, "pessimistic", Segment{}).violations, 0u);
  }
}

// A finely tessellated part (CTC-01 with every triangle split in four, twice: 61,408 facets of
// a few pixels or less), where a backend may switch to other means for small geometry (raster
// casts the rays of subtrees whose image holds few clear centres): the same promises hold.
TEST_P(Conformance, FinelyTessellatedPartsAgreeWithTheReference) {
  const Problem& coarse = problem("nist_ctc01.stl");
  Problem pb = coarse;
  auto& mesh = pb.scene.bodies[0].mesh;
  mesh = subdivide(subdivide(mesh));
  pb.reference.bodies[0].mesh = subdivide(subdivide(pb.reference.bodies[0].mesh));
  ASSERT_EQ(mesh.triangleCount(), 16 * coarse.scene.bodies[0].mesh.triangleCount());
  const Stats st = check(GetParam(), pb, 32, "center", Segment{});
  const double fraction = static_cast<double>(st.mismatched) / static_cast<double>(st.checked);
  std::printf("center nist_ctc01.stl subdivided twice N=32: %zu of %zu pixels differ (%.4f%%), %zu of them mixed\n", st.mismatched,
              st.checked, 100 * fraction, st.mixedMismatch);
  EXPECT_LE(fraction, kSlack * 0.15 / 32);
  EXPECT_EQ(st.mixedMismatch, st.mismatched);
  if (supports(GetParam(), "pessimistic", Segment{})) {
    EXPECT_EQ(check(GetParam(), pb, 32, "pessimistic", Segment{}).violations, 0u);
  }
}

TEST_P(Conformance, CenterAgreesWithReferenceExceptAtGrazingPixels) {
  for (const auto& part : kParts)
    for (int n : {16, 32, 64, 128}) {
      const Stats st = check(GetParam(), part, n, "center", Segment{});
      const double fraction = static_cast<double>(st.mismatched) / static_cast<double>(st.checked);
      RecordProperty(part + "_N" + std::to_string(n) + "_mismatch", std::to_string(fraction));
      std::printf("center %s N=%d: %zu of %zu pixels differ (%.4f%%), %zu of them mixed\n", part.c_str(), n, st.mismatched,
                  st.checked, 100 * fraction, st.mixedMismatch);
      // Grazing pixels lie along curves (silhouettes, the tangent circle of a surface point), so
      // their share falls like 1/N; measured fractions are in docs/accessibility.md. Every
      // mismatch must sit on a pixel the reference itself sees as partly free, partly blocked.
      EXPECT_LE(fraction, kSlack * 0.15 / n) << part << " N=" << n;
      EXPECT_EQ(st.mixedMismatch, st.mismatched) << part << " N=" << n;
    }
}

// The safe policies must also be tight: a backend answering "all blocked" (or "all free")
// keeps the letter of the promise and is useless. Their extra pixels lie along curves (the
// cone's boundary for pessimistic; for optimistic every contour edge, hidden ones included), a
// share that falls like 1/N; measured figures are in docs/accessibility.md.
TEST_P(Conformance, PessimisticPixelsAreWhollyFree) {
  if (!supports(GetParam(), "pessimistic")) GTEST_SKIP() << GetParam() << " declares no pessimistic policy";
  for (const auto& part : kParts)
    for (int n : {16, 32, 64}) {
      const Stats st = check(GetParam(), part, n, "pessimistic", Segment{});
      EXPECT_EQ(st.violations, 0u) << part << " N=" << n;
      const double loose = static_cast<double>(st.loose) / static_cast<double>(st.checked);
      std::printf("pessimistic %s N=%d: %.3f%% of pixels blocked with a free centre\n", part.c_str(), n, 100 * loose);
      EXPECT_LE(loose, kSlack * 1.0 / n) << part << " N=" << n;
    }
}

TEST_P(Conformance, OptimisticPixelsAreWhollyBlocked) {
  if (!supports(GetParam(), "optimistic")) GTEST_SKIP() << GetParam() << " declares no optimistic policy";
  for (const auto& part : kParts)
    for (int n : {16, 32, 64}) {
      const Stats st = check(GetParam(), part, n, "optimistic", Segment{});
      EXPECT_EQ(st.violations, 0u) << part << " N=" << n;
      const double loose = static_cast<double>(st.loose) / static_cast<double>(st.checked);
      std::printf("optimistic %s N=%d: %.3f%% of pixels free with a blocked centre; %zu blocked pixels checked exactly\n",
                  part.c_str(), n, 100 * loose, st.exact);
      EXPECT_GT(st.exact, 0u) << part << " N=" << n << ": no blocked pixel was decided exactly";
      EXPECT_LE(loose, kSlack * 2.5 / n) << part << " N=" << n;
    }
}

TEST_P(Conformance, TruncatedSegmentsKeepEveryPromise) {
  for (const auto& part : kParts) {
    const double d = problem(part).diagonal;
    const Segment seg{0.02 * d, 0.3 * d, 0.0};
    if (!supports(GetParam(), "center", seg)) GTEST_SKIP() << GetParam() << " declares no truncated segments";
    const Stats c = check(GetParam(), part, 32, "center", seg);
    EXPECT_LE(static_cast<double>(c.mismatched) / static_cast<double>(c.checked), kSlack * 0.15 / 32) << part;
    for (const char* policy : {"pessimistic", "optimistic"})
      if (supports(GetParam(), policy, seg)) {
        const Stats st = check(GetParam(), part, 32, policy, seg);
        EXPECT_EQ(st.violations, 0u) << part << " " << policy;
        if (std::string(policy) == "optimistic") std::printf("truncated, optimistic %s: %zu blocked pixels decided exactly\n", part.c_str(), st.exact);
      }
  }
}

TEST_P(Conformance, DilatedSegmentsKeepEveryPromise) {
  for (const auto& part : kParts) {
    const double d = problem(part).diagonal;
    // The shaft starts beyond its radius, as with a stylus ball larger than the shaft.
    const Segment seg{0.02 * d, std::numeric_limits<double>::infinity(), 0.01 * d};
    if (!supports(GetParam(), "center", seg)) GTEST_SKIP() << GetParam() << " declares no dilated segments";
    const Stats c = check(GetParam(), part, 16, "center", seg);
    EXPECT_LE(static_cast<double>(c.mismatched) / static_cast<double>(c.checked), kSlack * 0.15 / 16) << part;
    for (const char* policy : {"pessimistic", "optimistic"})
      if (supports(GetParam(), policy, seg)) {
        EXPECT_EQ(check(GetParam(), part, 16, policy, seg).violations, 0u) << part << " " << policy;
      }
  }
}

// A shaft of radius r that starts at `near` from a point in the middle of a large face loses,
// besides the half-space below the face, the band of directions within asin(r / near) of the
// face's plane: its free set is the cap 2π (1 − r / near), here π for near 2, r 1. Derived by
// hand, not by a caster; centre and pessimistic sampling give that cap to the band of pixels its
// rim crosses (four pixels either side at N = 64), pessimistic never more; every policy blocks
// the band and frees what lies 5° above it, at every azimuth.
TEST_P(Conformance, AShaftOnAFaceLosesTheBandAlongIt) {
  Problem pb;
  Body body;
  body.name = "slab";
  body.mesh = TriangleMesh::box(Vec3(-500, -500, -50), Vec3(500, 500, 0));
  pb.scene.bodies.push_back(body);
  pb.points = {Vec3(0.3, -0.2, 0.0)};
  const Segment seg{2.0, std::numeric_limits<double>::infinity(), 1.0};
  const double cap = 2 * M_PI * (1 - 0.5);
  const int n = 64;
  const double rim = 2 * M_PI * std::sqrt(1 - 0.25);  // the rim's length, at sin 30° above the plane
  const double band = 4 * rim * (2.0 / n);             // generous: four pixels either side of it
  for (const char* policy : {"center", "pessimistic", "optimistic"}) {
    if (!supports(GetParam(), policy, seg)) continue;
    auto backend = makeBackend(GetParam(), n, policy);
    backend->setObstacles(ObstacleSet::all(pb.scene));
    const auto cones = backend->pointCones(AccessibilityQuery{pb.points, seg}, *cubemapRep(), Termination(), NullProgress::instance());
    const double omega = cones[0]->solidAngle();
    if (std::string(policy) == "optimistic") {
      // Optimistic cones leave segments inside a solid free (a superset needs no solids rule),
      // so only the side above the face is pinned, by the directions below.
      EXPECT_GE(omega, cap - 1e-9) << "optimistic holds the cap";
    } else {
      EXPECT_NEAR(omega, cap, band) << policy;
    }
    if (std::string(policy) == "pessimistic") {
      EXPECT_LE(omega, cap + 1e-9) << "pessimistic is inside the cap";
    }
    // Every azimuth: 3° to 25° above the plane lie in the band, 35° and above are free.
    for (double azimuth = 0; azimuth < 360; azimuth += 15) {
      const double a = azimuth * M_PI / 180;
      auto at = [&](double elevation) {
        const double e = elevation * M_PI / 180;
        return Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      };
      for (double e : {3.0, 10.0, 20.0, 25.0}) EXPECT_FALSE(cones[0]->contains(at(e))) << policy << " azimuth " << azimuth << " elevation " << e;
      for (double e : {35.0, 40.0, 60.0, 90.0}) EXPECT_TRUE(cones[0]->contains(at(e))) << policy << " azimuth " << azimuth << " elevation " << e;
    }
  }
}

// Closed parts are solids: a segment that lies wholly inside one crosses no triangle and is
// blocked all the same (docs/design.md §2). A point on CTC-01's top face with the probe segment
// (2, 40) of the issue that found it — the plate is 50 mm thick, so every direction into it keeps
// the segment inside — and a point on a small face near an edge, where the plane rule does not
// apply and the backends flood their pixels.
TEST_P(Conformance, SegmentsInsideASolidAreBlocked) {
  Problem pb;
  pb.scene = loadScene("nist_ctc01.stl");
  pb.reference = referenceScene("nist_ctc01.stl");
  const auto& mesh = pb.scene.bodies[0].mesh;
  pb.diagonal = mesh.bounds().diagonal().norm();
  // The largest upward triangle at the top of the part, and the smallest triangle of any kind.
  const double top = mesh.bounds().max().z();
  std::size_t best = 0, smallest = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3 n = mesh.areaNormal(t);
    if (n.normalized().z() > 0.999 && std::abs(mesh.vertex(t, 0).z() - top) < 1e-9 && mesh.area(t) > mesh.area(best)) best = t;
    if (mesh.area(t) < mesh.area(smallest)) smallest = t;
  }
  ASSERT_GT(mesh.areaNormal(best).normalized().z(), 0.999);
  const Vec3 p = (mesh.vertex(best, 0) + mesh.vertex(best, 1) + mesh.vertex(best, 2)) / 3.0;
  pb.points = {p, (mesh.vertex(smallest, 0) + mesh.vertex(smallest, 1) + mesh.vertex(smallest, 2)) / 3.0};
  for (const Segment& seg : {Segment{2.0, 40.0, 0.0}, Segment{0.0, 0.1 * pb.diagonal, 0.0}, Segment{2.0, 40.0, 1.0}}) {
    for (const char* policy : {"center", "pessimistic"}) {
      if (!supports(GetParam(), policy, seg)) continue;
      auto backend = makeBackend(GetParam(), 32, policy);
      backend->setObstacles(ObstacleSet::all(pb.scene));
      const auto cones = backend->pointCones(AccessibilityQuery{pb.points, seg}, *cubemapRep(), Termination(), NullProgress::instance());
      // Straight down into the plate is blocked; at most the upper hemisphere is free.
      EXPECT_FALSE(cones[0]->contains(Vec3(0, 0, -1))) << policy << " near " << seg.near << " radius " << seg.radius;
      EXPECT_LE(cones[0]->solidAngle(), 2 * M_PI + 0.05) << policy << " near " << seg.near << " radius " << seg.radius;
      const Stats st = check(GetParam(), pb, 32, policy, seg);
      if (std::string(policy) == "center") {
        EXPECT_LE(static_cast<double>(st.mismatched) / static_cast<double>(st.checked), 0.15 / 32) << "near " << seg.near;
      } else {
        EXPECT_EQ(st.violations, 0u) << "near " << seg.near << " radius " << seg.radius;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::ValuesIn(kBackends));

}  // namespace

namespace {

// The exact check of blocked pixels (support/ExactPixels.h) against answers worked out by hand:
// from (0, 0, 1) above an open square plate [-1, 1]^2 at z = 0 every pixel of the -Z face is
// wholly blocked (its directions (-a, -b, -1) hit the plate at (-a, -b, 0)), no other one is
// (the side faces' lower edges only touch it); with the plate halved to x <= 0, a -Z pixel is
// wholly blocked exactly when all of it has -a <= 0, i.e. a >= 0; and two halves meeting along
// x = 0 block the whole face again (the seam between their images is of no measure). Truncated
// segments, and a point inside a closed box, below.
TEST(ExactPixels, APlateUnderAPointIsTheAnalyticAnswer) {
  const Vec3 p(0, 0, 1);
  const int n = 8;
  const ReferenceCaster w(plates({{-1, 1}})), h(plates({{-1, 0}})), hh(plates({{-1, 0}, {0, 1}}));
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) {
        SCOPED_TRACE(std::to_string(face) + " " + std::to_string(row) + " " + std::to_string(col));
        EXPECT_EQ(pixelWhollyBlocked(w, p, face, row, col, n, 1e-9), std::optional<bool>(face == 5));
        EXPECT_EQ(pixelWhollyBlocked(hh, p, face, row, col, n, 1e-9), std::optional<bool>(face == 5));
        EXPECT_EQ(pixelWhollyBlocked(h, p, face, row, col, n, 1e-9), std::optional<bool>(face == 5 && 2.0 * col / n - 1 >= 0));
        if (face != 5) continue;
        // Truncated at 1.2: a -Z pixel whose every direction meets the plate within 1.2 (at
        // sqrt(1 + a^2 + b^2)) is blocked; one that meets it only beyond is not; one across the
        // circle a^2 + b^2 = 0.44 is not decided here.
        auto extreme = [&](int i, bool farthest) {
          const double lo = 2.0 * i / n - 1, hi = 2.0 * (i + 1) / n - 1;
          if (farthest) return std::max(std::abs(lo), std::abs(hi));
          return lo > 0 ? lo : hi < 0 ? -hi : 0.0;
        };
        const double nearest = std::hypot(extreme(col, false), extreme(row, false)), farthest = std::hypot(extreme(col, true), extreme(row, true));
        const auto truncated = pixelWhollyBlocked(w, p, face, row, col, n, 1e-9, 1.2);
        if (farthest * farthest < 0.44) {
          EXPECT_EQ(truncated, std::optional<bool>(true));
        } else if (nearest * nearest > 0.44) {
          EXPECT_EQ(truncated, std::optional<bool>(false));
        } else {
          EXPECT_EQ(truncated, std::nullopt);
        }
      }
  // Segments of 0.5 from a point inside a box, whose walls are 1 or more away, cross nothing
  // and lie inside the solid: every pixel is blocked; half-lines from it cross the walls.
  const ReferenceCaster inBox(boxAroundThePoint());
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) {
        EXPECT_EQ(pixelWhollyBlocked(inBox, p, face, row, col, n, 1e-9, 0.5), std::optional<bool>(true));
        EXPECT_EQ(pixelWhollyBlocked(inBox, p, face, row, col, n, 1e-9), std::optional<bool>(true));
      }
}

// Results do not depend on how many threads a backend uses.
TEST(AccessibilityDeterminism, SameConesWithOneOrTwoThreads) {
  const Problem& pb = problem("nist_ctc01.stl");
  for (const char* name : {"raster", "embree"})
    for (const char* policy : {"center", "pessimistic", "optimistic"}) {
      if (!supports(name, policy)) continue;
      std::vector<CubeBitmap> out[2];
      for (int k = 0; k < 2; ++k) {
        auto b = host().create<AccessibilityBackend>(
            "accessibility", name,
            params("accessibility", name, {{"resolution", std::int64_t{32}}, {"policy", std::string(policy)}, {"threads", std::int64_t{k + 1}}}));
        b->setObstacles(ObstacleSet::all(pb.scene));
        for (const auto& c : b->pointCones({pb.points, Segment{}}, *cubemapRep(), Termination(), NullProgress::instance()))
          out[k].push_back(c->rasterize(32));
      }
      EXPECT_EQ(out[0], out[1]) << name << " " << policy;
    }
}

}  // namespace

namespace {

// ---- Cones of whole faces: every backend that declares capabilities().faces ----
// The promise (Accessibility.h): the cone of a region is the set of directions from which every
// point of its relative interior is accessible. Checked against the reference caster from a
// grid of interior points, against the backend's own point cones, and by the split identity
// cone(F1 ∪ F2) = cone(F1) ∩ cone(F2) of docs/design.md §2.

// Named here rather than found by creating every backend: test discovery lists the suite without
// loading plugins (an OpenGL context made then would outlive the listing).
const std::vector<std::string> kFaceBackends = {"exact-cgal"};

std::shared_ptr<ConeRepresentation> repFor(AccessibilityBackend& backend) {
  const std::string name = backend.capabilities().coneRepresentation.empty() ? "cubemap" : backend.capabilities().coneRepresentation;
  return host().create<ConeRepresentation>("cone", name, params("cone", name));
}

// A face of the part moved `offset` along its normal (the tip centres of a ball of that radius).
FaceRegion movedFace(const Body& body, int face, double offset) {
  FaceRegion r{"face " + std::to_string(face), {}};
  for (std::size_t t = 0; t < body.mesh.triangles.size(); ++t) {
    if (body.mesh.faceIds[t] != face) continue;
    const Vec3 n = body.mesh.areaNormal(t).normalized();
    r.triangles.push_back({body.mesh.vertex(t, 0) + offset * n, body.mesh.vertex(t, 1) + offset * n,
                           body.mesh.vertex(t, 2) + offset * n});
  }
  return r;
}

// Points of the relative interior: a barycentric grid of each triangle, off its edges.
std::vector<Vec3> interiorGrid(const FaceRegion& region, int steps) {
  std::vector<Vec3> out;
  for (const auto& t : region.triangles)
    for (int i = 1; i < steps; ++i)
      for (int j = 1; i + j < steps; ++j) {
        const double u = static_cast<double>(i) / steps, v = static_cast<double>(j) / steps;
        out.push_back(t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]));
      }
  return out;
}

class FaceConformance : public ::testing::TestWithParam<std::string> {};

// Faces of the lever and the tip-centre offsets they are checked at: the flat top (9) on the
// surface, and face 0 (much of the part in front of it) on the surface and 1 mm off it. (The top
// 1 mm off takes exact-cgal 12 s: no half-space of the body prunes the pieces there.)
struct LeverCase {
  int face;
  double offset;
};
constexpr LeverCase kLeverCases[] = {{9, 0.0}, {0, 0.0}, {0, 1.0}};

TEST_P(FaceConformance, EveryDirectionOfTheConeIsFreeFromEveryInteriorPoint) {
  const Scene scene = loadScene("gmsh_lever.stl");
  const ReferenceCaster ref(referenceScene("gmsh_lever.stl"));
  auto backend = host().create<AccessibilityBackend>("accessibility", GetParam(), params("accessibility", GetParam()));
  backend->setObstacles(ObstacleSet::all(scene));
  auto rep = repFor(*backend);
  for (const auto [face, offset] : kLeverCases) {
    const FaceRegion region = movedFace(scene.bodies[0], face, offset);
    const auto cones = backend->faceCones({std::span<const FaceRegion>(&region, 1), Segment{}}, *rep, Termination(),
                                          NullProgress::instance());
    ASSERT_EQ(cones.size(), 1u);
    ASSERT_FALSE(cones[0]->isEmpty()) << "face " << face << " is accessible";
    // Rays from points on the surface start 1e-6 above it, clear of the face's own triangles.
    const auto& t = region.triangles[0];
    const Vec3 lift = offset > 0 ? Vec3::Zero() : Vec3(1e-6 * (t[1] - t[0]).cross(t[2] - t[0]).normalized());
    std::size_t checked = 0;
    for (const Vec3& d : cones[0]->sample(48, 11))
      for (const Vec3& q : interiorGrid(region, 5)) {
        const Vec3 p = q + lift;
        if (nearBoundary(ref, p, d)) continue;
        ++checked;
        EXPECT_FALSE(ref.segmentHits(p, d, 0.0, std::numeric_limits<double>::infinity()))
            << "face " << face << " offset " << offset << ": a direction of its cone is blocked from an interior point";
      }
    EXPECT_GT(checked, 200u) << "face " << face;
  }
}

TEST_P(FaceConformance, TheConeLiesInEveryPointConeAndSplittingIntersects) {
  const Scene scene = loadScene("gmsh_lever.stl");
  auto backend = host().create<AccessibilityBackend>("accessibility", GetParam(), params("accessibility", GetParam()));
  backend->setObstacles(ObstacleSet::all(scene));
  auto rep = repFor(*backend);
  const bool exact = backend->capabilities().exact;
  for (const auto [face, offset] : kLeverCases) {
    const FaceRegion region = movedFace(scene.bodies[0], face, offset);
    ASSERT_GE(region.triangles.size(), 2u);
    // The region and its two halves (its triangles split in two lists) in one call.
    std::vector<FaceRegion> query{region, {"first", {}}, {"rest", {}}};
    for (std::size_t t = 0; t < region.triangles.size(); ++t)
      query[t < region.triangles.size() / 2 ? 1 : 2].triangles.push_back(region.triangles[t]);
    const auto cones = backend->faceCones({query, Segment{}}, *rep, Termination(), NullProgress::instance());
    ASSERT_EQ(cones.size(), 3u);
    const auto halves = cones[1]->intersect(*cones[2]);
    // A dozen interior points, spread over the region's triangles.
    std::vector<Vec3> points;
    const auto grid = interiorGrid(region, 4);
    for (std::size_t i = 0; i < 12; ++i) points.push_back(grid[i * grid.size() / 12]);
    const auto pointCones = backend->pointCones({points, Segment{}}, *rep, Termination(), NullProgress::instance());
    const std::string what = "face " + std::to_string(face) + " offset " + std::to_string(offset);
    if (exact) {
      EXPECT_TRUE(cones[0]->isSubsetOf(*halves) && halves->isSubsetOf(*cones[0])) << what << ": cone(F) = cone(F1) ∩ cone(F2)";
      for (std::size_t i = 0; i < points.size(); ++i)
        EXPECT_TRUE(cones[0]->isSubsetOf(*pointCones[i])) << what << ": the face's cone lies in its point " << i << "'s";
    } else {
      EXPECT_EQ(cones[0]->rasterize(32), halves->rasterize(32)) << what;
      for (std::size_t i = 0; i < points.size(); ++i)
        EXPECT_TRUE((cones[0]->rasterize(32) & ~pointCones[i]->rasterize(32)).none()) << what;
    }
  }
}

TEST_P(FaceConformance, BadRegionsAreRefusedNamingTheBackend) {
  const Scene scene = loadScene("gmsh_lever.stl");
  auto backend = host().create<AccessibilityBackend>("accessibility", GetParam(), params("accessibility", GetParam()));
  backend->setObstacles(ObstacleSet::all(scene));
  auto rep = repFor(*backend);
  auto refuses = [&](const FaceRegion& region, const std::string& what) {
    try {
      backend->faceCones({std::span<const FaceRegion>(&region, 1), Segment{}}, *rep, Termination(), NullProgress::instance());
      ADD_FAILURE() << what << ": accepted";
    } catch (const PluginError& e) {
      EXPECT_NE(std::string(e.what()).find(GetParam()), std::string::npos) << e.what();
    }
  };
  refuses({"empty", {}}, "a region without triangles");
  FaceRegion nan = movedFace(scene.bodies[0], 9, 1.0);
  nan.triangles[0][1].x() = std::numeric_limits<double>::quiet_NaN();
  refuses(nan, "a NaN vertex");
}

INSTANTIATE_TEST_SUITE_P(Backends, FaceConformance, ::testing::ValuesIn(kFaceBackends));

// What each backend promises, written down here rather than read from the backend: the suites
// above skip a case where a backend declares no such capability, so a backend that stopped
// declaring one (raster dropping `pessimistic`, embree its radius) would quietly turn its tests
// into skips. A change to a backend's capabilities must change this table too.
TEST(Capabilities, EveryBackendDeclaresWhatTheSuitesPin) {
  using P = SamplingPolicy;
  struct Pinned {
    std::vector<SamplingPolicy> policies;
    bool exact, truncated, dilated, faces, threadSafe;
    int resolution;  ///< the grid of its cones at its defaults (0: none)
  };
  const std::map<std::string, Pinned> pinned = {
      {"discrete-gl", {{P::Center, P::Pessimistic, P::Optimistic}, false, true, true, false, false, 32}},
      {"embree", {{P::Center}, false, true, true, false, true, 32}},
      {"exact-cgal", {{P::Exact, P::Pessimistic, P::Optimistic}, true, true, false, true, true, 0}},
      {"raster", {{P::Center, P::Pessimistic, P::Optimistic}, false, true, true, false, true, 32}},
  };
  std::vector<std::string> names;
  for (const auto& name : host().available("accessibility")) {
    names.push_back(name);
    const auto it = pinned.find(name);
    ASSERT_NE(it, pinned.end()) << "backend '" << name << "' has no pinned capabilities";
    const AccessibilityCapabilities c = accessibilityCapabilities(name);
    EXPECT_EQ(c.policies, it->second.policies) << name;
    EXPECT_EQ(c.exact, it->second.exact) << name;
    EXPECT_EQ(c.truncated, it->second.truncated) << name;
    EXPECT_EQ(c.dilated, it->second.dilated) << name;
    EXPECT_EQ(c.faces, it->second.faces) << name;
    EXPECT_EQ(c.threadSafe, it->second.threadSafe) << name;
    EXPECT_EQ(c.resolution, it->second.resolution) << name;
    // The grid a backend declares follows its resolution parameter, which the jobs do not read.
    if (c.resolution > 0) {
      const auto at48 = host().create<AccessibilityBackend>("accessibility", name,
                                                            params("accessibility", name, {{"resolution", std::int64_t{48}}}));
      EXPECT_EQ(at48->capabilities().resolution, 48) << name;
    }
  }
  EXPECT_EQ(names.size(), pinned.size()) << "a pinned backend is not installed";
}

// Every backend that declares face cones is in the suite, and every one in it declares them.
TEST(FaceConformance, TheSuiteCoversEveryBackendWithFaceCones) {
  std::vector<std::string> declared;
  for (const auto& name : host().available("accessibility"))
    if (accessibilityCapabilities(name).faces) declared.push_back(name);
  EXPECT_EQ(declared, kFaceBackends);
}

}  // namespace
