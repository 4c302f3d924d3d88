// brepmatch viewer: both parts side by side (or overlaid) with one shared camera, matched
// entities in the same colour, hover/click to see an entity's partner, filters, and review mode.
import * as THREE from "./vendor/three.bundle.min.js";

const KINDS = ["faces", "edges", "vertices"];
const SIDES = ["original", "updated"];
const UNMATCHED = { updated: hex("#e5322d"), original: hex("#f2a900") };
const HILITE = hex("#ffe600");
const PARTNER = hex("#ff4fd8");

function hex(h) { const c = new THREE.Color(h); return [c.r, c.g, c.b]; }

// the palette of brepmatch.viewing.colours.pair_colours (same formula)
function pairColour(k) {
  const hue = (100 + ((k * 137.508) % 190)) / 360;
  const light = 0.45 + (0.15 * ((k * 7) % 3)) / 2;
  const c = new THREE.Color().setHSL(hue, 0.65, light);
  return [c.r, c.g, c.b];
}

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

const state = {
  data: null, threshold: 0, sources: new Set(), layers: { faces: true, edges: true, vertices: false },
  overlay: false, diff: false, hover: null, selected: null, partner: null, eff: null,
  review: null, reviewKind: "faces", reviewIndex: -1, pickingPartner: false,
  hidden: { original: new Set(), updated: new Set() }, bodyRow: null,
};
const parts = {};
let renderer, camera, controls;
const raycaster = new THREE.Raycaster();

// ---------- effective matches (after the score and source filters) ----------
function effective() {
  const eff = {};
  for (const k of KINDS) {
    const o2u = new Map(), u2o = new Map();
    state.data.matches[k].forEach(([o, u, score, source, change, also, merged], row) => {
      if (score + 1e-12 < state.threshold || !state.sources.has(source)) return;
      const m = { o, u, score, source, row, change: change || null, also: also || [], merged: merged || [] };
      o2u.set(o, m); u2o.set(u, m);
      for (const a of m.also) u2o.set(a, m);  // the pieces of a split share the whole's match
      for (const x of m.merged) o2u.set(x, m);  // as do the originals merged into one
    });
    eff[k] = { o2u, u2o };
  }
  return eff;
}

function matchOf(side, kind, idx) {
  const e = state.eff[kind];
  return side === "original" ? e.o2u.get(idx) : e.u2o.get(idx);
}

function same(a, b) { return a && b && a.side === b.side && a.kind === b.kind && a.index === b.index; }

// the diff view's colours: what happened to each entity (brepmatch.viewing.colours.CLASS_COLOURS)
const DIFF = { unchanged: hex("#d5d8dc"), moved: hex("#1f77d0"), modified: hex("#8e44ad"),
               added: hex("#e5322d"), removed: hex("#f2a900") };

function diffClass(side, kind, idx) {
  const m = matchOf(side, kind, idx);
  if (!m) return side === "updated" ? "added" : "removed";
  return m.change || "modified";
}

const ASIDE = hex("#e3e5e8");

// the body row's body on one side (-1: none), when a body pair is selected
function pairBody(side) {
  if (state.bodyRow === null) return null;
  const row = state.data.body_pairs[state.bodyRow];
  const b = row[side === "original" ? 0 : 1];
  return b === null ? -1 : b;
}

function colourOf(side, kind, idx, dim) {
  const ent = { side, kind, index: idx };
  if (same(ent, state.selected) || same(ent, state.hover)) return HILITE;
  if (same(ent, state.partner)) return PARTNER;
  const mine = pairBody(side);
  if (mine !== null && parts[side].bodyOf[kind][idx] !== mine) return ASIDE;
  let c;
  if (state.diff) c = DIFF[diffClass(side, kind, idx)];
  else {
    const m = matchOf(side, kind, idx);
    c = m ? pairColour(m.row) : UNMATCHED[side];
  }
  return dim ? c.map((x) => x * dim) : c;
}

