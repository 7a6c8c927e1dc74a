#pragma once
// GLSL of the discrete-gl backend (docs/accessibility.md explains each test). Programs:
//  - "raster": plain perspective rasterization (the 1998 method) for the centre policy of a
//    line probe; GL's pixel-centre coverage rule is exactly centre sampling, and the fragment
//    shader clips to the spherical shell near < |x| < far.
//  - "coverage": pessimistic and optimistic sampling of a line probe. A geometry shader clips
//    each triangle to the face's frustum (grown by a pixel) in view space, projects it onto the
//    face plane, and emits it grown by the pixel square (Minkowski sum: every pixel the
//    triangle touches has its centre inside) or shrunk by it (erosion: only pixels wholly
//    covered); plain centre rasterization then does the rest.
//  - "contour": optimistic sampling of a half-line: mesh edges that may bound the blocked
//    region seen from the point, grown by the pixel square, mark pixels that may be free.
//  - "dilated": a geometry shader emits, per triangle and cube face, a screen-space box that
//    bounds every pixel the grown triangle can affect; the fragment shader decides each pixel by
//    segment-triangle distance against the probe radius.
// Vertices arrive as float hi + lo pairs and tip points likewise, so that x - p is formed with
// no loss when x is close to p (a point on the surface and its own face).

namespace vantage::plugins::gl {

inline constexpr const char* kCommonHeader = R"(#version 330 core
uniform samplerBuffer uPoints;   // two texels per point: hi, lo
uniform int uPointBase;
uniform int uN;                  // face resolution
uniform vec2 uAtlas;             // atlas size in pixels
uniform vec3 uFaceS[6];
uniform vec3 uFaceT[6];
uniform vec3 uFaceA[6];
uniform float uNear;             // effective near (>= epsilon)
uniform float uFar;              // far, or a huge number for a halfPx-line
uniform float uEps;              // geometry closer than this to the point is ignored
uniform float uRadius;           // probe radius (0: a line)
uniform int uPolicy;             // 0 centre, 1 pessimistic, 2 optimistic
uniform int uMode;               // coverage program: 0 touched pixels, 1 of triangles cut by near/far, 2 wholly covered pixels
)";

inline constexpr const char* kRasterVertex = R"(
layout(location = 0) in vec3 aHi;
layout(location = 1) in vec3 aLo;
layout(location = 2) in vec3 aNormal;   // unit normal of the vertex's triangle
out vec3 vView;
flat out ivec2 vTile;
flat out float vPlane;
out float gl_ClipDistance[5];
void main() {
  int point = gl_InstanceID / 6;
  int face = gl_InstanceID - point * 6;
  vec3 ph = texelFetch(uPoints, 2 * (uPointBase + point)).xyz;
  vec3 pl = texelFetch(uPoints, 2 * (uPointBase + point) + 1).xyz;
  vec3 rel = (aHi - ph) + (aLo - pl);
  vec3 v = vec3(dot(uFaceS[face], rel), dot(uFaceT[face], rel), dot(uFaceA[face], rel));
  vView = v;
  vTile = ivec2(face, point);
  vPlane = dot(aNormal, rel);  // distance of the point from the triangle's plane
  // Perspective onto the face plane z = 1; near plane just inside the epsilon ball.
  float n = uEps * 0.57;
  vec4 clip = vec4(v.x, v.y, 0.0, v.z);
  gl_ClipDistance[0] = clip.w - clip.x;
  gl_ClipDistance[1] = clip.w + clip.x;
  gl_ClipDistance[2] = clip.w - clip.y;
  gl_ClipDistance[3] = clip.w + clip.y;
  gl_ClipDistance[4] = v.z - n;
  // Map the face's [-1, 1]^2 into its tile of the atlas (face across, point down).
  vec2 scale = vec2(float(uN)) / uAtlas;
  vec2 offset = (vec2(float(face), float(point)) * float(uN)) / uAtlas * 2.0 - 1.0 + scale;
  gl_Position = vec4(clip.xy * scale + offset * clip.w, 0.0, clip.w);
}
)";

