// A calibration plan in 3-D: the cell's bodies, the stations (the tracker's body where it has
// one, a tripod down to the floor where the stations stand on one), the targets (green; unseen
// ones magenta) and reference points (orange), each station's sight lines to the targets it
// measures (blue), the links between stations (red), and the bodies that block unseen targets
// tinted. A click on a target or station names it and what it sees.
import { markers, rod, segments } from './draw.js';

export function buildCalibration(ctx) {
  const { THREE, scene, report, colours, counts, diag, say } = ctx;
  const targets = report.targets || [];
  const stations = report.stations || [];
  const registration = (report.cover && report.cover.registration) || {};
  const references = registration.references || [];
  const unseen = new Set((report.unseen || []).map((u) => u.name));
  const blockers = new Set();
  for (const u of report.unseen || []) for (const b of u.blocked_by || []) blockers.add(b.body);

  const solid = new THREE.MeshLambertMaterial({ color: colours.part, flatShading: true, side: THREE.DoubleSide });
  const blocking = new THREE.MeshPhongMaterial({ color: 0xe377c2, flatShading: true, transparent: true, opacity: 0.7, side: THREE.DoubleSide });
  // Keep-out volumes block no line of sight: drawn as see-through space, never picked.
  const keepOut = new THREE.MeshLambertMaterial({ color: 0xf2c14e, transparent: true, opacity: 0.12, side: THREE.DoubleSide, depthWrite: false });
  let blockerBodies = 0;
  for (const m of ctx.meshes) {
    const blocks = blockers.has(m.body.name);
    const space = m.body.role === 'keep_out';
    blockerBodies += blocks;
    const mesh = new THREE.Mesh(m.geometry, space ? keepOut : blocks ? blocking : solid);
    mesh.name = m.body.name;
    scene.add(mesh);
    scene.add(new THREE.LineSegments(new THREE.EdgesGeometry(m.geometry, 25), new THREE.LineBasicMaterial({ color: space ? 0xc9a227 : 0x555555, transparent: true, opacity: 0.5 })));
    m.object = mesh;
    if (!space) ctx.pickables.push(mesh);
  }
  counts.blockers = blockerBodies;

  // Everything the plan names widens the view.
  for (const p of [...targets.map((t) => t.point), ...stations.map((s) => s.point), ...references.map((r) => r.point)])
    ctx.box.expandByPoint(new THREE.Vector3(...p));
  const size = 0.008 * diag;

  const targetDots = markers(targets.map((t) => t.point), size, targets.map((t) => (unseen.has(t.name) ? new THREE.Color(0xe000e0) : new THREE.Color(0x1e9640))));
  targetDots.userData = { names: targets.map((t) => t.name) };
  scene.add(targetDots);
  ctx.pickables.push(targetDots);
  counts.targets = targets.length;
  counts.unseen = unseen.size;
  if (references.length) scene.add(markers(references.map((r) => r.point), 0.8 * size, new THREE.Color(0xeb8c14)));
  counts.references = references.length;

  const stationDots = markers(stations.map((s) => s.point), 1.6 * size, new THREE.Color(0xd22828));
  stationDots.userData = { names: stations.map((_, k) => `station ${k + 1}`) };
  scene.add(stationDots);
  ctx.pickables.push(stationDots);
  counts.stations = stations.length;

  // The tracker's body, and a tripod where the stations stand on a floor.
  const bodyRadius = (report.instrument && report.instrument.body_radius) || 0;
  const floor = report.observation_space && report.observation_space.floor && report.observation_space.floor.z;
  const red = new THREE.MeshPhongMaterial({ color: 0xd22828, transparent: true, opacity: 0.5 });
  let tripods = 0;
  for (const s of stations) {
    const at = new THREE.Vector3(...s.point);
    if (bodyRadius > 0) scene.add(rod(at.clone().setZ(at.z - bodyRadius), at.clone().setZ(at.z + bodyRadius), bodyRadius, red, false));
    if (typeof floor === 'number' && at.z > floor) {
      const spread = Math.max(bodyRadius, 0.25 * (at.z - floor));
      const legs = [0, 1, 2].map((k) => {
        const a = (2 * Math.PI * k) / 3;
        return [[at.x, at.y, at.z], [at.x + spread * Math.cos(a), at.y + spread * Math.sin(a), floor]];
      });
      scene.add(segments(legs, 0x333333));
      tripods += 1;
    }
  }
  counts.tripods = tripods;

  // Sight lines: each station to the targets it measures.
  const byName = new Map(targets.map((t) => [t.name, t]));
  const sights = [];
  for (const s of stations) for (const name of s.targets || []) if (byName.has(name)) sights.push([s.point, byName.get(name).point]);
  if (sights.length) scene.add(segments(sights, 0x2878dc));
  counts.sight_lines = sights.length;

  // Links between stations, as rods.
  let links = 0;
  for (const l of registration.links || []) {
    const [a, b] = l.stations;
    if (!stations[a] || !stations[b]) continue;
    scene.add(rod(new THREE.Vector3(...stations[a].point), new THREE.Vector3(...stations[b].point), 0.5 * size, new THREE.MeshPhongMaterial({ color: 0xd22828 }), false));
    links += 1;
  }
  counts.links = links;

  const nameOf = (hit) => (hit && hit.object.userData.names ? hit.object.userData.names[hit.instanceId] : hit ? hit.object.name : null);
  return {
    pick(hit) {
      const name = nameOf(hit);
      if (!name) return false;
      const t = byName.get(name);
      let text = name;
      if (t) {
        text = `${name}: seen from ${t.seen_from} positions, ` + (t.station === null || t.station === undefined ? 'no station' : `measured from station ${t.station + 1}`);
        const u = (report.unseen || []).find((x) => x.name === name);
        if (u) text += `; unseen: ${u.reason}`;
      } else if (name.startsWith('station ')) {
        const s = stations[Number(name.slice(8)) - 1];
        text = `${name} at (${s.point.map((x) => x.toFixed(1)).join(', ')}): measures ${s.targets.length} targets, sees ${s.sees.length}`;
      }
      document.body.dataset.selected = name;
      say(text);
      return true;
    },
    nameOf,
    samplePoints(name) {
      const t = byName.get(name);
      if (t) return [new THREE.Vector3(...t.point)];
      if (name.startsWith('station ')) {
        const s = stations[Number(name.slice(8)) - 1];
        return s ? [new THREE.Vector3(...s.point)] : [];
      }
      return [];
    },
    select() {
      return 0;
    },
  };
}