// ---------- building the scene ----------
function buildPart(side, pj) {
  const mesh = pj.mesh;
  const pos = decode(mesh.positions, Float32Array);
  const tri = decode(mesh.triangles, Int32Array);
  const triFace = decode(mesh.triangle_face, Int32Array);
  const nodeFace = new Int32Array(pos.length / 3).fill(-1);
  for (let t = 0; t < triFace.length; t++) for (let c = 0; c < 3; c++) nodeFace[tri[3 * t + c]] = triFace[t];
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
  g.setAttribute("color", new THREE.BufferAttribute(new Float32Array(pos.length), 3));
  g.setIndex(new THREE.BufferAttribute(new Uint32Array(tri), 1));
  g.computeVertexNormals();
  const faceMat = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1, transparent: false });
  const faces = new THREE.Mesh(g, faceMat);
  faces.userData = { side, kind: "faces", triFace };

  const ep = decode(mesh.edge_points, Float32Array);
  const off = decode(mesh.edge_offsets, Int32Array);
  const seg = [], segEdge = [];
  for (let e = 0; e + 1 < off.length; e++) {
    for (let p = off[e]; p + 1 < off[e + 1]; p++) {
      seg.push(ep[3 * p], ep[3 * p + 1], ep[3 * p + 2], ep[3 * p + 3], ep[3 * p + 4], ep[3 * p + 5]);
      segEdge.push(e, e);
    }
  }
  const eg = new THREE.BufferGeometry();
  eg.setAttribute("position", new THREE.BufferAttribute(new Float32Array(seg), 3));
  eg.setAttribute("color", new THREE.BufferAttribute(new Float32Array(seg.length), 3));
  const edges = new THREE.LineSegments(eg, new THREE.LineBasicMaterial({ vertexColors: true }));
  edges.userData = { side, kind: "edges", segEdge: Int32Array.from(segEdge) };

  const vp = decode(mesh.vertices, Float32Array);
  const vg = new THREE.BufferGeometry();
  vg.setAttribute("position", new THREE.BufferAttribute(vp, 3));
  vg.setAttribute("color", new THREE.BufferAttribute(new Float32Array(vp.length), 3));
  const verts = new THREE.Points(vg, new THREE.PointsMaterial({ vertexColors: true, size: 7, sizeAttenuation: false }));
  verts.userData = { side, kind: "vertices" };

  const scene = new THREE.Scene();
  scene.background = null;
  scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, -2, 3);
  scene.add(sun);
  const group = new THREE.Group();
  group.add(faces, edges, verts);
  scene.add(group);
  const bodyOf = {};
  for (const k of KINDS) {
    bodyOf[k] = new Int32Array(pj.counts[k]).fill(-1);
    (pj.bodies || []).forEach((b, n) => { for (const i of b[k]) bodyOf[k][i] = n; });
  }
  const visTri = Int32Array.from(triFace.keys()), visVert = Int32Array.from({ length: vp.length / 3 }, (_, i) => i);
  return { side, pj, scene, group, faces, edges, verts, nodeFace, pos, tri, triFace, ep, off, vp,
           seg: Float32Array.from(seg), segEdgeAll: Int32Array.from(segEdge), bodyOf, visTri, visVert };
}

