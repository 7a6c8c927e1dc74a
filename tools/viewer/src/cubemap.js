// The cube-map layout of docs/design.md §4 (framework/include/vantage/CubeMap.h), which reports
// use for cones: face order +X, -X, +Y, -Y, +Z, -Z; in a face, column <-> s and row <-> t; with
// sc = 2s - 1, tc = 2t - 1 the unnormalised direction is
// +X:(1,-tc,-sc) -X:(-1,-tc,sc) +Y:(sc,1,tc) -Y:(sc,-1,-tc) +Z:(sc,-tc,1) -Z:(-sc,-tc,-1).
// Bit k of a bitmap is pixel (face, row, col) with k = (face * N + row) * N + col, bit k & 7 of
// byte k >> 3 (CubeBitmap::toBase64).

const FRAMES = [
  { axis: [1, 0, 0], s: [0, 0, -1], t: [0, -1, 0] },
  { axis: [-1, 0, 0], s: [0, 0, 1], t: [0, -1, 0] },
  { axis: [0, 1, 0], s: [1, 0, 0], t: [0, 0, 1] },
  { axis: [0, -1, 0], s: [1, 0, 0], t: [0, 0, -1] },
  { axis: [0, 0, 1], s: [1, 0, 0], t: [0, -1, 0] },
  { axis: [0, 0, -1], s: [-1, 0, 0], t: [0, -1, 0] },
];

/** The unit direction through face coordinates sc, tc in [-1, 1] of a face. */
export function faceDirection(face, sc, tc) {
  const f = FRAMES[face];
  const d = [0, 1, 2].map((i) => f.axis[i] + sc * f.s[i] + tc * f.t[i]);
  const n = Math.hypot(d[0], d[1], d[2]);
  return [d[0] / n, d[1] / n, d[2] / n];
}

/** The pixel (face, row, col) whose solid angle holds a direction (ties to the lower face). */
export function locate(d, n) {
  let face = 0;
  let best = -Infinity;
  for (let k = 0; k < 6; ++k) {
    const a = FRAMES[k].axis;
    const depth = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
    if (depth > best + 1e-15) {
      best = depth;
      face = k;
    }
  }
  const f = FRAMES[face];
  const dot = (u) => d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
  const sc = dot(f.s) / best;
  const tc = dot(f.t) / best;
  const clamp = (x) => Math.min(n - 1, Math.max(0, Math.floor(((x + 1) / 2) * n)));
  return { face, row: clamp(tc), col: clamp(sc) };
}

// The solid angle of the part of a face with sc < x, tc < y, from (0, 0): the standard
// area element of a cube face, integrated.
function cornerAngle(x, y) {
  return Math.atan2(x * y, Math.sqrt(x * x + y * y + 1));
}

/** The exact solid angle of pixel (row, col) of an N x N face. */
export function pixelSolidAngle(row, col, n) {
  const x0 = (2 * col) / n - 1;
  const x1 = (2 * (col + 1)) / n - 1;
  const y0 = (2 * row) / n - 1;
  const y1 = (2 * (row + 1)) / n - 1;
  return cornerAngle(x1, y1) - cornerAngle(x0, y1) - cornerAngle(x1, y0) + cornerAngle(x0, y0);
}

/** A bitmap read from a report's cone ({representation: "cubemap", resolution, bits}). */
export class CubeBitmap {
  constructor(resolution, bytes) {
    this.n = resolution;
    this.bytes = bytes;
    const need = Math.ceil((6 * resolution * resolution) / 8);
    if (bytes.length !== need) throw new Error(`a cube map of resolution ${resolution} needs ${need} bytes, the report has ${bytes.length}`);
  }

  test(face, row, col) {
    const k = (face * this.n + row) * this.n + col;
    return ((this.bytes[k >> 3] >> (k & 7)) & 1) === 1;
  }

  /** The directions' solid angle: the sum over the set pixels. */
  solidAngle() {
    let sum = 0;
    for (let face = 0; face < 6; ++face)
      for (let row = 0; row < this.n; ++row)
        for (let col = 0; col < this.n; ++col) if (this.test(face, row, col)) sum += pixelSolidAngle(row, col, this.n);
    return sum;
  }
}
