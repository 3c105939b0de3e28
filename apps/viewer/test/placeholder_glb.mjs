// A stand-in for `cellsat_plan export` while developing the viewer: writes a .glb that
// follows the export contract (nodes `cell <id>`, `arm link 1..4`, an animation `plan` in
// plan time) from a problem whose initial cells are inline ({id:, type:, at: [x, y, z]}
// lines, e.g. data/examples/plate4) and its plan. Carried cells slide in a straight line
// from where they are to their `at` during their step; the arm links stand still.
//
//   node placeholder_glb.mjs PROBLEM.yaml PLAN.json OUT.glb
import { readFileSync, writeFileSync } from 'node:fs';

const [problemPath, planPath, outPath] = process.argv.slice(2);
if (!outPath) {
  console.error('usage: node placeholder_glb.mjs PROBLEM.yaml PLAN.json OUT.glb');
  process.exit(2);
}
const yaml = readFileSync(problemPath, 'utf8');
const initial = yaml.split(/^expected:/m)[0];
const cells = [...initial.matchAll(/\{\s*id:\s*([^,\s}]+),\s*type:\s*([^,\s}]+),\s*at:\s*\[([^\]]+)\]/g)]
  .map((m) => ({ id: m[1], type: m[2], at: m[3].split(',').map(Number) }));
if (cells.length === 0) throw new Error(`${problemPath}: no inline initial cells`);
const plan = JSON.parse(readFileSync(planPath, 'utf8'));

// Unit cube, 24 vertices with normals, shrunk a little so neighbours show an edge.
const h = 0.48, positions = [], normals = [], indices = [];
for (const [axis, sign] of [[0, 1], [0, -1], [1, 1], [1, -1], [2, 1], [2, -1]]) {
  const u = (axis + 1) % 3, v = (axis + 2) % 3, base = positions.length / 3;
  for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
    const p = [0, 0, 0];
    p[axis] = sign * h; p[u] = a * h; p[v] = b * h;
    positions.push(...p);
    const n = [0, 0, 0]; n[axis] = sign; normals.push(...n);
  }
  indices.push(...(sign > 0 ? [0, 1, 2, 0, 2, 3] : [0, 2, 1, 0, 3, 2]).map((i) => i + base));
}

const chunks = [];
let byteLength = 0;
const bufferViews = [], accessors = [];
function addAccessor(typed, type, componentType, extra = {}) {
  const bytes = Buffer.from(typed.buffer, typed.byteOffset, typed.byteLength);
  const pad = (4 - (bytes.length % 4)) % 4;
  bufferViews.push({ buffer: 0, byteOffset: byteLength, byteLength: bytes.length });
  chunks.push(bytes, Buffer.alloc(pad));
  byteLength += bytes.length + pad;
  const size = { SCALAR: 1, VEC3: 3 }[type];
  accessors.push({ bufferView: bufferViews.length - 1, componentType, count: typed.length / size, type, ...extra });
  return accessors.length - 1;
}
const pos = addAccessor(new Float32Array(positions), 'VEC3', 5126, { min: [-h, -h, -h], max: [h, h, h] });
const nor = addAccessor(new Float32Array(normals), 'VEC3', 5126);
const ind = addAccessor(new Uint16Array(indices), 'SCALAR', 5123);

const palette = [[0.55, 0.62, 0.72], [0.45, 0.7, 0.55], [0.75, 0.62, 0.45], [0.6, 0.5, 0.75]];
const types = [...new Set(cells.map((c) => c.type))];
const materials = types.map((t, i) => ({ name: t, pbrMetallicRoughness: { baseColorFactor: [...palette[i % 4], 1], metallicFactor: 0.1, roughnessFactor: 0.7 } }));
const meshes = types.map((t, i) => ({ name: t, primitives: [{ attributes: { POSITION: pos, NORMAL: nor }, indices: ind, material: i }] }));
const nodes = cells.map((c) => ({ name: `cell ${c.id}`, mesh: types.indexOf(c.type), translation: c.at }));
for (let i = 1; i <= 4; i++) nodes.push({ name: `arm link ${i}`, translation: [0, 0, 1 + i * 0.5] });

// Keyframes per moved cell: still until its step, then a straight slide to `at`.
const where = new Map(cells.map((c) => [c.id, c.at]));
const keys = new Map(cells.map((c) => [c.id, [[0, c.at]]]));
let t = 0;
for (const step of plan.steps) {
  const d = step.joints.t[step.joints.t.length - 1];
  for (const m of step.moved || []) {
    const k = keys.get(m.cell);
    k.push([t, where.get(m.cell)], [t + d, m.at]);
    where.set(m.cell, m.at);
  }
  t += d;
}
const channels = [], samplers = [];
cells.forEach((c, i) => {
  const k = keys.get(c.id);
  k.push([t, where.get(c.id)]);
  const times = [], values = [];
  for (const [kt, kv] of k) {
    if (times.length && kt <= times[times.length - 1]) { values.splice(-3, 3, ...kv); continue; }
    times.push(kt); values.push(...kv);
  }
  const input = addAccessor(new Float32Array(times), 'SCALAR', 5126, { min: [times[0]], max: [times[times.length - 1]] });
  const output = addAccessor(new Float32Array(values), 'VEC3', 5126);
  samplers.push({ input, output, interpolation: 'LINEAR' });
  channels.push({ sampler: samplers.length - 1, target: { node: i, path: 'translation' } });
});

const gltf = {
  asset: { version: '2.0', generator: 'cellsat viewer placeholder_glb.mjs' },
  scene: 0, scenes: [{ name: 'cellsat', nodes: nodes.map((_, i) => i) }],
  nodes, meshes, materials, accessors, bufferViews, buffers: [{ byteLength }],
  animations: [{ name: 'plan', channels, samplers }],
};
let json = Buffer.from(JSON.stringify(gltf));
json = Buffer.concat([json, Buffer.alloc((4 - (json.length % 4)) % 4, 0x20)]);
const bin = Buffer.concat(chunks);
const header = Buffer.alloc(12), jh = Buffer.alloc(8), bh = Buffer.alloc(8);
header.writeUInt32LE(0x46546c67, 0); header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + 8 + json.length + 8 + bin.length, 8);
jh.writeUInt32LE(json.length, 0); jh.writeUInt32LE(0x4e4f534a, 4);
bh.writeUInt32LE(bin.length, 0); bh.writeUInt32LE(0x004e4942, 4);
writeFileSync(outPath, Buffer.concat([header, jh, json, bh, bin]));
console.log(`${outPath}: ${cells.length} cells, ${plan.steps.length} steps, ${t.toFixed(2)} s`);