// ---------- showing and hiding bodies ----------
function applyVisibility(side) {
  const p = parts[side], hidden = state.hidden[side];
  const shown = (kind, i) => !hidden.has(p.bodyOf[kind][i]);
  const keepTri = [];
  for (let t = 0; t < p.triFace.length; t++) if (shown("faces", p.triFace[t])) keepTri.push(t);
  p.visTri = Int32Array.from(keepTri);
  const index = new Uint32Array(3 * keepTri.length);
  keepTri.forEach((t, n) => { index[3 * n] = p.tri[3 * t]; index[3 * n + 1] = p.tri[3 * t + 1]; index[3 * n + 2] = p.tri[3 * t + 2]; });
  p.faces.geometry.setIndex(new THREE.BufferAttribute(index, 1));
  const seg = [], segEdge = [];
  for (let s = 0; s < p.segEdgeAll.length; s += 2) {
    if (!shown("edges", p.segEdgeAll[s])) continue;
    for (let c = 0; c < 6; c++) seg.push(p.seg[3 * s + c]);
    segEdge.push(p.segEdgeAll[s], p.segEdgeAll[s]);
  }
  p.edges.geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(seg), 3));
  p.edges.geometry.setAttribute("color", new THREE.BufferAttribute(new Float32Array(seg.length), 3));
  p.edges.userData.segEdge = Int32Array.from(segEdge);
  const keepVert = [];
  for (let v = 0; v < p.vp.length / 3; v++) if (shown("vertices", v)) keepVert.push(v);
  p.visVert = Int32Array.from(keepVert);
  const vpos = new Float32Array(3 * keepVert.length);
  keepVert.forEach((v, n) => { for (let c = 0; c < 3; c++) vpos[3 * n + c] = p.vp[3 * v + c]; });
  p.verts.geometry.setAttribute("position", new THREE.BufferAttribute(vpos, 3));
  p.verts.geometry.setAttribute("color", new THREE.BufferAttribute(new Float32Array(vpos.length), 3));
  for (const g of [p.faces.geometry, p.edges.geometry, p.verts.geometry]) { g.computeBoundingSphere(); g.computeBoundingBox(); }
}

function bodyLabel(side, b) {
  return b === null ? "—" : state.data[side].bodies[b].label;
}

function bodyCounts(row) {
  // matched entities of the pair, per kind: "faces 12/14"
  const [o, u] = row;
  return KINDS.map((k) => {
    const inside = o === null ? 0 : state.data.original.bodies[o][k].filter((i) => {
      const m = matchOf("original", k, i);
      return m && u !== null && parts.updated.bodyOf[k][m.u] === u;
    }).length;
    const total = o === null ? 0 : state.data.original.bodies[o][k].length;
    return `${k} ${inside}/${total}`;
  }).join(", ");
}

function bodyList() {
  const rows = state.data.body_pairs || [];
  const many = state.data.original.bodies.length > 1 || state.data.updated.bodies.length > 1;
  document.getElementById("bodies").hidden = !many;
  if (!many) return;
  document.getElementById("body-count").textContent = `${rows.length}`;
  const tbody = document.querySelector("#body-list tbody");
  tbody.replaceChildren(...rows.map((row, n) => {
    const tr = document.createElement("tr");
    tr.dataset.row = n;
    tr.className = `change-${row[2]}` + (state.bodyRow === n ? " selected" : "");
    const eye = (side, b) => {
      const td = document.createElement("td");
      if (b === null) return td;
      const box = document.createElement("input");
      box.type = "checkbox"; box.checked = !state.hidden[side].has(b); box.className = `show-${side}`;
      box.title = `show ${bodyLabel(side, b)}`;
      box.onchange = () => { if (box.checked) state.hidden[side].delete(b); else state.hidden[side].add(b); applyVisibility(side); recolour(); };
      td.append(box);
      return td;
    };
    const cell = (text) => { const td = document.createElement("td"); td.textContent = text; return td; };
    const change = row[2] === "ambiguous" && row[3].length ? `ambiguous (${row[3].length} candidates)` : row[2];
    tr.append(eye("original", row[0]), cell(bodyLabel("original", row[0])), cell(change), cell(bodyLabel("updated", row[1])), eye("updated", row[1]));
    for (const td of [...tr.children].slice(1, 4)) td.onclick = () => selectBody(n);
    return tr;
  }));
}

function selectBody(n) {
  state.bodyRow = n;
  const row = n === null ? null : state.data.body_pairs[n];
  if (row) {
    document.getElementById("info").innerHTML = `<b>body ${bodyLabel("original", row[0])}</b> → <b>${bodyLabel("updated", row[1])}</b>: ` +
      `${row[2]}<br>matched within the pair: ${bodyCounts(row)}`;
  }
  bodyList();
  recolour();
}

