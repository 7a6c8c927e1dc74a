// Pictures of a plan: the part rendered offscreen with OSMesa, features coloured by the setup
// that measures them; a cone as an equirectangular map and on a sphere, chosen directions marked.
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <cmath>
#include <map>

#include "Job.h"
#include "vantage/Error.h"

namespace fs = std::filesystem;

namespace vantage::app {

std::array<std::uint8_t, 3> setupColour(int setup) {
  // Ten distinguishable colours (after Tableau 10), repeated; -1 (not planned) is red.
  static const std::array<std::array<std::uint8_t, 3>, 10> palette = {{{31, 119, 180},
                                                                      {255, 127, 14},
                                                                      {44, 160, 44},
                                                                      {148, 103, 189},
                                                                      {140, 86, 75},
                                                                      {227, 119, 194},
                                                                      {188, 189, 34},
                                                                      {23, 190, 207},
                                                                      {127, 127, 127},
                                                                      {174, 199, 232}}};
  if (setup < 0) return {214, 39, 40};
  return palette[static_cast<std::size_t>(setup) % palette.size()];
}

namespace {
constexpr std::array<std::uint8_t, 3> kPartGrey = {200, 200, 196};

// The view: from `towards` (e.g. above one corner), the scene fitted into the picture.
struct View {
  Vec3 right, up, towards;  // towards: from the scene to the eye
  Vec3 centre;
  double halfW = 1, halfH = 1, halfD = 1, depthMid = 0;
  Vec3 ndc(const Vec3& p) const {
    const Vec3 q = p - centre;
    return {q.dot(right) / halfW, q.dot(up) / halfH, -(q.dot(towards) - depthMid) / halfD};
  }
};

View fitView(const Scene& scene, const Vec3& towards, int width, int height) {
  View v;
  v.towards = towards.normalized();
  const Vec3 zUp = std::abs(v.towards.z()) > 0.99 ? Vec3::UnitY() : Vec3::UnitZ();
  v.right = zUp.cross(v.towards).normalized();
  v.up = v.towards.cross(v.right);
  v.centre = scene.bounds().center();
  double w = 0, h = 0, dmin = 1e300, dmax = -1e300;
  for (const auto& b : scene.bodies)
    for (const auto& p : b.mesh.vertices) {
      const Vec3 q = p - v.centre;
      w = std::max(w, std::abs(q.dot(v.right)));
      h = std::max(h, std::abs(q.dot(v.up)));
      dmin = std::min(dmin, q.dot(v.towards));
      dmax = std::max(dmax, q.dot(v.towards));
    }
  // Keep the aspect ratio, with a 6 % margin.
  const double aspect = static_cast<double>(width) / height;
  w = std::max(w, 1e-9) * 1.06;
  h = std::max(h, 1e-9) * 1.06;
  if (w / h > aspect) h = w / aspect;
  else w = h * aspect;
  v.halfW = w;
  v.halfH = h;
  v.depthMid = 0.5 * (dmin + dmax);
  v.halfD = std::max(0.5 * (dmax - dmin) * 1.01, 1e-9);
  return v;
}

/// An OSMesa context drawing into its own RGBA buffer, for one picture.
class OffscreenGl {
 public:
  OffscreenGl(int width, int height) : w_(width), h_(height), buffer_(static_cast<std::size_t>(4 * width * height)) {
    context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!context_) throw Error(ErrorKind::Runtime, "OSMesa could not create a context for the pictures");
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, w_, h_)) {
      OSMesaDestroyContext(context_);
      throw Error(ErrorKind::Runtime, "OSMesa could not make the picture context current");
    }
  }
  ~OffscreenGl() { OSMesaDestroyContext(context_); }
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;
  /// The picture, top row first.
  Canvas canvas() const {
    glFinish();
    Canvas c(w_, h_);
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        const std::uint8_t* p = &buffer_[static_cast<std::size_t>(4 * ((h_ - 1 - y) * w_ + x))];
        c.pixel(x, y, {p[0], p[1], p[2]});
      }
    return c;
  }

 private:
  int w_, h_;
  std::vector<std::uint8_t> buffer_;
  OSMesaContext context_ = nullptr;
};
}  // namespace