inline constexpr const char* kRasterFragment = R"(
in vec3 vView;
flat in ivec2 vTile;
flat in float vPlane;
out vec4 outColor;
void main() {
  // A triangle whose plane contains the point (its own face) is seen edge-on: measure zero.
  if (abs(vPlane) < uEps) discard;
  // Clip distances keep a triangle inside its tile; this guards the tile edges exactly.
  if (ivec2(gl_FragCoord.xy) / uN != vTile) discard;
  float d = length(vView);
  if (d <= uNear || d >= uFar) discard;
  outColor = vec4(1.0);
}
)";

inline constexpr const char* kExactVertex = R"(
layout(location = 0) in vec3 aHi;
layout(location = 1) in vec3 aLo;
layout(location = 2) in vec3 aNormal;   // triangles: the normal; edges: x = 1 for a flagged edge
out vec3 vRel;
flat out int vInstance;
flat out float vFlag;
void main() {
  int point = gl_InstanceID / 6;
  vec3 ph = texelFetch(uPoints, 2 * (uPointBase + point)).xyz;
  vec3 pl = texelFetch(uPoints, 2 * (uPointBase + point) + 1).xyz;
  vRel = (aHi - ph) + (aLo - pl);
  vInstance = gl_InstanceID;
  vFlag = aNormal.x;
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
)";

inline constexpr const char* kExactGeometry = R"(
layout(triangles) in;
layout(triangle_strip, max_vertices = 4) out;
in vec3 vRel[];
flat in int vInstance[];
flat out vec3 gA;
flat out vec3 gB;
flat out vec3 gC;
flat out ivec2 gTile;

void emitBox(vec2 lo, vec2 hi, int face, int point) {
  // lo/hi in face coordinates [-1, 1]; widen by a margin of pixels, clamp to the face.
  float margin = 2.0 * 2.0 / float(uN);
  lo = max(lo - margin, vec2(-1.0));
  hi = min(hi + margin, vec2(1.0));
  if (lo.x >= hi.x || lo.y >= hi.y) return;
  vec2 tile = vec2(float(face), float(point)) * float(uN);
  vec2 p0 = (tile + (lo * 0.5 + 0.5) * float(uN)) / uAtlas * 2.0 - 1.0;
  vec2 p1 = (tile + (hi * 0.5 + 0.5) * float(uN)) / uAtlas * 2.0 - 1.0;
  gTile = ivec2(face, point);
  gl_Position = vec4(p0.x, p0.y, 0.0, 1.0); EmitVertex();
  gTile = ivec2(face, point);
  gl_Position = vec4(p1.x, p0.y, 0.0, 1.0); EmitVertex();
  gTile = ivec2(face, point);
  gl_Position = vec4(p0.x, p1.y, 0.0, 1.0); EmitVertex();
  gTile = ivec2(face, point);
  gl_Position = vec4(p1.x, p1.y, 0.0, 1.0); EmitVertex();
  EndPrimitive();
}

void main() {
  int point = vInstance[0] / 6;
  int face = vInstance[0] - point * 6;
  vec3 v[3];
  for (int i = 0; i < 3; ++i)
    v[i] = vec3(dot(uFaceS[face], vRel[i]), dot(uFaceT[face], vRel[i]), dot(uFaceA[face], vRel[i]));
  gA = v[0]; gB = v[1]; gC = v[2];

  vec3 n = cross(v[1] - v[0], v[2] - v[0]);
  float nl = length(n);
  if (nl <= 0.0) return;                      // degenerate triangle
  float h = abs(dot(n, v[0])) / nl;           // distance from the point to the plane
  float dmax = max(length(v[0]), max(length(v[1]), length(v[2])));
  if (h >= uFar + uRadius) return;            // wholly beyond the far end
  if (dmax <= uNear - uRadius) return;        // wholly inside the near end
  // A direction of this face that the segment (near, far) follows has its segment points at
  // z >= near / sqrt(3) in the face's frame; nothing closer to the face plane can matter.
  float clipZ = max(uEps, uNear) * 0.577;
  {
    // Points within the radius of the triangle lie in its view-frame bounding box grown by the
    // radius; clipped to z >= clipZ it stays a box, whose projection is bounded by its corners.
    vec3 lo3 = min(v[0], min(v[1], v[2])) - vec3(uRadius), hi3 = max(v[0], max(v[1], v[2])) + vec3(uRadius);
    lo3.z = max(lo3.z, clipZ);
    if (lo3.z > hi3.z) return;
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 8; ++k) {
      vec3 c = vec3((k & 1) != 0 ? hi3.x : lo3.x, (k & 2) != 0 ? hi3.y : lo3.y, (k & 4) != 0 ? hi3.z : lo3.z);
      lo = min(lo, c.xy / c.z);
      hi = max(hi, c.xy / c.z);
    }
    emitBox(lo, hi, face, point);
    return;
  }
}
)";