// a link such as #updated:faces:12 (the change report's "3-D" links) selects that entity and zooms to it
function applyHash() {
  const m = /^#(original|updated):(faces|edges|vertices):(\d+)$/.exec(window.location.hash);
  if (!m) return;
  const ent = { side: m[1], kind: m[2], index: Number(m[3]) };
  if (ent.index >= state.data[ent.side].counts[ent.kind]) return;
  select(ent);
  zoomTo(ent);
}

// ---------- zooming to an entity ----------
function entityBox(ent) {
  const p = parts[ent.side];
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const add = (arr, i) => { for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], arr[3 * i + c]); hi[c] = Math.max(hi[c], arr[3 * i + c]); } };
  if (ent.kind === "faces") {
    for (let t = 0; t < p.triFace.length; t++) if (p.triFace[t] === ent.index) for (let c = 0; c < 3; c++) add(p.pos, p.tri[3 * t + c]);
  } else if (ent.kind === "edges") {
    for (let q = p.off[ent.index]; q < p.off[ent.index + 1]; q++) add(p.ep, q);
  } else add(p.vp, ent.index);
  return lo[0] === Infinity ? null : { lo, hi };
}

function zoomTo(ent) {
  const box = ent && entityBox(ent);
  if (!box) return;
  const centre = new THREE.Vector3(...[0, 1, 2].map((c) => (box.lo[c] + box.hi[c]) / 2));
  const size = Math.max(Math.hypot(box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]), state.diag / 25);
  const dir = camera.position.clone().sub(controls.target).normalize();
  controls.target.copy(centre);
  camera.position.copy(centre).add(dir.multiplyScalar(size * 2.2));
  controls.update();
  draw();
}

// ---------- unmatched entities ----------
function unmatchedList() {
  const ol = document.getElementById("unmatched-list");
  const items = [];
  for (const side of ["updated", "original"]) {
    for (const k of KINDS) {
      if (!state.layers[k]) continue;
      for (let i = 0; i < state.data[side].counts[k]; i++) {
        if (!matchOf(side, k, i)) items.push({ side, kind: k, index: i });
      }
    }
  }
  document.getElementById("unmatched-count").textContent = `${items.length}`;
  ol.replaceChildren(...items.slice(0, 300).map((ent) => {
    const li = document.createElement("li");
    li.textContent = `${ent.side === "updated" ? "added" : "removed"}: ${ent.side} ${ent.kind.slice(0, -1)} ${ent.index}`;
    li.className = ent.side === "updated" ? "added" : "removed";
    if (same(ent, state.selected)) li.className += " selected";
    li.onclick = () => { select(ent); zoomTo(ent); };
    return li;
  }));
}

function recolour() {
  state.eff = effective();
  for (const side of SIDES) {
    const p = parts[side];
    const fc = p.faces.geometry.attributes.color;
    const cache = new Map();
    for (let n = 0; n < p.nodeFace.length; n++) {
      const f = p.nodeFace[n];
      if (f < 0) continue;
      let c = cache.get(f);
      if (!c) { c = colourOf(side, "faces", f); cache.set(f, c); }
      fc.setXYZ(n, c[0], c[1], c[2]);
    }
    fc.needsUpdate = true;
    const ec = p.edges.geometry.attributes.color;
    const se = p.edges.userData.segEdge;
    for (let i = 0; i < se.length; i++) {
      const c = colourOf(side, "edges", se[i], state.layers.faces ? 0.55 : 1);
      ec.setXYZ(i, c[0], c[1], c[2]);
    }
    ec.needsUpdate = true;
    const vc = p.verts.geometry.attributes.color;
    for (let v = 0; v < vc.count; v++) {
      const c = colourOf(side, "vertices", p.visVert[v], 0.8);
      vc.setXYZ(v, c[0], c[1], c[2]);
    }
    vc.needsUpdate = true;
    p.faces.visible = state.layers.faces;
    p.edges.visible = state.layers.edges;
    p.verts.visible = state.layers.vertices;
    const overlaid = state.overlay && side === "original";
    p.faces.material.transparent = overlaid;
    p.faces.material.opacity = overlaid ? 0.35 : 1;
    p.faces.material.depthWrite = !overlaid;
    p.faces.material.needsUpdate = true;
  }
  legend();
  matchList();
  unmatchedList();
  draw();
}

