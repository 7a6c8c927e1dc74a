// The `spherical-polygon` cone representation (see SphericalPolygon.h).
#include "SphericalPolygon.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vantage/Error.h"

namespace vantage::plugins::exact {
namespace {

FT dot(const HalfSpace& n, const Vec3& v) { return n.x * v.x() + n.y * v.y() + n.z * v.z(); }

// Face coordinates of a direction, exactly (the direction's doubles are exact rationals).
int exactProject(const Vec3& d, Point2& out) {
  double sc = 0, tc = 0;
  const int face = cubemap::project(d, sc, tc);
  const auto& f = cubemap::faceFrame(face);
  const FT w = FT(f.axis.x()) * d.x() + FT(f.axis.y()) * d.y() + FT(f.axis.z()) * d.z();
  const FT s = FT(f.sAxis.x()) * d.x() + FT(f.sAxis.y()) * d.y() + FT(f.sAxis.z()) * d.z();
  const FT t = FT(f.tAxis.x()) * d.x() + FT(f.tAxis.y()) * d.y() + FT(f.tAxis.z()) * d.z();
  out = Point2(s / w, t / w);
  return face;
}

Vec3 unitDirection(int face, const Point2& p) {
  return cubemap::faceDirection(face, CGAL::to_double(p.x()), CGAL::to_double(p.y())).normalized();
}

// Signed solid angle of the flat triangle (a, b, c) seen from the origin (Van Oosterom and
// Strackee), vectors unnormalized.
double triangleSolidAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double det = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(det, den);
}

double loopSolidAngle(int face, const Polygon& loop) {
  std::vector<Vec3> d;
  for (auto it = loop.vertices_begin(); it != loop.vertices_end(); ++it)
    d.push_back(cubemap::faceDirection(face, CGAL::to_double(it->x()), CGAL::to_double(it->y())));
  double sum = 0;
  for (std::size_t i = 1; i + 1 < d.size(); ++i) sum += triangleSolidAngle(d[0], d[i], d[i + 1]);
  return std::abs(sum);
}

// One face's region in doubles, for fast centre tests (rasterizing, sampling): even-odd over
// every boundary loop.
struct DoubleLoops {
  std::vector<std::vector<Eigen::Vector2d>> loops;
  explicit DoubleLoops(const PolygonSet& set) {
    std::vector<PolygonWithHoles> parts;
    set.polygons_with_holes(std::back_inserter(parts));
    auto add = [&](const Polygon& p) {
      std::vector<Eigen::Vector2d> l;
      for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it)
        l.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
      loops.push_back(std::move(l));
    };
    for (const auto& pwh : parts) {
      if (!pwh.is_unbounded()) add(pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) add(*h);
    }
  }
  bool inside(double s, double t) const {
    bool in = false;
    for (const auto& l : loops)
      for (std::size_t i = 0, j = l.size() - 1; i < l.size(); j = i++) {
        const auto &a = l[i], &b = l[j];
        if ((a.y() > t) != (b.y() > t) && s < (b.x() - a.x()) * (t - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
      }
    return in;
  }
};

const char* kFaceNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

}  // namespace

const Polygon& faceSquare() {
  static const Polygon square = [] {
    Polygon p;
    p.push_back(Point2(-1, -1));
    p.push_back(Point2(1, -1));
    p.push_back(Point2(1, 1));
    p.push_back(Point2(-1, 1));
    return p;
  }();
  return square;
}

Polygon clipFace(int face, const HalfSpace* halfSpaces, int count) {
  const auto& f = cubemap::faceFrame(face);
  std::vector<Point2> poly(faceSquare().vertices_begin(), faceSquare().vertices_end());
  for (int h = 0; h < count && !poly.empty(); ++h) {
    // On this face, n · (axis + s sAxis + t tAxis) >= 0 is a·s + b·t + c >= 0.
    const FT a = dot(halfSpaces[h], f.sAxis), b = dot(halfSpaces[h], f.tAxis), c = dot(halfSpaces[h], f.axis);
    std::vector<FT> v;
    v.reserve(poly.size());
    for (const auto& p : poly) v.push_back(a * p.x() + b * p.y() + c);
    std::vector<Point2> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const std::size_t j = (i + 1) % poly.size();
      const auto si = CGAL::sign(v[i]), sj = CGAL::sign(v[j]);
      if (si != CGAL::NEGATIVE) out.push_back(poly[i]);
      if ((si == CGAL::POSITIVE && sj == CGAL::NEGATIVE) || (si == CGAL::NEGATIVE && sj == CGAL::POSITIVE)) {
        const FT k = v[i] / (v[i] - v[j]);
        out.emplace_back(poly[i].x() + k * (poly[j].x() - poly[i].x()), poly[i].y() + k * (poly[j].y() - poly[i].y()));
      }
    }
    poly = std::move(out);
  }
  // Drop repeated and collinear vertices: what is left is a strictly convex polygon, or nothing.
  bool changed = true;
  while (changed && poly.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < poly.size() && poly.size() >= 3; ++i) {
      const auto& prev = poly[(i + poly.size() - 1) % poly.size()];
      const auto& next = poly[(i + 1) % poly.size()];
      if (poly[i] == prev || CGAL::collinear(prev, poly[i], next)) {
        poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  if (poly.size() < 3) return Polygon();
  return Polygon(poly.begin(), poly.end());
}

bool splitIntoSimpleLoops(const std::vector<Point2>& loop, std::vector<Polygon>& out, double sliverArea) {
  std::vector<std::vector<Point2>> todo{loop};
  while (!todo.empty()) {
    std::vector<Point2> cur = std::move(todo.back());
    todo.pop_back();
    bool split = false;
    for (std::size_t i = 0; i < cur.size() && !split; ++i)
      for (std::size_t j = i + 1; j < cur.size() && !split; ++j)
        if (cur[i] == cur[j]) {
          todo.emplace_back(cur.begin() + static_cast<std::ptrdiff_t>(i), cur.begin() + static_cast<std::ptrdiff_t>(j));
          std::vector<Point2> rest(cur.begin(), cur.begin() + static_cast<std::ptrdiff_t>(i));
          rest.insert(rest.end(), cur.begin() + static_cast<std::ptrdiff_t>(j), cur.end());
          todo.push_back(std::move(rest));
          split = true;
        }
    if (split || cur.size() < 3) continue;
    Polygon p(cur.begin(), cur.end());
    if (p.area() == 0) continue;
    if (!p.is_simple()) {
      // Rounded to doubles, a sliver of an exact region (e.g. the directions through a crack of
      // 1e-16 between two touching bodies) may cross itself. One that small is dropped.
      if (CGAL::abs(p.area()) < FT(sliverArea)) continue;
      return false;
    }
    if (p.is_clockwise_oriented()) p.reverse_orientation();
    out.push_back(std::move(p));
  }
  return true;
}

SphericalPolygonCone::SphericalPolygonCone(FaceSets faces) : faces_(std::move(faces)) {}

SphericalPolygonCone::SphericalPolygonCone(FaceSets faces, nlohmann::json serialized)
    : faces_(std::move(faces)), serialized_(std::move(serialized)) {
  if (const auto it = serialized_->find("solid_angle_sr"); it != serialized_->end() && it->is_number()) solidAngle_ = it->get<double>();
}

ConePtr SphericalPolygonCone::make(FaceSets faces) const { return own(new SphericalPolygonCone(std::move(faces))); }

bool SphericalPolygonCone::contains(const Vec3& direction) const {
  if (!direction.allFinite() || direction.squaredNorm() == 0) return false;
  Point2 p;
  const int face = exactProject(direction, p);
  return faces_[static_cast<std::size_t>(face)].oriented_side(p) != CGAL::ON_NEGATIVE_SIDE;
}

double SphericalPolygonCone::solidAngle() const {
  if (solidAngle_ >= 0) return solidAngle_;
  double sum = 0;
  for (int face = 0; face < 6; ++face) {
    std::vector<PolygonWithHoles> parts;
    faces_[static_cast<std::size_t>(face)].polygons_with_holes(std::back_inserter(parts));
    for (const auto& pwh : parts) {
      if (pwh.is_unbounded()) continue;  // cannot happen: every face set lies in its square
      sum += loopSolidAngle(face, pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) sum -= loopSolidAngle(face, *h);
    }
  }
  solidAngle_ = std::clamp(sum, 0.0, 4 * M_PI);
  return solidAngle_;
}

bool SphericalPolygonCone::isEmpty() const {
  return std::all_of(faces_.begin(), faces_.end(), [](const PolygonSet& s) { return s.is_empty(); });
}

bool SphericalPolygonCone::isFull() const {
  for (const auto& s : faces_) {
    PolygonSet rest(faceSquare());
    rest.difference(s);
    if (!rest.is_empty()) return false;
  }
  return true;
}

ConePtr SphericalPolygonCone::complement() const {
  FaceSets out;
  for (std::size_t k = 0; k < 6; ++k) {
    out[k] = PolygonSet(faceSquare());
    out[k].difference(faces_[k]);
  }
  return make(std::move(out));
}

const FaceSets& SphericalPolygonCone::facesOf(const DirectionCone& other) const {
  if (const auto* s = dynamic_cast<const SphericalPolygonCone*>(&other)) return s->faces_;
  throw PluginError("spherical-polygon: cannot combine with a " + other.representation() +
                    " cone (convert it with fromCubeBitmap first)");
}

ConePtr SphericalPolygonCone::intersect(const DirectionCone& other) const {
  const auto& o = facesOf(other);
  FaceSets out = faces_;
  for (std::size_t k = 0; k < 6; ++k) out[k].intersection(o[k]);
  return make(std::move(out));
}

ConePtr SphericalPolygonCone::unite(const DirectionCone& other) const {
  const auto& o = facesOf(other);
  FaceSets out = faces_;
  for (std::size_t k = 0; k < 6; ++k) out[k].join(o[k]);
  return make(std::move(out));
}

bool SphericalPolygonCone::isSubsetOf(const DirectionCone& other) const {
  const auto& o = facesOf(other);
  for (std::size_t k = 0; k < 6; ++k) {
    PolygonSet rest = faces_[k];
    rest.difference(o[k]);
    if (!rest.is_empty()) return false;
  }
  return true;
}

std::vector<Vec3> SphericalPolygonCone::sample(std::size_t count, std::uint64_t seed) const {
  std::vector<Vec3> out;
  if (count == 0 || isEmpty()) return out;
  // A Fibonacci lattice turned by the seed, kept where it falls inside (tested on each face's
  // region in doubles), then evenly strided; for a tiny region, each part's vertex mean.
  std::array<std::unique_ptr<DoubleLoops>, 6> loops;
  for (std::size_t k = 0; k < 6; ++k) loops[k] = std::make_unique<DoubleLoops>(faces_[k]);
  const std::size_t n = std::max<std::size_t>(4096, 64 * count);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double phase = static_cast<double>(seed % 9973) * 0.618033988749895;
  std::vector<Vec3> inside;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * static_cast<double>(i) + phase;
    const Vec3 d(r * std::cos(a), r * std::sin(a), z);
    double sc = 0, tc = 0;
    const int face = cubemap::project(d, sc, tc);
    if (loops[static_cast<std::size_t>(face)]->inside(sc, tc)) inside.push_back(d);
  }
  if (inside.empty()) {
    for (int face = 0; face < 6; ++face) {
      std::vector<PolygonWithHoles> parts;
      faces_[static_cast<std::size_t>(face)].polygons_with_holes(std::back_inserter(parts));
      for (const auto& pwh : parts) {
        double s = 0, t = 0, m = 0;
        for (auto it = pwh.outer_boundary().vertices_begin(); it != pwh.outer_boundary().vertices_end(); ++it, ++m) {
          s += CGAL::to_double(it->x());
          t += CGAL::to_double(it->y());
        }
        const Vec3 d = cubemap::faceDirection(face, s / m, t / m).normalized();
        if (contains(d)) {
          inside.push_back(d);
          continue;
        }
        // The vertex mean of a non-convex sliver may lie outside it; the centroid of some ear
        // (three consecutive vertices) lies inside unless a hole covers it.
        const Polygon& outer = pwh.outer_boundary();
        const std::size_t k = outer.size();
        for (std::size_t i = 0; i < k; ++i) {
          const auto& a = outer[(i + k - 1) % k];
          const auto& b = outer[i];
          const auto& c = outer[(i + 1) % k];
          if (CGAL::orientation(a, b, c) != CGAL::LEFT_TURN) continue;
          const Point2 g((a.x() + b.x() + c.x()) / 3, (a.y() + b.y() + c.y()) / 3);
          const Vec3 e = unitDirection(face, g);
          if (contains(e)) {
            inside.push_back(e);
            break;
          }
        }
      }
    }
  }
  count = std::min(count, inside.size());
  const double stride = static_cast<double>(inside.size()) / static_cast<double>(count);
  for (std::size_t i = 0; i < count; ++i) out.push_back(inside[static_cast<std::size_t>(static_cast<double>(i) * stride)]);
  return out;
}

nlohmann::json SphericalPolygonCone::serialize() const {
  if (serialized_) return *serialized_;
  nlohmann::json faces = nlohmann::json::array();
  for (int face = 0; face < 6; ++face) {
    std::vector<PolygonWithHoles> parts;
    faces_[static_cast<std::size_t>(face)].polygons_with_holes(std::back_inserter(parts));
    if (parts.empty()) continue;
    auto loop = [face](const Polygon& p) {
      nlohmann::json l = nlohmann::json::array();
      for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it) {
        const Vec3 d = unitDirection(face, *it);
        l.push_back({d.x(), d.y(), d.z()});
      }
      return l;
    };
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& pwh : parts) {
      nlohmann::json holes = nlohmann::json::array();
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) holes.push_back(loop(*h));
      regions.push_back({{"outer", loop(pwh.outer_boundary())}, {"holes", holes}});
    }
    faces.push_back({{"face", kFaceNames[face]}, {"regions", regions}});
  }
  return {{"representation", "spherical-polygon"}, {"solid_angle_sr", solidAngle()}, {"faces", faces}};
}