void renderPlanPicture(const fs::path& file, const Scene& scene, const std::vector<Feature>& features,
                       const std::vector<int>& setupOf, const Vec3& from, int width, int height) {
  const View view = fitView(scene, from, width, height);
  OffscreenGl gl(width, height);
  glViewport(0, 0, width, height);
  glClearColor(1, 1, 1, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  // Which faces are features, and of which setup.
  std::map<std::pair<std::string, int>, int> faceSetup;
  for (std::size_t f = 0; f < features.size(); ++f)
    if (features[f].face >= 0) faceSetup[{features[f].body, features[f].face}] = setupOf[f];
  const Vec3 light = (view.towards + 0.6 * view.up + 0.3 * view.right).normalized();
  glBegin(GL_TRIANGLES);
  for (const auto& body : scene.bodies)
    for (std::size_t t = 0; t < body.mesh.triangleCount(); ++t) {
      const Vec3 n = body.mesh.areaNormal(t).normalized();
      const auto it = faceSetup.find({body.name, body.mesh.faceIds[t]});
      const auto base = it == faceSetup.end() ? kPartGrey : setupColour(it->second);
      const double shade = 0.35 + 0.65 * std::abs(n.dot(light));
      glColor3d(base[0] / 255.0 * shade, base[1] / 255.0 * shade, base[2] / 255.0 * shade);
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = view.ndc(body.mesh.vertex(t, k));
        glVertex3d(p.x(), p.y(), p.z());
      }
    }
  glEnd();
  // Point features on top, as dots.
  glDisable(GL_DEPTH_TEST);
  glPointSize(7);
  glBegin(GL_POINTS);
  for (std::size_t f = 0; f < features.size(); ++f) {
    if (features[f].face >= 0) continue;
    const auto c = setupColour(setupOf[f]);
    glColor3ub(c[0], c[1], c[2]);
    for (const auto& sp : features[f].points) {
      const Vec3 p = view.ndc(sp.position);
      glVertex3d(p.x(), p.y(), 0);
    }
  }
  glEnd();
  if (glGetError() != GL_NO_ERROR) throw Error(ErrorKind::Runtime, "OpenGL failed drawing " + file.string());
  gl.canvas().save(file);
}

namespace {
std::array<std::uint8_t, 3> coneColour(bool free, double shade = 1) {
  const double r = free ? 140 : 60, g = free ? 210 : 60, b = free ? 140 : 70;
  return {static_cast<std::uint8_t>(r * shade), static_cast<std::uint8_t>(g * shade), static_cast<std::uint8_t>(b * shade)};
}
void cross(Canvas& c, int x, int y, int arm) {
  for (int k = -arm; k <= arm; ++k)
    for (int t = -1; t <= 1; ++t) {
      c.pixel(x + k, y + t, {220, 30, 30});
      c.pixel(x + t, y + k, {220, 30, 30});
    }
}
}  // namespace

void writeConeMapPng(const fs::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks) {
  // Longitude -180..180 left to right, latitude 90..-90 top to bottom; 30-degree graticule.
  const int w = 720, h = 360, n = free.resolution();
  Canvas c(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lon = ((x + 0.5) / w * 2 - 1) * M_PI, lat = (0.5 - (y + 0.5) / h) * M_PI;
      const Vec3 d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      const auto p = cubemap::locate(d, n);
      const bool grid = x % (w / 12) == 0 || y % (h / 6) == 0;
      c.pixel(x, y, grid ? std::array<std::uint8_t, 3>{235, 235, 235} : coneColour(free.test(p.face, p.row, p.col)));
    }
  for (const auto& m : marks) {
    const Vec3 d = m.normalized();
    const double lon = std::atan2(d.y(), d.x()), lat = std::asin(std::clamp(d.z(), -1.0, 1.0));
    cross(c, static_cast<int>((lon / M_PI + 1) / 2 * w), static_cast<int>((0.5 - lat / M_PI) * h), 7);
  }
  c.save(file);
}

void writeConeSpherePng(const fs::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks) {
  // The unit sphere seen from the first mark (the setup direction), else from (1, -1.3, 1),
  // orthographically, +Z up where it can be; the far side is not shown.
  const int size = 320, n = free.resolution();
  const Vec3 towards = marks.empty() ? Vec3(1, -1.3, 1).normalized() : Vec3(marks.front().normalized());
  const Vec3 zUp = std::abs(towards.z()) > 0.99 ? Vec3::UnitY() : Vec3::UnitZ();
  const Vec3 right = zUp.cross(towards).normalized(), up = towards.cross(right);
  Canvas c(size, size);
  const double r = 0.46 * size;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5 - size / 2.0) / r, v = (size / 2.0 - (y + 0.5)) / r;
      if (u * u + v * v > 1) continue;
      const double wv = std::sqrt(1 - u * u - v * v);
      const Vec3 d = u * right + v * up + wv * towards;
      const auto p = cubemap::locate(d, n);
      c.pixel(x, y, coneColour(free.test(p.face, p.row, p.col), 0.55 + 0.45 * wv));
    }
  for (const auto& m : marks) {
    const Vec3 d = m.normalized();
    if (d.dot(towards) < 0) continue;  // on the far side
    cross(c, static_cast<int>(size / 2.0 + d.dot(right) * r), static_cast<int>(size / 2.0 - d.dot(up) * r), 6);
  }
  c.save(file);
}

}  // namespace vantage::app