function legend() {
  const out = {};
  for (const k of KINDS) {
    const e = state.eff[k];
    out[k] = { matched: new Set(e.u2o.values()).size, unmatched_updated: state.data.updated.counts[k] - e.u2o.size,
               unmatched_original: state.data.original.counts[k] - e.o2u.size };
    for (const cls of Object.keys(out[k])) {
      document.querySelector(`#legend td[data-kind="${k}"][data-class="${cls}"]`).textContent = out[k][cls];
    }
  }
  return out;
}

// ---------- drawing ----------
function viewports() {
  const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
  if (state.overlay) return { both: [0, 0, w, h] };
  const half = Math.floor(w / 2);
  return { original: [0, 0, half, h], updated: [half, 0, w - half, h] };
}

function draw() {
  if (!renderer) return;
  const canvas = renderer.domElement;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.floor(w * devicePixelRatio) || canvas.height !== Math.floor(h * devicePixelRatio)) {
    renderer.setSize(w, h, false);
  }
  renderer.setScissorTest(true);
  renderer.autoClear = false;
  renderer.setClearColor(0xf4f5f7, 1);
  const vps = viewports();
  if (vps.both) {
    const [x, y, vw, vh] = vps.both;
    camera.aspect = vw / Math.max(vh, 1); camera.updateProjectionMatrix();
    renderer.setViewport(x, y, vw, vh); renderer.setScissor(x, y, vw, vh); renderer.clear();
    renderer.render(parts.updated.scene, camera);
    renderer.render(parts.original.scene, camera);
  } else {
    for (const side of SIDES) {
      const [x, y, vw, vh] = vps[side];
      camera.aspect = vw / Math.max(vh, 1); camera.updateProjectionMatrix();
      renderer.setViewport(x, y, vw, vh); renderer.setScissor(x, y, vw, vh); renderer.clear();
      renderer.render(parts[side].scene, camera);
    }
  }
}

function fitCamera() {
  const bo = state.data.original.bbox, bu = state.data.updated.bbox;
  const lo = [0, 1, 2].map((i) => Math.min(bo[i], bu[i]));
  const hi = [0, 1, 2].map((i) => Math.max(bo[i + 3], bu[i + 3]));
  const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
  const diag = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;
  camera.near = diag / 1000; camera.far = diag * 100;
  camera.up.set(0, 0, 1);
  camera.position.copy(centre).add(new THREE.Vector3(1, -1.2, 0.9).normalize().multiplyScalar(diag * 2.7));
  controls.target.copy(centre);
  controls.update();
  state.diag = diag;
}