CubeBitmap SphericalPolygonCone::rasterize(int resolution) const {
  CubeBitmap out(resolution);
  for (int face = 0; face < 6; ++face) {
    const DoubleLoops loops(faces_[static_cast<std::size_t>(face)]);
    if (loops.loops.empty()) continue;
    for (int r = 0; r < resolution; ++r)
      for (int c = 0; c < resolution; ++c) {
        const double sc = (2.0 * c + 1.0) / resolution - 1.0, tc = (2.0 * r + 1.0) / resolution - 1.0;
        if (loops.inside(sc, tc)) out.set(face, r, c);
      }
  }
  return out;
}

ConePtr SphericalPolygonRepresentation::make(FaceSets faces) const {
  return own(new SphericalPolygonCone(std::move(faces)));
}

ConePtr SphericalPolygonRepresentation::full() const {
  FaceSets f;
  for (auto& s : f) s = PolygonSet(faceSquare());
  return make(std::move(f));
}

ConePtr SphericalPolygonRepresentation::empty() const { return make(FaceSets{}); }

ConePtr SphericalPolygonRepresentation::fromCubeBitmap(CubeBitmap bitmap) const {
  // Each run of set pixels in a row becomes a rectangle; the rectangles of a face are united.
  const int n = bitmap.resolution();
  FaceSets f;
  for (int face = 0; face < 6; ++face) {
    std::vector<Polygon> rects;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n;) {
        if (!bitmap.test(face, r, c)) {
          ++c;
          continue;
        }
        int e = c;
        while (e < n && bitmap.test(face, r, e)) ++e;
        const FT s0 = FT(2 * c - n) / n, s1 = FT(2 * e - n) / n, t0 = FT(2 * r - n) / n, t1 = FT(2 * r + 2 - n) / n;
        Polygon p;
        p.push_back(Point2(s0, t0));
        p.push_back(Point2(s1, t0));
        p.push_back(Point2(s1, t1));
        p.push_back(Point2(s0, t1));
        rects.push_back(std::move(p));
        c = e;
      }
    if (!rects.empty()) f[static_cast<std::size_t>(face)].join(rects.begin(), rects.end());
  }
  return make(std::move(f));
}