inline constexpr const char* kExactFragment = R"(
flat in vec3 gA;
flat in vec3 gB;
flat in vec3 gC;
flat in ivec2 gTile;
out vec4 outColor;

vec3 closestOnTriangle(vec3 p, vec3 a, vec3 b, vec3 c) {
  vec3 ab = b - a, ac = c - a, ap = p - a;
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  vec3 bp = p - b;
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  vec3 cp = p - c;
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  float va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  float denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Closest points of segments p1-q1 and p2-q2: returns (s, t) parameters.
vec2 closestSegments(vec3 p1, vec3 q1, vec3 p2, vec3 q2) {
  vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  float a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  float s, t;
  if (e <= 0.0) { s = clamp(-dot(d1, r) / a, 0.0, 1.0); return vec2(s, 0.0); }
  float c = dot(d1, r), b = dot(d1, d2), denom = a * e - b * b;
  s = denom > 0.0 ? clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) { t = 0.0; s = clamp(-c / a, 0.0, 1.0); }
  else if (t > 1.0) { t = 1.0; s = clamp((b - c) / a, 0.0, 1.0); }
  return vec2(s, t);
}

// Distance from the segment {t*d : t0 <= t <= t1} (d unit) to the triangle; tq gets the t of
// the closest point on the segment.
float segmentTriangleDistance(vec3 d, float t0, float t1, vec3 a, vec3 b, vec3 c, out float tq) {
  vec3 p = d * t0, q = d * t1;
  // Crossing the triangle?
  vec3 e1 = b - a, e2 = c - a, pv = cross(d, e2);
  float det = dot(e1, pv);
  if (abs(det) > 1e-30) {
    vec3 tv = -a;
    float u = dot(tv, pv) / det;
    vec3 qv = cross(tv, e1);
    float w = dot(d, qv) / det;
    float t = dot(e2, qv) / det;
    if (u >= 0.0 && w >= 0.0 && u + w <= 1.0 && t >= t0 && t <= t1) { tq = t; return 0.0; }
  }
  float best = 1e38;
  vec3 x = closestOnTriangle(p, a, b, c);
  float dist = length(x - p);
  if (dist < best) { best = dist; tq = t0; }
  x = closestOnTriangle(q, a, b, c);
  dist = length(x - q);
  if (dist < best) { best = dist; tq = t1; }
  vec3 ev[3] = vec3[3](a, b, c);
  for (int i = 0; i < 3; ++i) {
    vec2 st = closestSegments(p, q, ev[i], ev[(i + 1) % 3]);
    vec3 sp = mix(p, q, st.x), tp = mix(ev[i], ev[(i + 1) % 3], st.y);
    dist = length(sp - tp);
    if (dist < best) { best = dist; tq = mix(t0, t1, st.x); }
  }
  return best;
}

// The minimum over t in [t0, t1] of dist(t*d, triangle) + s*t, convex in t, by golden sections;
// width gets the last bracket. The value is one the function takes (>= the minimum).
float alongMin(vec3 d, float t0, float t1, vec3 a, vec3 b, vec3 c, float s, out float width) {
  const float g = 0.381966;
  float lo = t0, hi = t1;
  float x1 = lo + g * (hi - lo), x2 = hi - g * (hi - lo);
  float f1 = length(closestOnTriangle(x1 * d, a, b, c) - x1 * d) + s * x1;
  float f2 = length(closestOnTriangle(x2 * d, a, b, c) - x2 * d) + s * x2;
  for (int i = 0; i < 32; ++i) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = lo + g * (hi - lo);
      f1 = length(closestOnTriangle(x1 * d, a, b, c) - x1 * d) + s * x1;
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = hi - g * (hi - lo);
      f2 = length(closestOnTriangle(x2 * d, a, b, c) - x2 * d) + s * x2;
    }
  }
  width = hi - lo;
  float fa = length(closestOnTriangle(t0 * d, a, b, c) - t0 * d) + s * t0;
  float fb = length(closestOnTriangle(t1 * d, a, b, c) - t1 * d) + s * t1;
  return min(min(f1, f2), min(fa, fb));
}

