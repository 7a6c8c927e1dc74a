// `discrete-gl`: the 1998 paper's discrete accessibility method. The obstacles are rendered
// from each tip point onto the six faces of a cube map with OpenGL, offscreen through OSMesa
// (Mesa's llvmpipe: no display and no GPU needed); a pixel left empty is a free direction.
// Many points are rendered in one instanced draw into an atlas and read back at once.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "Shaders.h"
#include "vantage/Accessibility.h"
#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Solid.h"

namespace vantage::plugins {
namespace {

SamplingPolicy parsePolicy(const std::string& s) {
  if (s == "pessimistic") return SamplingPolicy::Pessimistic;
  if (s == "optimistic") return SamplingPolicy::Optimistic;
  return SamplingPolicy::Center;
}

void splitDouble(double v, float& hi, float& lo) {
  hi = static_cast<float>(v);
  lo = static_cast<float>(v - static_cast<double>(hi));
}

class GlProgram {
 public:
  GlProgram() = default;
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;
  ~GlProgram() {
    if (id_) glDeleteProgram(id_);
  }
  void build(const std::vector<std::pair<GLenum, std::string>>& stages, const std::string& name) {
    id_ = glCreateProgram();
    std::vector<GLuint> shaders;
    for (const auto& [type, source] : stages) {
      GLuint s = glCreateShader(type);
      const char* text = source.c_str();
      glShaderSource(s, 1, &text, nullptr);
      glCompileShader(s);
      GLint ok = 0;
      glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
      if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        throw PluginError("discrete-gl: the " + name + " shader did not compile: " + log);
      }
      glAttachShader(id_, s);
      shaders.push_back(s);
    }
    glLinkProgram(id_);
    GLint ok = 0;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    for (GLuint s : shaders) glDeleteShader(s);
    if (!ok) {
      char log[4096];
      glGetProgramInfoLog(id_, sizeof log, nullptr, log);
      throw PluginError("discrete-gl: the " + name + " program did not link: " + log);
    }
  }
  GLuint id() const { return id_; }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

class DiscreteGlBackend final : public AccessibilityBackend {
  static constexpr int kFloatsPerVertex = 9;  // position hi, position lo, triangle normal

 public:
  explicit DiscreteGlBackend(const ParamValues& p)
      : resolution_(static_cast<int>(p.getInt("resolution"))),
        policy_(parsePolicy(p.getString("policy"))),
        epsilonRelative_(p.getDouble("epsilon")),
        maxAtlasRows_(static_cast<int>(p.getInt("max_atlas_pixels"))) {
    createContext();
  }

  ~DiscreteGlBackend() override {
    if (context_) {
      OSMesaMakeCurrent(context_, dummy_.data(), GL_UNSIGNED_BYTE, 4, 4);
      releaseScene();
      if (fbo_) glDeleteFramebuffers(1, &fbo_);
      if (colour_) glDeleteRenderbuffers(1, &colour_);
      if (pointTex_) glDeleteTextures(1, &pointTex_);
      if (pointBuf_) glDeleteBuffers(1, &pointBuf_);
      raster_.reset();
      dilated_.reset();
      coverage_.reset();
      contour_.reset();
      OSMesaDestroyContext(context_);
    }
  }

  AccessibilityCapabilities capabilities() const override {
    AccessibilityCapabilities c;
    c.exact = false;
    c.policies = {SamplingPolicy::Center, SamplingPolicy::Pessimistic, SamplingPolicy::Optimistic};
    c.truncated = true;
    c.dilated = true;
    c.threadSafe = false;
    c.batched = true;
    c.coneRepresentation = "cubemap";
    c.resolution = resolution_;
    return c;
  }

  SamplingPolicy policy() const override { return policy_; }

