// Checks bodyskin's glTF files (.glb or .gltf + .bin):
//  1. the Khronos glTF validator reports no errors;
//  2. every primitive is read (Draco ones decoded with draco3d, since the validator does
//     not decode KHR_draco_mesh_compression), the primitives welded into one mesh
//     (vertices closer than one quantization step merged: each Draco primitive is
//     dequantized on its own grid description), and the mesh has no boundary edge (and,
//     for the plain files, welded exactly, no non-manifold edge either);
//  3. its area and volume are within 0.1 % of asset.extras (the report's figures).
// Usage: node check_gltf.mjs FILE...   (exit 0 when every file passes)
import { readFile } from 'node:fs/promises';
import path from 'node:path';

const kTolerance = 1e-3;  // relative, area and volume

async function load(name) {
  try {
    return (await import(name)).default;
  } catch (e) {
    console.error(
        `check_gltf: cannot load the npm package '${name}' (${e.code || e.message}); ` +
        `run 'npm ci' in ${path.dirname(new URL(import.meta.url).pathname)} ` +
        `(tools/run-tests.sh does)`);
    process.exit(1);
  }
}
const validator = await load('gltf-validator');
const draco3d = await load('draco3d');
const draco = await draco3d.createDecoderModule({});

function parseFile(bytes, file) {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.length >= 12 && dv.getUint32(0, true) === 0x46546c67) {  // 'glTF'
    const jsonLength = dv.getUint32(12, true);
    const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
    const at = 20 + jsonLength;
    const bin = at + 8 <= bytes.length ?
        bytes.subarray(at + 8, at + 8 + dv.getUint32(at, true)) : null;
    return { json, bin: async () => bin };
  }
  const json = JSON.parse(new TextDecoder().decode(bytes));
  return {
    json,
    bin: async () => new Uint8Array(
        await readFile(path.join(path.dirname(file), decodeURIComponent(json.buffers[0].uri)))),
  };
}

function viewBytes(json, bin, viewIndex) {
  const v = json.bufferViews[viewIndex];
  return bin.subarray(v.byteOffset || 0, (v.byteOffset || 0) + v.byteLength);
}

function accessorArray(json, bin, index) {
  const a = json.accessors[index];
  const bytes = viewBytes(json, bin, a.bufferView);
  const n = a.count * (a.type === 'VEC3' ? 3 : 1);
  const Type = { 5126: Float32Array, 5125: Uint32Array, 5123: Uint16Array }[a.componentType];
  // Copy: the view may not be aligned for a typed array over the file's buffer.
  return new Type(bytes.slice((a.byteOffset || 0), (a.byteOffset || 0) + n * Type.BYTES_PER_ELEMENT).buffer);
}

function decodeDraco(bytes, ext) {
  const decoder = new draco.Decoder();
  const buffer = new draco.DecoderBuffer();
  buffer.Init(new Int8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength), bytes.byteLength);
  const mesh = new draco.Mesh();
  const status = decoder.DecodeBufferToMesh(buffer, mesh);
  if (!status.ok()) throw new Error(`Draco: ${status.error_msg()}`);
  const faces = mesh.num_faces(), points = mesh.num_points();
  const out = {};
  const ib = faces * 3 * 4, ip = draco._malloc(ib);
  decoder.GetTrianglesUInt32Array(mesh, ib, ip);
  out.indices = new Uint32Array(draco.HEAPU32.buffer, ip, faces * 3).slice();
  draco._free(ip);
  const attr = decoder.GetAttributeByUniqueId(mesh, ext.attributes.POSITION);
  const pb = points * 3 * 4, pp = draco._malloc(pb);
  decoder.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, pb, pp);
  out.positions = new Float32Array(draco.HEAPF32.buffer, pp, points * 3).slice();
  draco._free(pp);
  const q = new draco.AttributeQuantizationTransform();
  out.step = q.InitFromAttribute(attr) ? q.range() / ((1 << q.quantization_bits()) - 1) : 0;
  if (!decoder.GetAttributeByUniqueId(mesh, ext.attributes.NORMAL)) throw new Error('Draco: no NORMAL');
  for (const o of [q, mesh, buffer, decoder]) draco.destroy(o);
  return out;
}

// Welds the primitives' vertices closer than `step` (0: exactly equal) into one mesh.
function weld(prims, step) {
  const cell = step > 0 ? step : 1e-12;
  const K = 1 << 20;
  const key = (ix, iy, iz) => (ix + K / 2) + K * ((iy + K / 2) + K * (iz + K / 2));
  const grid = new Map();
  const vx = [];
  const triangles = [];
  for (const p of prims) {
    const local = new Int32Array(p.positions.length / 3);
    for (let i = 0; i < local.length; ++i) {
      const x = p.positions[3 * i], y = p.positions[3 * i + 1], z = p.positions[3 * i + 2];
      const ix = Math.floor(x / cell), iy = Math.floor(y / cell), iz = Math.floor(z / cell);
      let found = -1;
      for (let dx = -1; dx <= 1 && found < 0; ++dx) {
        for (let dy = -1; dy <= 1 && found < 0; ++dy) {
          for (let dz = -1; dz <= 1 && found < 0; ++dz) {
            for (const v of grid.get(key(ix + dx, iy + dy, iz + dz)) || []) {
              const d = Math.hypot(vx[3 * v] - x, vx[3 * v + 1] - y, vx[3 * v + 2] - z);
              if (step > 0 ? d < step : d === 0) { found = v; break; }
            }
          }
        }
      }
      if (found < 0) {
        found = vx.length / 3;
        vx.push(x, y, z);
        const k = key(ix, iy, iz);
        if (!grid.has(k)) grid.set(k, []);
        grid.get(k).push(found);
      }
      local[i] = found;
    }
    for (let t = 0; t < p.indices.length; t += 3) {
      const a = local[p.indices[t]], b = local[p.indices[t + 1]], c = local[p.indices[t + 2]];
      if (a !== b && b !== c && c !== a) triangles.push(a, b, c);  // merged by the weld
    }
  }
  return { vx, triangles, dropped: prims.reduce((s, p) => s + p.indices.length / 3, 0) - triangles.length / 3 };
}