void main() {
  ivec2 pix = ivec2(gl_FragCoord.xy) - gTile * uN;
  if (pix.x < 0 || pix.y < 0 || pix.x >= uN || pix.y >= uN) discard;
  float x0 = 2.0 * float(pix.x) / float(uN) - 1.0, x1 = 2.0 * float(pix.x + 1) / float(uN) - 1.0;
  float y0 = 2.0 * float(pix.y) / float(uN) - 1.0, y1 = 2.0 * float(pix.y + 1) / float(uN) - 1.0;
  vec3 corner[4] = vec3[4](vec3(x0, y0, 1.0), vec3(x1, y0, 1.0), vec3(x1, y1, 1.0), vec3(x0, y1, 1.0));
  vec3 centre = normalize(vec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), 1.0));
  float chord = 0.0;
  for (int i = 0; i < 4; ++i) chord = max(chord, length(normalize(corner[i]) - centre));
  vec3 tri[3] = vec3[3](gA, gB, gC);
  float dmax = max(length(gA), max(length(gB), length(gC)));
  // Dilated probes only; the line answer of the same policy is drawn into the same tile by the
  // coverage program, which keeps the result monotone in the radius.
  bool blocked = false;
  if (uRadius > 0.0) {
    float t1 = min(uFar, dmax + uRadius);
    float t0 = uNear;
    if (t1 > t0) {
      float tq;
      float dist = segmentTriangleDistance(centre, t0, t1, gA, gB, gC, tq);
      // Any direction u of the pixel has |t u - t centre| <= t chord: its segment's distance to
      // the triangle lies within min_t (dist(t centre) -/+ t chord). The cheap bounds (the
      // centre segment's distance, less t1 chord or plus tq chord) decide most pixels; the rest
      // are decided by that minimum (docs/design.md §2, Probe volume). 1e-5 t1: float rounding.
      float k = chord * 1.0001, width;
      if (uPolicy == 0) blocked = dist < uRadius;
      else if (uPolicy == 1) {
        blocked = dist < uRadius;
        if (!blocked && dist < uRadius + t1 * k)
          blocked = alongMin(centre, t0, t1, gA, gB, gC, -k, width) - (1.0 + k) * width - 1e-5 * t1 < uRadius;
      } else {
        blocked = dist + tq * k < uRadius;
        if (!blocked && dist < uRadius)
          blocked = alongMin(centre, t0, t1, gA, gB, gC, k, width) + 1e-5 * t1 < uRadius;
      }
    }
  }
  if (!blocked) discard;
  outColor = vec4(1.0);
}
)";

inline constexpr const char* kGeometryHelpers = R"(
vec3 poly[10];
int count;

// Keeps the part of the polygon with dot(plane.xyz, p) + plane.w >= 0.
void clipAgainst(vec4 plane) {
  vec3 outPoly[10];
  int outCount = 0;
  for (int i = 0; i < count; ++i) {
    vec3 a = poly[i], b = poly[(i + 1) % count];
    float da = dot(plane.xyz, a) + plane.w, db = dot(plane.xyz, b) + plane.w;
    if (da >= 0.0) outPoly[outCount++] = a;
    if ((da >= 0.0) != (db >= 0.0)) outPoly[outCount++] = mix(a, b, da / (da - db));
  }
  count = outCount;
  for (int i = 0; i < outCount; ++i) poly[i] = outPoly[i];
}

// The same for a segment poly[0]-poly[1] (count 2, or 0 when wholly cut away).
void clipSegment(vec4 plane) {
  if (count == 0) return;
  float da = dot(plane.xyz, poly[0]) + plane.w, db = dot(plane.xyz, poly[1]) + plane.w;
  if (da < 0.0 && db < 0.0) { count = 0; return; }
  if (da < 0.0) poly[0] = mix(poly[0], poly[1], da / (da - db));
  else if (db < 0.0) poly[1] = mix(poly[0], poly[1], da / (da - db));
}

ivec2 tileOf;
vec2 tileOrigin;
void emit(vec2 faceXY) {
  vec2 p = (tileOrigin + (faceXY * 0.5 + 0.5) * float(uN)) / uAtlas * 2.0 - 1.0;
  gTile = tileOf;
  gl_Position = vec4(p, 0.0, 1.0);
  EmitVertex();
}

