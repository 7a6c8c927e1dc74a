// The 3-D view of a Vantage report (docs/report.md, "The 3-D view"). report.html carries the
// data in <script type="application/json" id="vantage-viewer-data"> ({task, units, colours,
// bodies, pips, report}) and this script, bundled with three.js; nothing is fetched.
//
// For tests the page says what it drew: once the scene is drawn document.body.dataset.viewer is
// "ready" (or "failed", with dataset.viewerError), dataset.objects the number of objects drawn
// and dataset.counts their number by kind (JSON); window.vantageViewer answers questions about
// the view (where a feature is seen on screen, which cone is open).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

import { buildInspection } from './inspection.js';
import { buildCalibration } from './calibration.js';
import { decodeBase64, makeLabel, rgb } from './draw.js';

/** A body's mesh as a BufferGeometry, its triangles in runs of one face each (groups). */
function bodyGeometry(body) {
  const positions = new Float32Array(decodeBase64(body.positions).buffer);
  const indices = new Uint32Array(decodeBase64(body.indices).buffer);
  if (positions.length !== 3 * body.vertices || indices.length !== 3 * body.triangles)
    throw new Error(`body '${body.name}': the page's mesh does not have the ${body.triangles} triangles it says`);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  g.computeBoundingBox();
  g.computeBoundingSphere();
  return g;
}

/** A round length for the scale bar: 1, 2 or 5 times a power of ten, near a fifth of `size`. */
function roundLength(size) {
  const raw = size / 5;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [5, 2, 1]) if (m * p <= raw) return m * p;
  return p;
}

function addAxesAndScale(scene, box, units, counts) {
  const size = box.getSize(new THREE.Vector3());
  const diag = size.length();
  const axes = new THREE.AxesHelper(0.2 * diag);
  axes.name = 'axes';
  scene.add(axes);
  for (const [k, label] of ['x', 'y', 'z'].entries()) {
    const at = new THREE.Vector3();
    at.setComponent(k, 0.23 * diag);
    const sprite = makeLabel(label, 0.035 * diag, ['#d62728', '#2ca02c', '#1f77b4'][k]);
    sprite.position.copy(at);
    scene.add(sprite);
  }
  // The scale bar: along x, under the front of the scene's box, with a tick at each end.
  const length = roundLength(Math.max(size.x, size.y, size.z));
  const y = box.min.y - 0.08 * diag;
  const z = box.min.z;
  const x0 = box.min.x;
  const tick = 0.02 * diag;
  const points = [
    [x0, y, z], [x0 + length, y, z],
    [x0, y - tick, z], [x0, y + tick, z],
    [x0 + length, y - tick, z], [x0 + length, y + tick, z],
  ].map((p) => new THREE.Vector3(...p));
  const bar = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: 0x222222 }));
  bar.name = 'scale bar';
  scene.add(bar);
  const text = makeLabel(`${length} ${units}`, 0.035 * diag, '#222222');
  text.position.set(x0 + length / 2, y - 3 * tick, z);
  scene.add(text);
  counts.scale_bar = 1;
  counts.axes = 1;
  return length;
}