ConePtr SphericalPolygonRepresentation::deserialize(const nlohmann::json& json) const {
  auto bad = [](const std::string& what) { return InputError("", "serialized spherical-polygon cone: " + what); };
  if (!json.is_object()) throw bad("expected a JSON object");
  for (const auto& [key, value] : json.items())
    if (key != "representation" && key != "solid_angle_sr" && key != "faces")
      throw bad("unknown key '" + key + "'; expected representation, solid_angle_sr, faces");
  if (!json.contains("representation") || !json["representation"].is_string() || json["representation"] != "spherical-polygon")
    throw bad("representation must be \"spherical-polygon\"");
  if (!json.contains("faces") || !json["faces"].is_array()) throw bad("'faces' must be a list");
  FaceSets f;
  for (const auto& fj : json["faces"]) {
    if (!fj.is_object() || !fj.contains("face") || !fj["face"].is_string() || !fj.contains("regions") ||
        !fj["regions"].is_array())
      throw bad("each face needs 'face' (+X, -X, +Y, -Y, +Z, -Z) and 'regions'");
    const auto* at = std::find(std::begin(kFaceNames), std::end(kFaceNames), fj["face"].get<std::string>());
    if (at == std::end(kFaceNames)) throw bad("unknown face '" + fj["face"].get<std::string>() + "'");
    const int face = static_cast<int>(at - std::begin(kFaceNames));
    // A boundary loop may touch itself at a vertex (two parts meeting at a corner): it is split
    // there into simple loops.
    auto loops = [&](const nlohmann::json& l) {
      if (!l.is_array() || l.size() < 3) throw bad("a loop needs at least three unit vectors");
      std::vector<Point2> pts;
      std::vector<std::array<double, 2>> near;  // pts in doubles
      constexpr double kSnap = 1e-13;
      for (const auto& v : l) {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
          throw bad("a loop vertex must be [x, y, z]");
        const Vec3 d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
        // Unit (as written: within rounding), and within its face's cell of the cube map, where
        // the face's polygons live; a vertex beyond it (5.8e257 in a fuzzed input) made a polygon
        // reach past the face, and its solid angle past 4 pi.
        if (!d.allFinite() || std::abs(d.norm() - 1) > 1e-6) throw bad("a loop vertex must be a finite unit vector");
        const auto& fr = cubemap::faceFrame(face);
        const double w = fr.axis.dot(d);
        if (w <= 0) throw bad(std::string("a vertex of face ") + kFaceNames[face] + " points away from it");
        const double sc = fr.sAxis.dot(d) / w, tc = fr.tAxis.dot(d) / w;
        if (std::abs(sc) > 1 + 1e-9 || std::abs(tc) > 1 + 1e-9)
          throw bad(std::string("a vertex of face ") + kFaceNames[face] + " lies outside that face's cell of the cube map");
        // Exact vertices closer than rounding were written as nearly equal doubles: they are
        // read as one vertex (where the loop then touches itself, it is split).
        std::size_t same = near.size();
        for (std::size_t k = 0; k < near.size() && same == near.size(); ++k)
          if (std::abs(near[k][0] - sc) <= kSnap && std::abs(near[k][1] - tc) <= kSnap) same = k;
        if (same < near.size()) {
          pts.push_back(pts[same]);
        } else {
          pts.emplace_back(FT(fr.sAxis.dot(d)) / w, FT(fr.tAxis.dot(d)) / w);
        }
        near.push_back({sc, tc});
      }
      std::vector<Polygon> out;
      if (!splitIntoSimpleLoops(pts, out, kSliverArea))
        throw bad("a loop is not simple (it crosses itself and encloses more than a sliver)");
      return out;
    };
    for (const auto& rj : fj["regions"]) {
      if (!rj.is_object() || !rj.contains("outer")) throw bad("each region needs 'outer'");
      PolygonSet region;
      for (const auto& p : loops(rj["outer"])) region.join(p);
      if (rj.contains("holes")) {
        if (!rj["holes"].is_array()) throw bad("'holes' must be a list of loops");
        for (const auto& h : rj["holes"])
          for (const auto& p : loops(h)) region.difference(p);
      }
      f[static_cast<std::size_t>(face)].join(region);
    }
  }
  return make(std::move(f));
}