// The convex polygon q shrunk by the pixel square (each edge moved inwards by the square's
// support along its normal): centre sampling of it gives the pixels wholly inside q. Emits
// nothing when the polygon vanishes.
void emitShrunkPolygon(vec2 q[10], float h) {
  float area = 0.0;
  for (int i = 0; i < count; ++i) { vec2 a = q[i], b = q[(i + 1) % count]; area += a.x * b.y - a.y * b.x; }
  if (abs(area) < 1e-12) return;
  float orient = sign(area);
  vec3 lines[10];  // inward normal (xy) and offset (z): inside when dot(xy, p) >= z
  for (int i = 0; i < count; ++i) {
    vec2 a = q[i], b = q[(i + 1) % count];
    vec2 d = b - a;
    vec2 nrm = orient * vec2(-d.y, d.x);
    float len = length(nrm);
    if (len < 1e-20) return;  // a repeated vertex: give up (conservative)
    nrm /= len;
    lines[i] = vec3(nrm, dot(nrm, a) + h * (abs(nrm.x) + abs(nrm.y)));
  }
  vec2 r[10];
  for (int i = 0; i < count; ++i) {
    vec3 l0 = lines[(i + count - 1) % count], l1 = lines[i];
    float det = l0.x * l1.y - l0.y * l1.x;
    if (abs(det) < 1e-12) return;
    r[i] = vec2(l0.z * l1.y - l0.y * l1.z, l0.x * l1.z - l0.z * l1.x) / det;
  }
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < count; ++j)
      if (dot(lines[j].xy, r[i]) < lines[j].z - 1e-6) return;  // collapsed
  for (int i = 0; i < count; ++i) {
    int k = (i % 2 == 0) ? i / 2 : count - 1 - i / 2;
    emit(r[k]);
  }
  EndPrimitive();
}

// The segment a-b grown by the square of half size h: the band swept by the square, the square
// at a, and (when both ends are wanted) the square at b.
void emitGrownSegment(vec2 a, vec2 b, float h, bool bothEnds) {
  vec2 d = b - a;
  vec2 c = h * vec2(d.y >= 0.0 ? 1.0 : -1.0, d.x >= 0.0 ? -1.0 : 1.0);  // extreme corner across the segment
  emit(a + c); emit(b + c); emit(a - c); emit(b - c);
  EndPrimitive();
  emit(a + vec2(-h, -h)); emit(a + vec2(h, -h)); emit(a + vec2(-h, h)); emit(a + vec2(h, h));
  EndPrimitive();
  if (bothEnds) {
    emit(b + vec2(-h, -h)); emit(b + vec2(h, -h)); emit(b + vec2(-h, h)); emit(b + vec2(h, h));
    EndPrimitive();
  }
}
)";

inline constexpr const char* kCoverageGeometry = R"(
layout(triangles) in;
layout(triangle_strip, max_vertices = 90) out;
in vec3 vRel[];
flat in int vInstance[];
flat out ivec2 gTile;