  void setObstacles(const ObstacleSet& obstacles) override {
    std::lock_guard lock(mutex_);
    makeCurrent();
    releaseScene();
    solids_ = std::make_unique<const solid::SolidIndex>(obstacles);
    std::vector<float> data;
    data.reserve(obstacles.triangleCount() * 27);
    Box3 box = obstacles.bounds();
    bodyRanges_.clear();
    for (const Body* body : obstacles.bodies) {
      bodyRanges_.push_back({static_cast<GLint>(data.size() / kFloatsPerVertex), 0, 0, 0});
      const auto& m = body->mesh;
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const Vec3 normal = m.areaNormal(t);
        if (normal.squaredNorm() <= 0) continue;
        const Vec3 unit = normal.normalized();
        for (int k = 0; k < 3; ++k) {
          const Vec3 v = m.vertex(t, k);
          float hi[3], lo[3];
          for (int i = 0; i < 3; ++i) splitDouble(v[i], hi[i], lo[i]);
          data.insert(data.end(), {hi[0], hi[1], hi[2], lo[0], lo[1], lo[2], static_cast<float>(unit.x()),
                                   static_cast<float>(unit.y()), static_cast<float>(unit.z())});
        }
      }
    }
    vertexCount_ = static_cast<GLsizei>(data.size() / kFloatsPerVertex);
    for (std::size_t b = 0; b < bodyRanges_.size(); ++b)
      bodyRanges_[b].triCount = (b + 1 < bodyRanges_.size() ? bodyRanges_[b + 1].triFirst : vertexCount_) - bodyRanges_[b].triFirst;
    const std::vector<float> edgeData = buildEdges(obstacles, bodyRanges_);
    edgeVertexCount_ = static_cast<GLsizei>(edgeData.size() / kFloatsPerVertex);
    sceneDiagonal_ = box.isEmpty() ? 1.0 : std::max(box.diagonal().norm(), 1e-12);
    glGenVertexArrays(1, &vao_);
    glBindVertexArray(vao_);
    glGenBuffers(1, &vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    const GLsizei stride = kFloatsPerVertex * sizeof(float);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
    glGenVertexArrays(1, &edgeVao_);
    glBindVertexArray(edgeVao_);
    glGenBuffers(1, &edgeVbo_);
    glBindBuffer(GL_ARRAY_BUFFER, edgeVbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(edgeData.size() * sizeof(float)), edgeData.data(), GL_STATIC_DRAW);
    for (GLuint a = 0; a < 3; ++a) {
      glEnableVertexAttribArray(a);
      glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * a * sizeof(float)));
    }
    glBindVertexArray(0);
    checkGl("uploading the obstacles");
    haveScene_ = true;
  }

