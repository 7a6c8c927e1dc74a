// Small helpers of the viewer: the page's base64 arrays, labels, rods between two points, polylines.
import * as THREE from 'three';

/** The bytes of a base64 text (the page's arrays and cube-map bits). */
export function decodeBase64(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; ++i) bytes[i] = raw.charCodeAt(i);
  return bytes;
}

/** A colour from [r, g, b] in 0..255, sRGB as the report's pictures and tables have it. */
export function rgb(c) {
  return new THREE.Color().setRGB(c[0] / 255, c[1] / 255, c[2] / 255, THREE.SRGBColorSpace);
}

/** A text label that always faces the camera, `height` scene units tall. */
export function makeLabel(text, height, colour = '#222222') {
  const canvas = document.createElement('canvas');
  const px = 48;
  const ctx = canvas.getContext('2d');
  ctx.font = `${px}px sans-serif`;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 8;
  canvas.height = px + 12;
  ctx.font = `${px}px sans-serif`;
  ctx.fillStyle = colour;
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 4, canvas.height / 2);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false, transparent: true }));
  sprite.scale.set((height * canvas.width) / canvas.height, height, 1);
  sprite.renderOrder = 10;
  return sprite;
}

const UP = new THREE.Vector3(0, 1, 0);

/** A round rod from a to b (a capsule when `caps`), or a line where the radius is 0. */
export function rod(a, b, radius, material, caps = true) {
  const axis = new THREE.Vector3().subVectors(b, a);
  const length = axis.length();
  if (radius <= 0 || length === 0) {
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([a, b]), new THREE.LineBasicMaterial({ color: material.color }));
    return line;
  }
  const geometry = caps ? new THREE.CapsuleGeometry(radius, length, 6, 16) : new THREE.CylinderGeometry(radius, radius, length, 16);
  const mesh = new THREE.Mesh(geometry, material);
  mesh.position.copy(a).addScaledVector(axis, 0.5);
  mesh.quaternion.setFromUnitVectors(UP, axis.normalize());
  return mesh;
}

/** A polyline through points ([x, y, z] lists). */
export function polyline(points, colour) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p)));
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
}

/** Line segments, each a pair of [x, y, z] lists. */
export function segments(pairs, colour) {
  const flat = [];
  for (const [a, b] of pairs) flat.push(new THREE.Vector3(...a), new THREE.Vector3(...b));
  return new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(flat), new THREE.LineBasicMaterial({ color: colour }));
}

/** Markers (spheres) at points, one instanced mesh; the i-th instance is points[i]. */
export function markers(points, radius, colours) {
  const mesh = new THREE.InstancedMesh(new THREE.SphereGeometry(radius, 12, 8), new THREE.MeshPhongMaterial(), points.length);
  const m = new THREE.Matrix4();
  points.forEach((p, i) => {
    m.makeTranslation(p[0], p[1], p[2]);
    mesh.setMatrixAt(i, m);
    mesh.setColorAt(i, Array.isArray(colours) ? colours[i] : colours);
  });
  mesh.instanceMatrix.needsUpdate = true;
  if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  mesh.computeBoundingSphere();
  return mesh;
}