// ---------- picking ----------
function pick(ev) {
  const rect = renderer.domElement.getBoundingClientRect();
  const px = ev.clientX - rect.left, py = ev.clientY - rect.top;
  const vps = viewports();
  const hb = rect.height;
  let candidates;
  if (vps.both) candidates = [["original", vps.both], ["updated", vps.both]];
  else candidates = [px < vps.original[2] ? ["original", vps.original] : ["updated", vps.updated]];
  let best = null;
  for (const [side, [x, , vw, vh]] of candidates) {
    const ndc = new THREE.Vector2(((px - x) / vw) * 2 - 1, -((py - (hb - vh)) / vh) * 2 + 1);
    camera.aspect = vw / Math.max(vh, 1); camera.updateProjectionMatrix();
    raycaster.setFromCamera(ndc, camera);
    const dist = camera.position.distanceTo(controls.target);
    const perPixel = (2 * dist * Math.tan((camera.fov * Math.PI) / 360)) / vh;
    raycaster.params.Line.threshold = 4 * perPixel;
    raycaster.params.Points.threshold = 6 * perPixel;
    const p = parts[side];
    const faceHit = state.layers.faces ? raycaster.intersectObject(p.faces)[0] : null;
    const limit = faceHit ? faceHit.distance + 8 * perPixel : Infinity;
    let hit = null;
    if (state.layers.vertices) {
      const h = raycaster.intersectObject(p.verts).filter((x) => x.distance <= limit)[0];
      if (h) hit = { side, kind: "vertices", index: p.visVert[h.index], distance: h.distance };
    }
    if (!hit && state.layers.edges) {
      const h = raycaster.intersectObject(p.edges).filter((x) => x.distance <= limit)[0];
      if (h) hit = { side, kind: "edges", index: p.edges.userData.segEdge[h.index], distance: h.distance };
    }
    if (!hit && faceHit) hit = { side, kind: "faces", index: p.triFace[p.visTri[faceHit.faceIndex]], distance: faceHit.distance };
    if (hit && (!best || hit.distance < best.distance)) best = hit;
  }
  return best ? { side: best.side, kind: best.kind, index: best.index } : null;
}

function partnerOf(ent) {
  if (!ent) return null;
  const m = matchOf(ent.side, ent.kind, ent.index);
  if (!m) return null;
  return ent.side === "original" ? { side: "updated", kind: ent.kind, index: m.u } : { side: "original", kind: ent.kind, index: m.o };
}

function describe(ent) {
  if (!ent) return "<em>hover or click an entity</em>";
  const pj = state.data[ent.side];
  const type = ent.kind === "faces" ? pj.surface[ent.index] : ent.kind === "edges" ? pj.curve[ent.index] : "point";
  const m = matchOf(ent.side, ent.kind, ent.index);
  let html = `<b>${ent.side} ${ent.kind.slice(0, -1)} ${ent.index}</b> (${type})<br>`;
  if (m) {
    const other = ent.side === "original" ? `updated ${m.u}` : `original ${m.o}`;
    html += `matched to <b>${other}</b>, score ${m.score.toFixed(3)}, source ${m.source}`;
  } else {
    html += ent.side === "updated" ? "unmatched (new in the updated part?)" : "unmatched (gone from the updated part?)";
  }
  if (state.review && ent.side === "updated") {
    const j = state.review.judgements[ent.kind][String(ent.index)];
    html += `<br>review: ${j ? j.verdict + (j.original !== null ? " → original " + j.original : "") : "not judged"}`;
  }
  return html;
}

function select(ent) {
  if (state.pickingPartner && ent && ent.side === "original" && state.selected && ent.kind === state.selected.kind) {
    const cur = state.selected;
    state.pickingPartner = false;
    const verdict = matchOf("updated", cur.kind, cur.index) ? "wrong" : "missed";
    judge(verdict, ent.index);
    return;
  }
  state.selected = ent;
  state.partner = partnerOf(ent);
  if (ent && ent.side === "updated") { state.reviewKind = ent.kind; state.reviewIndex = ent.index; }
  document.getElementById("info").innerHTML = describe(ent);
  showReviewCurrent();
  recolour();
}

