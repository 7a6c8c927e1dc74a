// An inspection plan in 3-D: the part with each face feature in its setup's colour, fixtures
// and obstacles see-through, each setup's direction up the ram, the probing points with their
// normals, the probe assembly of a chosen PIP at its points, the sequence's moves (red where a
// move is not verified), the verifier's approach and retract paths of every point, the sequence played as an animation, and a
// feature's cone on a sphere when it is clicked.
import { CubeBitmap, faceDirection, locate } from './cubemap.js';
import { decodeBase64, markers, polyline, rod, segments } from './draw.js';

const MOVE_COLOURS = {
  descend: 0x2ca02c, probe: 0x111111, direct: 0x1f77b4, clearance: 0x17becf, rise: 0x9467bd, index: 0xff7f0e, transit: 0xbcbd22,
};

/** The cone a feature's report gives as a cube map, or null (docs/report.md: gac, gac_cubemap). */
function coneBitmap(feature) {
  const c = feature.gac && feature.gac.representation === 'cubemap' ? feature.gac : feature.gac_cubemap;
  if (!c || !c.bits) return null;
  return new CubeBitmap(c.resolution, decodeBase64(c.bits));
}

export function buildInspection(ctx) {
  const { THREE, scene, report, data, colours, counts, diag, say } = ctx;
  const features = report.features || [];
  const setups = report.setups || [];
  const pips = report.pips || [];
  const setupColour = (s) => (s >= 1 ? colours.setups[(s - 1) % colours.setups.length] : colours.unplanned);
  const key = (body, face) => `${body}\u0000${face}`;
  const faceFeature = new Map();
  features.forEach((f, i) => {
    if (f.face !== undefined && f.face !== null) faceFeature.set(key(f.body, f.face), i);
  });

  // Bodies: material 0 the part's grey, 1 + k setup k + 1, then "not measured".
  const partMaterials = [new THREE.MeshLambertMaterial({ color: colours.part, flatShading: true, side: THREE.DoubleSide })];
  for (let s = 1; s <= Math.max(1, setups.length); ++s)
    partMaterials.push(new THREE.MeshLambertMaterial({ color: setupColour(s), flatShading: true, side: THREE.DoubleSide }));
  const unplannedIndex = partMaterials.length;
  partMaterials.push(new THREE.MeshLambertMaterial({ color: colours.unplanned, flatShading: true, side: THREE.DoubleSide }));
  const others = new THREE.MeshPhongMaterial({ color: 0x8fa3b8, flatShading: true, transparent: true, opacity: 0.45, side: THREE.DoubleSide, depthWrite: false });
  const drawnFeatures = new Set();
  for (const m of ctx.meshes) {
    const { body, geometry } = m;
    const workpiece = body.role === 'workpiece';
    for (const [face, first, count] of body.faces) {
      const f = faceFeature.get(key(body.name, face));
      let material = 0;
      if (f !== undefined) {
        const s = features[f].setup;
        material = s ? s : unplannedIndex;
        drawnFeatures.add(f);
      }
      geometry.addGroup(first, count, material);
    }
    const mesh = new THREE.Mesh(geometry, workpiece ? partMaterials : others);
    mesh.name = body.name;
    mesh.userData = { body };
    scene.add(mesh);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry, 25), new THREE.LineBasicMaterial({ color: 0x555555, transparent: true, opacity: 0.5 }));
    scene.add(edges);
    m.object = mesh;
    ctx.pickables.push(mesh);
  }

  // Which feature a hit on a body's mesh is on: the face run its triangle lies in.
  const featureOfHit = (hit) => {
    if (!hit) return -1;
    if (hit.object.userData.pointFeature !== undefined) return hit.object.userData.pointFeature[hit.instanceId];
    const body = hit.object.userData.body;
    if (!body) return -1;
    const at = 3 * hit.faceIndex;
    for (const [face, first, count] of body.faces) if (at >= first && at < first + count) return faceFeature.get(key(body.name, face)) ?? -1;
    return -1;
  };

  // Point features (no face): markers in their setup's colour, pickable.
  const pointFeature = [];
  const pointAt = [];
  const pointColour = [];
  features.forEach((f, i) => {
    if (f.face !== undefined && f.face !== null) return;
    for (const p of f.points || []) {
      pointAt.push(p);
      pointFeature.push(i);
      pointColour.push(setupColour(f.setup));
    }
    drawnFeatures.add(i);
  });
  if (pointAt.length) {
    const dots = markers(pointAt, 0.008 * diag, pointColour);
    dots.userData = { pointFeature };
    scene.add(dots);
    ctx.pickables.push(dots);
  }
  counts.features = drawnFeatures.size;

  // Each setup's direction up the ram, an arrow in its colour above the part.
  const box = ctx.box;
  const centre = box.getCenter(new THREE.Vector3());
  setups.forEach((s, k) => {
    const d = new THREE.Vector3(...s.direction).normalize();
    const arrow = new THREE.ArrowHelper(d, centre.clone().addScaledVector(d, 0.5 * diag), 0.25 * diag, setupColour(k + 1), 0.06 * diag, 0.03 * diag);
    arrow.name = `setup ${k + 1}`;
    scene.add(arrow);
  });
  counts.setups = setups.length;

  // Probing points (on the surface where the report has probing moves) and their normals.
  const surface = [];
  const surfaceColour = [];
  const normals = [];
  const normalLength = 0.03 * diag;
  for (const p of pips) {
    const moves = p.probing || [];
    (p.points || []).forEach((pt, i) => {
      const m = moves[i];
      const at = m && m.surface ? m.surface : pt;
      surface.push(at);
      surfaceColour.push(setupColour(p.setup));
      if (m && m.normal) normals.push([at, at.map((x, k) => x + normalLength * m.normal[k])]);
    });
  }
  if (surface.length) scene.add(markers(surface, 0.005 * diag, surfaceColour));
  if (normals.length) scene.add(segments(normals, 0x333333));
  counts.points = surface.length;
  counts.normals = normals.length;

  // The sequence's moves, and each PIP's approach path where a verifier planned one.
  const timeline = [];
  let moves = 0;
  for (const s of (report.sequence && report.sequence.setups) || []) {
    for (const m of s.moves || []) {
      if (!m.waypoints || m.waypoints.length < 2) continue;
      const colour = m.verified === false ? 0xd62728 : MOVE_COLOURS[m.kind] ?? 0x7f7f7f;
      scene.add(polyline(m.waypoints, colour));
      timeline.push({ setup: s.setup, move: m });
      moves += 1;
    }
  }
  counts.moves = moves;
  let approaches = 0;
  let retracts = 0;
  for (const p of pips) {
    for (const point of (p.approach && p.approach.points) || []) {
      if (point.path && point.path.length >= 2) {
        scene.add(polyline(point.path, 0x2ca02c));
        approaches += 1;
      }
      if (point.retract && point.retract.length >= 2) {
        scene.add(polyline(point.retract, 0x9467bd));
        retracts += 1;
      }
    }
  }
  counts.approach_paths = approaches;
  counts.retract_paths = retracts;

  // The probe assembly of the chosen PIP at each of its points.
  const probeMaterial = new THREE.MeshPhongMaterial({ color: 0x444444, transparent: true, opacity: 0.55 });
  const ballMaterial = new THREE.MeshPhongMaterial({ color: 0xd62728 });
  const assembly = (k, centreAt) => {
    const group = new THREE.Group();
    const parts = (data.pips[k] && data.pips[k].assembly) || [];
    for (const part of parts) {
      const from = new THREE.Vector3(...part.from).add(centreAt);
      if (part.shape === 'sphere') {
        const ball = new THREE.Mesh(new THREE.SphereGeometry(Math.max(part.radius, 0.002 * diag), 16, 12), ballMaterial);
        ball.position.copy(from);
        group.add(ball);
      } else {
        const to = new THREE.Vector3(...part.to).add(centreAt);
        group.add(rod(from, to, part.radius, probeMaterial, part.part !== 'ram'));
      }
    }
    return { group, parts: parts.length };
  };
  const ballCentre = (p, i) => new THREE.Vector3(...((p.probing && p.probing[i] && p.probing[i].tip) || p.points[i]));
  let probe = null;
  const select = (number) => {
    if (probe) scene.remove(probe);
    probe = null;
    let parts = 0;
    const k = number - 1;
    if (k >= 0 && k < pips.length) {
      probe = new THREE.Group();
      (pips[k].points || []).forEach((_, i) => {
        const a = assembly(k, ballCentre(pips[k], i));
        probe.add(a.group);
        parts += a.parts;
      });
      probe.name = `probe of PIP ${number}`;
      scene.add(probe);
      say(`PIP ${number}: ${pips[k].feature}, setup ${pips[k].setup}, tip direction (${pips[k].tip_direction.map((x) => x.toFixed(3)).join(', ')})`);
    }
    document.body.dataset.pip = String(number);
    document.body.dataset.probeParts = String(parts);
    ctx.requestRender();
    return parts;
  };

  // The controls: a PIP to show the probe of, and the sequence played.
  const bar = document.getElementById('vantage-controls');
  if (bar && pips.length) {
    const label = document.createElement('label');
    label.textContent = 'Probe at the points of ';
    const choose = document.createElement('select');
    choose.id = 'vantage-pip';
    choose.add(new Option('no PIP', '0'));
    pips.forEach((p, k) => choose.add(new Option(`PIP ${k + 1}: ${p.feature} (setup ${p.setup})`, String(k + 1))));
    choose.addEventListener('change', () => select(Number(choose.value)));
    label.appendChild(choose);
    bar.appendChild(label);
  }
  if (bar && timeline.length) {
    const play = document.createElement('button');
    play.id = 'vantage-play';
    play.textContent = 'Play the sequence';
    bar.appendChild(play);
    let playing = null;
    const total = timeline.reduce((a, t) => a + Math.max(t.move.seconds || 0, 0.05), 0);
    const scale = Math.min(60, Math.max(5, total / 10)) / total;  // seconds of animation a second of the plan
    play.addEventListener('click', () => {
      if (playing) {
        playing.stop = true;
        return;
      }
      playing = { stop: false, started: performance.now(), marker: null, move: -1 };
      play.textContent = 'Stop';
      document.body.dataset.playing = 'true';
      const frame = (now) => {
        let t = (now - playing.started) / 1000 / scale;
        let i = 0;
        while (i < timeline.length && t > Math.max(timeline[i].move.seconds || 0, 0.05)) t -= Math.max(timeline[i++].move.seconds || 0, 0.05);
        if (playing.marker) scene.remove(playing.marker);
        if (playing.stop || i >= timeline.length) {
          playing = null;
          play.textContent = 'Play the sequence';
          document.body.dataset.playing = 'false';
          ctx.requestRender();
          return;
        }
        const { setup, move } = timeline[i];
        const w = move.waypoints.map((p) => new THREE.Vector3(...p));
        const lengths = w.slice(1).map((p, k) => p.distanceTo(w[k]));
        let along = (t / Math.max(move.seconds || 0, 0.05)) * lengths.reduce((a, b) => a + b, 0);
        let k = 0;
        while (k < lengths.length - 1 && along > lengths[k]) along -= lengths[k++];
        const at = w[k].clone().lerp(w[k + 1], lengths[k] > 0 ? Math.min(1, along / lengths[k]) : 1);
        const pip = move.pip ? move.pip - 1 : pips.findIndex((p) => p.setup === setup);
        playing.marker = pip >= 0 ? assembly(pip, at).group : new THREE.Group();
        scene.add(playing.marker);
        if (playing.move !== i) {
          playing.move = i;
          document.body.dataset.move = String(i + 1);
          say(`setup ${setup}, move ${i + 1} of ${timeline.length}: ${move.kind}${move.feature ? ` (${move.feature})` : ''}, ${(move.seconds || 0).toFixed(2)} s${move.verified === false ? ', NOT VERIFIED' : ''}`);
        }
        ctx.renderNow();
        requestAnimationFrame(frame);
      };
      requestAnimationFrame(frame);
    });
  }

  // A feature's cone on a sphere at the feature, the setup direction as a red arrow.
  let cone = null;
  const openCone = (f) => {
    if (cone) scene.remove(cone);
    cone = null;
    const feature = features[f];
    const bits = coneBitmap(feature);
    if (!bits) {
      say(`${feature.name}: the report has no cube map of its cone`);
      return true;
    }
    const pts = feature.points || [];
    const at = new THREE.Vector3();
    for (const p of pts) at.add(new THREE.Vector3(...p));
    if (pts.length) at.multiplyScalar(1 / pts.length);
    const radius = 0.12 * diag;
    const n = bits.n;
    const positions = [];
    const corner = (face, row, col) => faceDirection(face, (2 * col) / n - 1, (2 * row) / n - 1).map((x, k) => at.getComponent(k) + radius * x);
    let free = 0;
    for (let face = 0; face < 6; ++face)
      for (let row = 0; row < n; ++row)
        for (let col = 0; col < n; ++col) {
          if (!bits.test(face, row, col)) continue;
          free += 1;
          const a = corner(face, row, col);
          const b = corner(face, row, col + 1);
          const c = corner(face, row + 1, col + 1);
          const d = corner(face, row + 1, col);
          positions.push(...a, ...b, ...c, ...a, ...c, ...d);
        }
    cone = new THREE.Group();
    cone.name = `cone of ${feature.name}`;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    g.computeVertexNormals();
    cone.add(new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: 0x4caf50, side: THREE.DoubleSide, transparent: true, opacity: 0.8 })));
    const shell = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.995, 48, 24), new THREE.MeshBasicMaterial({ color: 0x555555, transparent: true, opacity: 0.18, depthWrite: false }));
    shell.position.copy(at);
    cone.add(shell);
    let setupFree = 'none';
    if (feature.setup) {
      const d = setups[feature.setup - 1].direction;
      const p = locate(d, n);
      setupFree = String(bits.test(p.face, p.row, p.col));
      cone.add(new THREE.ArrowHelper(new THREE.Vector3(...d).normalize(), at, 1.35 * radius, 0xd62728, 0.2 * radius, 0.1 * radius));
    }
    scene.add(cone);
    const sr = bits.solidAngle();
    document.body.dataset.cone = feature.name;
    document.body.dataset.coneSr = sr.toFixed(6);
    document.body.dataset.conePixels = String(free);
    document.body.dataset.coneSetupFree = setupFree;
    say(`${feature.name}: its cone (GAC), ${sr.toFixed(4)} sr of free directions (green; the report: ${Number(feature.solid_angle_sr).toFixed(4)} sr)` +
        (feature.setup ? `; setup ${feature.setup}'s direction up the ram in red` : '; not measured'));
    return true;
  };

  select(pips.length ? 1 : 0);

  return {
    pick(hit) {
      const f = featureOfHit(hit);
      return f >= 0 ? openCone(f) : false;
    },
    nameOf(hit) {
      const f = featureOfHit(hit);
      return f >= 0 ? features[f].name : null;
    },
    /** Points on a feature (its triangles' centres, its points), to find where it is seen. */
    samplePoints(name) {
      const f = features.findIndex((x) => x.name === name);
      if (f < 0) return [];
      const out = [];
      const feature = features[f];
      for (const m of ctx.meshes) {
        if (m.body.name !== feature.body) continue;
        const pos = m.geometry.getAttribute('position');
        const index = m.geometry.getIndex();
        for (const [face, first, count] of m.body.faces) {
          if (face !== feature.face) continue;
          const step = Math.max(3, 3 * Math.floor(count / 3 / 200));
          for (let i = first; i + 2 < first + count; i += step) {
            const c = new THREE.Vector3();
            for (let k = 0; k < 3; ++k) c.add(new THREE.Vector3().fromBufferAttribute(pos, index.getX(i + k)));
            out.push(c.multiplyScalar(1 / 3));
          }
        }
      }
      for (const p of feature.points || []) out.push(new THREE.Vector3(...p));
      return out;
    },
    select,
  };
}