function start() {
  const holder = document.getElementById('vantage-view');
  const dataNode = document.getElementById('vantage-viewer-data');
  if (!holder || !dataNode) return;
  const data = JSON.parse(dataNode.textContent);
  const report = data.report;

  const width = holder.clientWidth || 900;
  const height = holder.clientHeight || 600;
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(width, height);
  renderer.setClearColor(0xffffff, 1);
  holder.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, -1.3, 2);
  scene.add(sun);
  const fill = new THREE.DirectionalLight(0xffffff, 0.5);
  fill.position.set(-1, 1.3, -1);
  scene.add(fill);

  // The bodies, each one mesh with a group per face.
  const meshes = [];
  const box = new THREE.Box3();
  for (const body of data.bodies) {
    const geometry = bodyGeometry(body);
    box.union(geometry.boundingBox);
    meshes.push({ body, geometry });
  }
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));

  const counts = { bodies: 0 };
  const context = {
    THREE, scene, data, report, meshes, box, counts,
    diag: box.getSize(new THREE.Vector3()).length(),
    colours: { setups: data.colours.setups.map(rgb), unplanned: rgb(data.colours.unplanned), part: rgb(data.colours.part) },
    pickables: [],
    /** Says what was clicked or is playing, under the view. */
    say: (text) => {
      const info = document.getElementById('vantage-info');
      if (info) info.textContent = text;
    },
    requestRender: () => {},
    renderNow: () => {},
  };
  const view = data.task === 'calibration' ? buildCalibration(context) : buildInspection(context);
  for (const m of context.meshes) if (m.object) counts.bodies += 1;
  addAxesAndScale(scene, box, data.units || 'mm', counts);

  const centre = box.getCenter(new THREE.Vector3());
  const diag = box.getSize(new THREE.Vector3()).length();
  const camera = new THREE.PerspectiveCamera(35, width / height, diag / 1000, diag * 20);
  camera.up.set(0, 0, 1);
  camera.position.copy(centre).add(new THREE.Vector3(1, -1.3, 0.9).normalize().multiplyScalar(1.45 * diag));  // views.corner
  camera.lookAt(centre);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  let pending = false;
  const render = () => {
    pending = false;
    renderer.render(scene, camera);
  };
  const requestRender = () => {
    if (!pending) {
      pending = true;
      requestAnimationFrame(render);
    }
  };
  context.requestRender = requestRender;
  context.renderNow = render;
  context.camera = camera;
  controls.addEventListener('change', requestRender);

  // A click (a press and a release close together) picks what is under the pointer.
  const raycaster = new THREE.Raycaster();
  const ndc = (x, y) => {
    const r = renderer.domElement.getBoundingClientRect();
    return new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, -((y - r.top) / r.height) * 2 + 1);
  };
  const hitAt = (x, y) => {
    raycaster.setFromCamera(ndc(x, y), camera);
    const hits = raycaster.intersectObjects(context.pickables, false);
    return hits.length ? hits[0] : null;
  };
  let down = null;
  renderer.domElement.addEventListener('pointerdown', (e) => {
    down = [e.clientX, e.clientY];
  });
  renderer.domElement.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
    down = null;
    const hit = hitAt(e.clientX, e.clientY);
    if (view.pick(hit)) requestRender();
  });

  // Standard views: from above one corner (the first), from below the opposite one, from
  // above, from the front.
  const views = { corner: [1, -1.3, 0.9], below: [-1, 1.3, -0.9], top: [0, -1e-3, 1], front: [0, -1, 0.15] };
  const viewFrom = (towards) => {
    const d = new THREE.Vector3(...towards).normalize();
    camera.position.copy(controls.target).addScaledVector(d, 1.45 * diag);
    camera.up.set(0, 0, 1);
    camera.lookAt(controls.target);
    controls.update();
    render();
  };
  const bar = document.getElementById('vantage-controls');
  if (bar) {
    const group = document.createElement('span');
    group.textContent = 'View: ';
    for (const [name, towards] of Object.entries(views)) {
      const button = document.createElement('button');
      button.textContent = name;
      button.dataset.view = name;
      button.addEventListener('click', () => viewFrom(towards));
      group.appendChild(button);
    }
    bar.prepend(group);
  }

  render();
  const objects = Object.values(counts).reduce((a, b) => a + b, 0);
  document.body.dataset.objects = String(objects);
  document.body.dataset.counts = JSON.stringify(counts);
  document.body.dataset.viewer = 'ready';

  window.vantageViewer = {
    counts,
    /** Page coordinates of a point where `name` (a feature or target) is the nearest thing seen, or null. */
    whereIs(name) {
      const r = renderer.domElement.getBoundingClientRect();
      for (const p of view.samplePoints(name)) {
        const v = p.clone().project(camera);
        if (Math.abs(v.x) > 0.98 || Math.abs(v.y) > 0.98 || v.z > 1) continue;
        const x = r.left + ((v.x + 1) / 2) * r.width;
        const y = r.top + ((1 - v.y) / 2) * r.height;
        const hit = hitAt(x, y);
        if (hit && view.nameOf(hit) === name) return { x, y };
      }
      return null;
    },
    render,
    select: (value) => view.select(value),
    /** Looks from one of the standard views (corner, below, top, front). */
    view: (name) => viewFrom(views[name]),
  };
}

try {
  start();
} catch (e) {
  document.body.dataset.viewer = 'failed';
  document.body.dataset.viewerError = String(e && e.message ? e.message : e);
  const holder = document.getElementById('vantage-view');
  if (holder) holder.textContent = `The 3-D view could not be drawn: ${document.body.dataset.viewerError}`;
  throw e;
}