// ---------- match list ----------
function matchList() {
  const q = document.getElementById("search").value.trim().toLowerCase();
  const ol = document.getElementById("match-list");
  const items = [];
  for (const k of KINDS) {
    for (const m of new Set(state.eff[k].u2o.values())) {
      if (state.bodyRow !== null && parts.updated.bodyOf[k][m.u] !== pairBody("updated")) continue;
      const text = `${k.slice(0, -1)} ${m.o} ↔ ${m.u}  ${m.score.toFixed(2)} ${m.source}`;
      if (q && !text.toLowerCase().includes(q)) continue;
      items.push([k, m, text]);
    }
  }
  ol.replaceChildren(...items.slice(0, 500).map(([k, m, text]) => {
    const li = document.createElement("li");
    li.textContent = text;
    li.dataset.kind = k; li.dataset.updated = m.u;
    if (state.selected && state.selected.kind === k && ((state.selected.side === "updated" && state.selected.index === m.u) ||
        (state.selected.side === "original" && state.selected.index === m.o))) li.className = "selected";
    li.onclick = () => select({ side: "updated", kind: k, index: m.u });
    return li;
  }));
  if (items.length > 500) {
    const li = document.createElement("li");
    li.textContent = `… ${items.length - 500} more (refine the search)`;
    ol.append(li);
  }
}

// ---------- review ----------
async function loadReview() {
  const r = await (await fetch("/api/review")).json();
  if (!r.review) return;
  state.review = r.review;
  document.getElementById("review").hidden = false;
  showSummary(r.summary);
}

function showSummary(summary) {
  const t = document.getElementById("review-summary");
  const cols = ["judged", "correct", "wrong", "extraneous", "missed"];
  t.innerHTML = `<tr><th></th>${cols.map((c) => `<th>${c}</th>`).join("")}</tr>` +
    KINDS.map((k) => `<tr data-kind="${k}"><td>${k}</td>${cols.map((c) => `<td data-col="${c}">${summary[k][c]}</td>`).join("")}</tr>`).join("");
}

function showReviewCurrent() {
  if (!state.review) return;
  const el = document.getElementById("review-current");
  document.getElementById("review-kind").value = state.reviewKind;
  el.innerHTML = state.reviewIndex < 0 ? "step with n / p, or click an updated entity"
    : `judging updated ${state.reviewKind.slice(0, -1)} ${state.reviewIndex} of ${state.data.updated.counts[state.reviewKind]}`;
}

async function judge(verdict, original = null) {
  if (!state.review || state.reviewIndex < 0) return;
  const body = { kind: state.reviewKind, updated: state.reviewIndex, verdict: verdict || null, original };
  const status = document.getElementById("review-status");
  const res = await fetch("/api/review", { method: "POST", body: JSON.stringify(body),
    headers: { "Content-Type": "application/json", "X-Brepmatch-Token": state.data.token } });
  const r = await res.json();
  if (!res.ok) { status.textContent = `not saved: ${r.error}`; return; }
  const js = state.review.judgements[state.reviewKind];
  if (verdict) js[String(state.reviewIndex)] = { verdict, original }; else delete js[String(state.reviewIndex)];
  status.textContent = verdict ? `saved: ${state.reviewKind.slice(0, -1)} ${state.reviewIndex} ${verdict}` +
    (original !== null ? ` → original ${original}` : "") : `cleared ${state.reviewKind.slice(0, -1)} ${state.reviewIndex}`;
  showSummary(r.summary);
  document.getElementById("info").innerHTML = describe(state.selected);
}

function step(d) {
  const n = state.data.updated.counts[state.reviewKind];
  if (!n) return;
  state.reviewIndex = ((state.reviewIndex < 0 ? (d > 0 ? -1 : 0) : state.reviewIndex) + d + n) % n;
  select({ side: "updated", kind: state.reviewKind, index: state.reviewIndex });
}

function startShouldMatch() {
  if (!state.review || state.reviewIndex < 0) return;
  state.pickingPartner = true;
  document.getElementById("review-status").textContent = "click the original entity it should match (Esc cancels)";
}