  std::vector<ConePtr> pointCones(const AccessibilityQuery& query, const ConeRepresentation& cones,
                                  const Termination& stop, ProgressReporter& progress) override {
    std::lock_guard lock(mutex_);
    if (!haveScene_) throw PluginError("discrete-gl: pointCones called before setObstacles");
    const Segment& seg = query.segment;
    checkQuery("discrete-gl", query);
    makeCurrent();
    const int n = resolution_;
    const int perBatch = std::max(1, std::min<int>(maxAtlasRows_ / n, static_cast<int>(query.points.size())));
    ensureAtlas(6 * n, perBatch * n);

    // The passes drawn into each tile, each into its own channel of the atlas:
    //   R: the line probe is blocked (plain rasterization for centre and optimistic sampling,
    //      every touched pixel for pessimistic sampling);
    //   G: optimistic sampling only, pixels that may hold a free direction although their
    //      centre is blocked (touched by a contour edge, or by a triangle cut by near/far);
    //   B: dilated probes, blocked by the grown obstacle.
    // A pixel is blocked when R (and, for optimistic sampling, not G), or B.
    // Optimistic passes run body by body (R and G of one body at a time, folded on the CPU):
    // a contour of one body must not free a pixel that another body covers wholly, which keeps
    // the result monotone in the obstacles and the identity α(X1 ∪ X2) = α(X1) ∩ α(X2) exact.
    struct Pass {
      const GlProgram* program;
      int channel;
      int mode;
      bool edges;
      bool perBody;
    };
    // Optimistic sampling: a pixel is blocked when one triangle covers it wholly (any segment),
    // or, for a half-line, when its centre is blocked and no contour edge or cut triangle of
    // that body touches it (the boundary of the blocked region is made of those). For truncated
    // segments only the first test is used: it is monotone in (near, far), which the contour
    // test is not.
    const double eps = epsilonRelative_ * sceneDiagonal_;
    const bool optimistic = policy_ == SamplingPolicy::Optimistic;
    const bool halfLine = seg.near <= eps && std::isinf(seg.far);
    const bool contours = optimistic && halfLine;
    std::vector<Pass> passes;
    if (policy_ == SamplingPolicy::Pessimistic) passes.push_back({coverage_.get(), 0, 0, false, false});
    if (policy_ == SamplingPolicy::Center || contours) passes.push_back({raster_.get(), 0, 0, false, contours});
    if (contours) {
      passes.push_back({contour_.get(), 1, 0, true, true});
      passes.push_back({coverage_.get(), 1, 1, false, true});
    }
    if (optimistic) passes.push_back({coverage_.get(), 2, 2, false, false});
    if (seg.radius > 0.0) passes.push_back({dilated_.get(), 2, 0, false, false});
    for (const auto& pass : passes) setUniforms(*pass.program, seg, eps);

    // All query points go into one texture buffer.
    std::vector<float> pts;
    pts.reserve(query.points.size() * 8);
    for (const auto& p : query.points) {
      float hi[3], lo[3];
      for (int i = 0; i < 3; ++i) splitDouble(p[i], hi[i], lo[i]);
      pts.insert(pts.end(), {hi[0], hi[1], hi[2], 0.f, lo[0], lo[1], lo[2], 0.f});
    }
    if (!pointBuf_) glGenBuffers(1, &pointBuf_);
    glBindBuffer(GL_TEXTURE_BUFFER, pointBuf_);
    glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(pts.size() * sizeof(float)), pts.data(), GL_DYNAMIC_DRAW);
    if (!pointTex_) glGenTextures(1, &pointTex_);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_BUFFER, pointTex_);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, pointBuf_);

    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, atlasW_, atlasH_);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);

    std::vector<ConePtr> out;
    out.reserve(query.points.size());
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(atlasW_) * static_cast<std::size_t>(atlasH_) * 4);
    progress.begin("cones (discrete-gl)", query.points.size());
    for (std::size_t base = 0; base < query.points.size(); base += static_cast<std::size_t>(perBatch)) {
      if (stop()) throw InterruptedError("discrete-gl: stopped after " + std::to_string(base) + " of " +
                                         std::to_string(query.points.size()) + " points");
      const int count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(perBatch), query.points.size() - base));
      glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      glClearColor(0, 0, 0, 0);
      glClear(GL_COLOR_BUFFER_BIT);
      auto draw = [&](const Pass& pass, const BodyRange* body) {
        glUseProgram(pass.program->id());
        glUniform1i(pass.program->uniform("uPointBase"), static_cast<GLint>(base));
        glUniform1i(pass.program->uniform("uMode"), pass.mode);
        glColorMask(pass.channel == 0, pass.channel == 1, pass.channel == 2, GL_FALSE);
        // Only plain rasterization uses clip distances (to keep triangles inside their tile).
        for (int i = 0; i < 5; ++i) {
          if (pass.program == raster_.get()) glEnable(GL_CLIP_DISTANCE0 + static_cast<GLenum>(i));
          else glDisable(GL_CLIP_DISTANCE0 + static_cast<GLenum>(i));
        }
        glBindVertexArray(pass.edges ? edgeVao_ : vao_);
        const GLint first = body ? (pass.edges ? body->edgeFirst : body->triFirst) : 0;
        const GLsizei vertices = body ? (pass.edges ? body->edgeCount : body->triCount) : (pass.edges ? edgeVertexCount_ : vertexCount_);
        if (vertices > 0) glDrawArraysInstanced(pass.edges ? GL_LINES_ADJACENCY : GL_TRIANGLES, first, vertices, 6 * count);
      };
      const std::size_t used = static_cast<std::size_t>(atlasW_) * static_cast<std::size_t>(count * n);
      auto readBack = [&] {
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, atlasW_, count * n, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
        checkGl("rendering");
      };
      for (const auto& pass : passes)
        if (!pass.perBody) draw(pass, nullptr);
      // blocked[i]: the atlas pixel i is blocked.
      std::vector<std::uint8_t> blocked(used, 0);
      if (!contours) {
        readBack();
        for (std::size_t i = 0; i < used; ++i) blocked[i] = pixels[4 * i] || pixels[4 * i + 2];
      } else {
        for (const auto& range : bodyRanges_) {
          glColorMask(GL_TRUE, GL_TRUE, GL_FALSE, GL_FALSE);
          glClear(GL_COLOR_BUFFER_BIT);
          for (const auto& pass : passes)
            if (pass.perBody) draw(pass, &range);
          readBack();
          for (std::size_t i = 0; i < used; ++i)
            if ((pixels[4 * i] && !pixels[4 * i + 1]) || pixels[4 * i + 2]) blocked[i] = 1;
        }
        if (bodyRanges_.empty()) {
          readBack();
          for (std::size_t i = 0; i < used; ++i) blocked[i] = pixels[4 * i + 2];
        }
      }
      for (int k = 0; k < count; ++k) {
        CubeBitmap free(n, false);
        for (int f = 0; f < 6; ++f)
          for (int r = 0; r < n; ++r) {
            const std::size_t row = static_cast<std::size_t>(k * n + r) * static_cast<std::size_t>(atlasW_) + static_cast<std::size_t>(f * n);
            for (int c = 0; c < n; ++c)
              if (!blocked[row + static_cast<std::size_t>(c)]) free.set(f, r, c);
          }
        // Segments wholly inside a solid (docs/design.md §2); optimistic cones stay supersets without.
        if (!optimistic) solid::blockInside(free, query.points[base + static_cast<std::size_t>(k)], std::max(seg.near, eps), seg.far, *solids_);
        out.push_back(cones.fromCubeBitmap(std::move(free)));
      }
      progress.advance(base + static_cast<std::size_t>(count));
    }
    progress.end();
    glBindVertexArray(0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return out;
  }

 private:
  void setUniforms(const GlProgram& program, const Segment& seg, double eps) const {
    glUseProgram(program.id());
    glUniform1i(program.uniform("uN"), resolution_);
    glUniform2f(program.uniform("uAtlas"), static_cast<float>(atlasW_), static_cast<float>(atlasH_));
    glUniform1f(program.uniform("uNear"), static_cast<float>(std::max(seg.near, eps)));
    glUniform1f(program.uniform("uFar"), static_cast<float>(std::isinf(seg.far) ? 1e30 : seg.far));
    glUniform1f(program.uniform("uEps"), static_cast<float>(eps));
    glUniform1f(program.uniform("uRadius"), static_cast<float>(seg.radius));
    glUniform1i(program.uniform("uPolicy"), policy_ == SamplingPolicy::Center ? 0 : policy_ == SamplingPolicy::Pessimistic ? 1 : 2);
    float fs[18], ft[18], fa[18];
    for (int f = 0; f < 6; ++f) {
      const auto& fr = cubemap::faceFrame(f);
      for (int i = 0; i < 3; ++i) {
        fs[3 * f + i] = static_cast<float>(fr.sAxis[i]);
        ft[3 * f + i] = static_cast<float>(fr.tAxis[i]);
        fa[3 * f + i] = static_cast<float>(fr.axis[i]);
      }
    }
    glUniform3fv(program.uniform("uFaceS"), 6, fs);
    glUniform3fv(program.uniform("uFaceT"), 6, ft);
    glUniform3fv(program.uniform("uFaceA"), 6, fa);
    glUniform1i(program.uniform("uPoints"), 0);
  }

  void createContext() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_) throw PluginError("discrete-gl: OSMesa could not create an OpenGL 3.3 core context");
    dummy_.assign(4 * 4 * 4, 0);
    makeCurrent();
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    maxRenderbuffer_ = maxSize;
    if (6 * resolution_ > maxRenderbuffer_)
      throw PluginError("discrete-gl: resolution " + std::to_string(resolution_) + " needs a " +
                        std::to_string(6 * resolution_) + "-pixel wide buffer; this OpenGL allows " +
                        std::to_string(maxRenderbuffer_));
    maxAtlasRows_ = std::min(maxAtlasRows_, maxRenderbuffer_);
    using namespace gl;
    const std::string header = kCommonHeader;
    raster_ = std::make_unique<GlProgram>();
    raster_->build({{GL_VERTEX_SHADER, header + kRasterVertex}, {GL_FRAGMENT_SHADER, header + kRasterFragment}}, "raster");
    dilated_ = std::make_unique<GlProgram>();
    dilated_->build({{GL_VERTEX_SHADER, header + kExactVertex},
                     {GL_GEOMETRY_SHADER, header + kExactGeometry},
                     {GL_FRAGMENT_SHADER, header + kExactFragment}},
                    "dilated");
    auto withHelpers = [](std::string source) {
      const std::string marker = "GEOMETRY_HELPERS";
      source.replace(source.find(marker), marker.size(), kGeometryHelpers);
      return source;
    };
    coverage_ = std::make_unique<GlProgram>();
    coverage_->build({{GL_VERTEX_SHADER, header + kExactVertex},
                      {GL_GEOMETRY_SHADER, header + withHelpers(kCoverageGeometry)},
                      {GL_FRAGMENT_SHADER, header + kCoverageFragment}},
                     "coverage");
    contour_ = std::make_unique<GlProgram>();
    contour_->build({{GL_VERTEX_SHADER, header + kExactVertex},
                     {GL_GEOMETRY_SHADER, header + withHelpers(kContourGeometry)},
                     {GL_FRAGMENT_SHADER, header + kCoverageFragment}},
                    "contour");
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(1, &colour_);
    checkGl("creating the context");
  }

  void makeCurrent() {
    if (!OSMesaMakeCurrent(context_, dummy_.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw PluginError("discrete-gl: OSMesaMakeCurrent failed");
  }

  void ensureAtlas(int w, int h) {
    if (w == atlasW_ && h <= atlasH_) return;
    atlasW_ = w;
    atlasH_ = std::max(h, atlasH_);
    glBindRenderbuffer(GL_RENDERBUFFER, colour_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, atlasW_, atlasH_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw PluginError("discrete-gl: the " + std::to_string(w) + "x" + std::to_string(h) + " render target is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  // Mesh edges as lines with adjacency: (opposite vertex of triangle 1, edge start, edge end,
  // opposite vertex of triangle 2); the last vertex's normal slot flags edges that do not have
  // exactly two triangles (open or non-manifold edges), which always count as contours.
  struct BodyRange {
    GLint triFirst, triCount, edgeFirst, edgeCount;  // in vertices
  };

  static std::vector<float> buildEdges(const ObstacleSet& obstacles, std::vector<BodyRange>& ranges) {
    std::vector<float> out;
    for (std::size_t b = 0; b < obstacles.bodies.size(); ++b) {
      const auto& m = obstacles.bodies[b]->mesh;
      ranges[b].edgeFirst = static_cast<GLint>(out.size() / kFloatsPerVertex);
      std::map<std::pair<int, int>, std::vector<int>> opposite;  // ordered: deterministic
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        if (m.areaNormal(t).squaredNorm() <= 0) continue;
        for (int k = 0; k < 3; ++k) {
          int a = m.triangles[t][k], e = m.triangles[t][(k + 1) % 3];
          if (a > e) std::swap(a, e);
          opposite[{a, e}].push_back(m.triangles[t][(k + 2) % 3]);
        }
      }
      auto put = [&](int vertex, float flag) {
        float hi[3], lo[3];
        const Vec3& v = m.vertices[static_cast<std::size_t>(vertex)];
        for (int i = 0; i < 3; ++i) splitDouble(v[i], hi[i], lo[i]);
        out.insert(out.end(), {hi[0], hi[1], hi[2], lo[0], lo[1], lo[2], flag, 0.f, 0.f});
      };
      for (const auto& [edge, opp] : opposite) {
        const bool proper = opp.size() == 2;
        put(opp[0], 0.f);
        put(edge.first, 0.f);
        put(edge.second, 0.f);
        put(proper ? opp[1] : opp[0], proper ? 0.f : 1.f);
      }
      ranges[b].edgeCount = static_cast<GLint>(out.size() / kFloatsPerVertex) - ranges[b].edgeFirst;
    }
    return out;
  }

  void releaseScene() {
    if (vbo_) glDeleteBuffers(1, &vbo_);
    if (vao_) glDeleteVertexArrays(1, &vao_);
    if (edgeVbo_) glDeleteBuffers(1, &edgeVbo_);
    if (edgeVao_) glDeleteVertexArrays(1, &edgeVao_);
    vbo_ = vao_ = edgeVbo_ = edgeVao_ = 0;
    haveScene_ = false;
  }

  static void checkGl(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) throw PluginError(std::string("discrete-gl: OpenGL error ") + std::to_string(e) + " while " + what);
  }

  int resolution_;
  SamplingPolicy policy_;
  double epsilonRelative_;
  int maxAtlasRows_;
  int maxRenderbuffer_ = 0;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> dummy_;
  std::unique_ptr<GlProgram> raster_, dilated_, coverage_, contour_;
  GLuint fbo_ = 0, colour_ = 0, vao_ = 0, vbo_ = 0, edgeVao_ = 0, edgeVbo_ = 0, pointBuf_ = 0, pointTex_ = 0;
  GLsizei vertexCount_ = 0, edgeVertexCount_ = 0;
  std::vector<BodyRange> bodyRanges_;
  int atlasW_ = 0, atlasH_ = 0;
  double sceneDiagonal_ = 1.0;
  bool haveScene_ = false;
  std::unique_ptr<const solid::SolidIndex> solids_;
  std::mutex mutex_;
};

}  // namespace

VANTAGE_PLUGINS("discrete-gl",
    factoryOf<AccessibilityBackend>(
        "discrete-gl", "1.0.0",
        "Discrete cones by rendering the obstacles onto the six cube faces (OpenGL 3.3 through OSMesa, "
        "offscreen, no GPU needed); centre, pessimistic and optimistic sampling; truncated segments with "
        "spherical clipping; dilated probes.",
        {ParamSpec::integer("resolution", 32, 8, 1024, "pixels per cube-face edge (N of the 6 x N x N map)"),
         ParamSpec::choice("policy", "center", {"center", "pessimistic", "optimistic"},
                           "sampling policy: center = pixel-centre rays; pessimistic = only wholly free pixels "
                           "(result inside the true cone); optimistic = every pixel with a free direction "
                           "(result contains the true cone)"),
         ParamSpec::real("epsilon", 1e-6, 1e-12, 1e-2,
                         "obstacle geometry within epsilon x (scene bounding-box diagonal) of the tip point is "
                         "ignored: the paper's shrink of a face into its relative interior"),
         ParamSpec::integer("max_atlas_pixels", 8192, 64, 16384,
                            "height limit of the render atlas; points per draw = this / resolution")},
        [](const ParamValues& p) { return new DiscreteGlBackend(p); }))

}  // namespace vantage::plugins