GEOMETRY_HELPERS
void main() {
  int point = vInstance[0] / 6;
  int face = vInstance[0] - point * 6;
  vec3 v[3];
  for (int i = 0; i < 3; ++i)
    v[i] = vec3(dot(uFaceS[face], vRel[i]), dot(uFaceT[face], vRel[i]), dot(uFaceA[face], vRel[i]));
  vec3 n = cross(v[1] - v[0], v[2] - v[0]);
  float nl = length(n);
  if (nl <= 0.0) return;
  float h = abs(dot(n, v[0])) / nl;            // the plane's distance: no hit is nearer
  float dmax = max(length(v[0]), max(length(v[1]), length(v[2])));  // no hit is farther
  if (uMode == 2) {
    // Wholly covered pixels only: every direction hits this triangle within (near, far).
    if (h <= uNear || h < uEps || dmax >= uFar) return;
  } else {
    if (h >= uFar || dmax <= uNear) return;
  }
  // uMode 1 (optimistic): only triangles cut by the near or far sphere, whose cut edges may
  // bound free directions; their touched pixels are marked "may be free".
  if (uMode == 1 && !(h < uNear && dmax > uNear) && !(h < uFar && dmax > uFar)) return;
  // Half a pixel in face coordinates, plus a little for the rasterizer's sub-pixel snapping.
  float halfPx = (1.0 + 1.0 / 64.0) / float(uN);
  // Clip to z >= clipZ (segment points of this face's directions lie there) and to the face's
  // frustum grown by two pixels: all in view space, where coordinates stay small.
  float clipZ = max(uEps, uNear) * 0.577;
  float grow = 1.0 + 4.0 / float(uN);
  count = 3;
  poly[0] = v[0]; poly[1] = v[1]; poly[2] = v[2];
  clipAgainst(vec4(0.0, 0.0, 1.0, -clipZ));
  clipAgainst(vec4(-1.0, 0.0, grow, 0.0));
  clipAgainst(vec4(1.0, 0.0, grow, 0.0));
  clipAgainst(vec4(0.0, -1.0, grow, 0.0));
  clipAgainst(vec4(0.0, 1.0, grow, 0.0));
  if (count == 0) return;
  vec2 q[10];
  for (int i = 0; i < count; ++i) q[i] = poly[i].xy / poly[i].z;
  tileOf = ivec2(face, point);
  tileOrigin = vec2(float(face), float(point)) * float(uN);
  if (uMode == 2) {
    emitShrunkPolygon(q, halfPx);
    return;
  }

  // The polygon grown by the pixel square: the polygon, then per edge the band swept by the
  // square and the square at its first vertex.
  for (int i = 0; i < count; ++i) {
    int k = (i % 2 == 0) ? i / 2 : count - 1 - i / 2;
    emit(q[k]);
  }
  EndPrimitive();
  for (int i = 0; i < count; ++i) emitGrownSegment(q[i], q[(i + 1) % count], halfPx, false);
}
)";

// Optimistic sampling: the edges of the obstacle mesh that can bound the blocked region as seen
// from the point. An edge is interior to the projection when its two triangles lie on opposite
// sides of the plane through the point and the edge; otherwise (a contour, an open or
// non-manifold edge, or a triangle seen edge-on) every pixel it touches may hold a free
// direction. Input: lines with adjacency (opposite vertex of triangle 1, edge start, edge end,
// opposite vertex of triangle 2); vFlag marks edges without a proper second triangle.
inline constexpr const char* kContourGeometry = R"(
layout(lines_adjacency) in;
layout(triangle_strip, max_vertices = 12) out;
in vec3 vRel[];
flat in int vInstance[];
flat in float vFlag[];
flat out ivec2 gTile;
GEOMETRY_HELPERS
void main() {
  int point = vInstance[0] / 6;
  int face = vInstance[0] - point * 6;
  vec3 v[4];
  for (int i = 0; i < 4; ++i)
    v[i] = vec3(dot(uFaceS[face], vRel[i]), dot(uFaceT[face], vRel[i]), dot(uFaceA[face], vRel[i]));
  vec3 m = cross(v[1], v[2]);
  float ml = length(m);
  float sa = dot(m, v[0]), sb = dot(m, v[3]);
  float tol = 1e-6 * ml * max(length(v[0]), length(v[3]));
  bool interior = vFlag[3] == 0.0 && ml > 0.0 && ((sa > tol && sb < -tol) || (sa < -tol && sb > tol));
  if (interior) return;
  float clipZ = uEps * 0.577;  // independent of the segment: contours are the same for every (near, far)
  float grow = 1.0 + 4.0 / float(uN);
  count = 2;
  poly[0] = v[1]; poly[1] = v[2];
  clipSegment(vec4(0.0, 0.0, 1.0, -clipZ));
  clipSegment(vec4(-1.0, 0.0, grow, 0.0));
  clipSegment(vec4(1.0, 0.0, grow, 0.0));
  clipSegment(vec4(0.0, -1.0, grow, 0.0));
  clipSegment(vec4(0.0, 1.0, grow, 0.0));
  if (count == 0) return;
  tileOf = ivec2(face, point);
  tileOrigin = vec2(float(face), float(point)) * float(uN);
  float halfPx = (1.0 + 1.0 / 64.0) / float(uN);
  emitGrownSegment(poly[0].xy / poly[0].z, poly[1].xy / poly[1].z, halfPx, true);
}
)";

inline constexpr const char* kCoverageFragment = R"(
flat in ivec2 gTile;
out vec4 outColor;
void main() {
  if (ivec2(gl_FragCoord.xy) / uN != gTile) discard;
  outColor = vec4(1.0);
}
)";

}  // namespace vantage::plugins::gl