// ---------- set-up ----------
function bindUi() {
  document.getElementById("overlay").onchange = (e) => { state.overlay = e.target.checked; document.body.classList.toggle("overlay", state.overlay); recolour(); };
  document.getElementById("diff").onchange = (e) => { state.diff = e.target.checked; document.body.classList.toggle("diff", state.diff); recolour(); };
  document.getElementById("zoom").onclick = () => zoomTo(state.selected);
  document.getElementById("fit").onclick = () => { fitCamera(); draw(); };
  for (const box of document.querySelectorAll(".layer")) box.onchange = () => { state.layers[box.value] = box.checked; recolour(); };
  const slider = document.getElementById("threshold");
  slider.oninput = () => { state.threshold = Number(slider.value); document.getElementById("threshold-value").textContent = state.threshold.toFixed(2); recolour(); };
  const sources = new Set();
  for (const k of KINDS) for (const m of state.data.matches[k]) sources.add(m[3]);
  const box = document.getElementById("sources");
  for (const s of [...sources].sort()) {
    state.sources.add(s);
    const label = document.createElement("label");
    label.innerHTML = `<input type="checkbox" class="source" value="${s}" checked> ${s} `;
    label.firstChild.onchange = (e) => { if (e.target.checked) state.sources.add(s); else state.sources.delete(s); recolour(); };
    box.append(label);
  }
  document.getElementById("search").oninput = matchList;
  document.getElementById("all-bodies").onclick = () => {
    for (const side of SIDES) { state.hidden[side].clear(); applyVisibility(side); }
    selectBody(null);
    document.getElementById("info").innerHTML = describe(state.selected);
  };
  for (const b of document.querySelectorAll("#review button[data-verdict]")) b.onclick = () => judge(b.dataset.verdict);
  document.getElementById("should-match").onclick = startShouldMatch;
  document.getElementById("next").onclick = () => step(1);
  document.getElementById("prev").onclick = () => step(-1);
  document.getElementById("review-kind").onchange = (e) => { state.reviewKind = e.target.value; state.reviewIndex = -1; showReviewCurrent(); };
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type === "search") return;
    const keys = { c: () => judge("correct"), w: () => judge("wrong"), x: () => judge("extraneous"), u: () => judge(""),
                   m: startShouldMatch, n: () => step(1), p: () => step(-1),
                   Escape: () => { state.pickingPartner = false; document.getElementById("review-status").textContent = ""; } };
    if (keys[e.key] && (state.review || e.key === "Escape")) { keys[e.key](); e.preventDefault(); return; }
    if (e.key === "z") { zoomTo(state.selected); e.preventDefault(); }
    if (e.key === "f") { fitCamera(); draw(); e.preventDefault(); }
  });
  const canvas = renderer.domElement;
  let down = null;
  canvas.addEventListener("pointerdown", (e) => { down = [e.clientX, e.clientY]; });
  canvas.addEventListener("pointerup", (e) => {
    if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) select(pick(e));
    down = null;
  });
  canvas.addEventListener("pointermove", (e) => {
    if (e.buttons) return;
    const h = pick(e);
    if (!same(h, state.hover) && (h || state.hover)) {
      state.hover = h;
      document.getElementById("info").innerHTML = describe(h || state.selected);
      recolour();
    }
  });
  window.addEventListener("resize", draw);
}

async function main() {
  const data = await (await fetch("/api/scene")).json();
  state.data = data;
  document.getElementById("method").textContent = data.method ? `— ${data.method}` : "";
  const canvas = document.getElementById("canvas");
  renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  camera = new THREE.PerspectiveCamera(35, 1, 0.1, 1000);
  controls = new THREE.OrbitControls(camera, canvas);
  controls.addEventListener("change", draw);
  for (const side of SIDES) parts[side] = buildPart(side, data[side]);
  fitCamera();
  bindUi();
  await loadReview();
  document.getElementById("loading").remove();
  bodyList();
  recolour();
  applyHash();
  window.addEventListener("hashchange", applyHash);
}

window.brepmatch = { state, select, selectBody, zoomTo, legend: () => legend(), pick, target: () => controls.target.toArray(),
  shown: (side) => ({ triangles: parts[side].visTri.length, segments: parts[side].edges.userData.segEdge.length / 2,
                      vertices: parts[side].visVert.length }),
  colourOf: (side, kind, i) => colourOf(side, kind, i), ready: main() };