function measure(m) {
  const n = m.vx.length / 3;
  const edges = new Map();
  let area = 0, volume = 0;
  const { vx, triangles: t } = m;
  for (let i = 0; i < t.length; i += 3) {
    const [a, b, c] = [t[i], t[i + 1], t[i + 2]];
    const ax = vx[3 * a], ay = vx[3 * a + 1], az = vx[3 * a + 2];
    const ux = vx[3 * b] - ax, uy = vx[3 * b + 1] - ay, uz = vx[3 * b + 2] - az;
    const wx = vx[3 * c] - ax, wy = vx[3 * c + 1] - ay, wz = vx[3 * c + 2] - az;
    const cx = uy * wz - uz * wy, cy = uz * wx - ux * wz, cz = ux * wy - uy * wx;
    area += 0.5 * Math.hypot(cx, cy, cz);
    volume += (ax * cx + ay * cy + az * cz) / 6;
    for (const [p, q] of [[a, b], [b, c], [c, a]]) {
      const k = p * n + q;  // directed edge
      edges.set(k, (edges.get(k) || 0) + 1);
    }
  }
  let boundary = 0, nonmanifold = 0;
  for (const [k, count] of edges) {
    const p = Math.floor(k / n), q = k % n;
    if (count > 1) ++nonmanifold;
    if (!edges.has(q * n + p)) ++boundary;
  }
  return { area, volume, boundary, nonmanifold };
}

async function check(file) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
        readFile(path.join(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const problems = [];
  if (report.issues.numErrors > 0) {
    problems.push(`validator: ${report.issues.numErrors} errors: ` +
        report.issues.messages.filter((m) => m.severity === 0).slice(0, 5)
            .map((m) => `${m.code} ${m.pointer || ''} ${m.message}`).join('; '));
  }
  const { json, bin } = parseFile(bytes, file);
  const data = await bin();
  const prims = [];
  let step = 0, draco = false;
  for (const mesh of json.meshes) {
    for (const p of mesh.primitives) {
      const ext = p.extensions && p.extensions.KHR_draco_mesh_compression;
      if (ext) {
        const d = decodeDraco(viewBytes(json, data, ext.bufferView), ext);
        if (d.positions.length / 3 !== json.accessors[p.attributes.POSITION].count ||
            d.indices.length !== json.accessors[p.indices].count) {
          problems.push(`${mesh.name}: accessor counts differ from the decoded Draco mesh`);
        }
        step = Math.max(step, d.step);
        draco = true;
        prims.push(d);
      } else {
        prims.push({
          positions: accessorArray(json, data, p.attributes.POSITION),
          indices: accessorArray(json, data, p.indices),
        });
      }
    }
  }
  const m = measure(weld(prims, step));
  const extras = json.asset.extras;
  const ea = Math.abs(m.area / extras.area_m2 - 1), ev = Math.abs(m.volume / extras.volume_m3 - 1);
  // Closed: no boundary edge, the issue's criterion, for every file. The plain files keep
  // full precision and must be manifold too. In a Draco file, quantization also merges the
  // two layers wherever the surface comes closer to itself than one step (a tight fold: the
  // sample body has one at its right armpit, 0.07 mm across), so its non-manifold edges are
  // printed, not failed.
  if (m.boundary) problems.push(`not closed: ${m.boundary} boundary edges`);
  if (!draco && m.nonmanifold) problems.push(`${m.nonmanifold} non-manifold edges`);
  if (!(ea <= kTolerance)) problems.push(`area ${m.area} m2 vs extras ${extras.area_m2}`);
  if (!(ev <= kTolerance)) problems.push(`volume ${m.volume} m3 vs extras ${extras.volume_m3}`);
  console.log(`${path.basename(file)}: ${report.issues.numErrors} errors, ` +
      `${report.issues.numWarnings} warnings (validator); ${prims.length} primitives` +
      (step > 0 ? `, Draco step ${(step * 1e3).toFixed(3)} mm` : '') +
      `; ${m.boundary} boundary / ${m.nonmanifold} non-manifold edges; area ${(ea * 100).toFixed(4)} %, volume ${(ev * 100).toFixed(4)} % from the report`);
  return problems.map((p) => `${file}: ${p}`);
}

if (process.argv.length < 3) {
  console.error('usage: node check_gltf.mjs FILE...');
  process.exit(2);
}
let failures = [];
for (const f of process.argv.slice(2)) failures = failures.concat(await check(f));
for (const f of failures) console.error(`FAIL ${f}`);
process.exit(failures.length ? 1 : 0);