// The exact form: "F face regions" per face with regions, then per region "R holes" and its
// loops, each "L n" and n lines "x y" of exact rationals (num/den), as the arrangement holds them.
std::string SphericalPolygonCone::exactForm() const {
  std::ostringstream os;
  auto loop = [&os](const Polygon& p) {
    os << "L " << p.size() << "\n";
    for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it)
      os << CGAL::exact(it->x()) << " " << CGAL::exact(it->y()) << "\n";
  };
  for (int face = 0; face < 6; ++face) {
    std::vector<PolygonWithHoles> parts;
    faces_[static_cast<std::size_t>(face)].polygons_with_holes(std::back_inserter(parts));
    if (parts.empty()) continue;
    os << "F " << face << " " << parts.size() << "\n";
    for (const auto& pwh : parts) {
      os << "R " << pwh.number_of_holes() << "\n";
      loop(pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) loop(*h);
    }
  }
  return os.str();
}

ConePtr SphericalPolygonRepresentation::fromExactForm(const std::string& exact, const nlohmann::json& serialized) const {
  auto bad = [](const std::string& what) { return InputError("", "exact spherical-polygon cone: " + what); };
  std::istringstream is(exact);
  using ET = CGAL::Exact_predicates_exact_constructions_kernel::FT::ET;
  auto loop = [&]() {
    std::string tag;
    std::size_t n = 0;
    if (!(is >> tag >> n) || tag != "L" || n < 3 || n > (std::size_t{1} << 24)) throw bad("expected a loop of at least three vertices");
    Polygon p;
    for (std::size_t i = 0; i < n; ++i) {
      ET x, y;
      if (!(is >> x >> y)) throw bad("a loop vertex is not two rationals");
      p.push_back(Point2(FT(x), FT(y)));
    }
    return p;
  };
  FaceSets f;
  std::string tag;
  while (is >> tag) {
    int face = -1;
    std::size_t regions = 0;
    if (tag != "F" || !(is >> face >> regions) || face < 0 || face >= 6) throw bad("expected a face and its regions");
    for (std::size_t r = 0; r < regions; ++r) {
      std::size_t holes = 0;
      if (!(is >> tag >> holes) || tag != "R") throw bad("expected a region");
      Polygon outer = loop();
      std::vector<Polygon> inner;
      for (std::size_t h = 0; h < holes; ++h) inner.push_back(loop());
      f[static_cast<std::size_t>(face)].insert(PolygonWithHoles(outer, inner.begin(), inner.end()));
    }
  }
  return own(new SphericalPolygonCone(std::move(f), serialized));
}

}  // namespace vantage::plugins::exact
