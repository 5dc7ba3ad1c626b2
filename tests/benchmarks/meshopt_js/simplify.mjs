// meshopt_simplify from meshoptimizer 1.3.0 (npm, WASM) for lod_bench's
// anchor (issue 26): the newest release beside Debian's 0.18. A
// benchmark-only dependency, installed by install.sh; nothing here ships.
//
//   usage: node simplify.mjs MODULE_DIR IN.bin OUT.bin
// MODULE_DIR: where install.sh put node_modules/meshoptimizer.
// IN.bin (little endian): u32 vertices, u32 indices, u32 requests, f32 xyz per
//   vertex, u32 indices, u32 target index count per request.
// OUT.bin: per request, u32 index count then the indices.
// Each request: MeshoptSimplifier.simplify(indices, positions, 3, target, 1.0)
// (target_error 1, no flags: what lod_bench asks of the C++ 0.18).
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [moduleDir, inPath, outPath] = process.argv.slice(2);
if (!moduleDir || !inPath || !outPath) {
  console.error('usage: node simplify.mjs MODULE_DIR IN.bin OUT.bin');
  process.exit(2);
}
const { MeshoptSimplifier } = await import(pathToFileURL(join(moduleDir, 'node_modules', 'meshoptimizer', 'index.js')).href);
await MeshoptSimplifier.ready;

const buf = readFileSync(inPath);
const data = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
const nv = data.getUint32(0, true), ni = data.getUint32(4, true), nr = data.getUint32(8, true);
let at = 12;
const positions = new Float32Array(buf.buffer.slice(buf.byteOffset + at, buf.byteOffset + at + 12 * nv));
at += 12 * nv;
const indices = new Uint32Array(buf.buffer.slice(buf.byteOffset + at, buf.byteOffset + at + 4 * ni));
at += 4 * ni;
const parts = [];
for (let r = 0; r < nr; ++r) {
  const target = data.getUint32(at, true);
  at += 4;
  const [out] = MeshoptSimplifier.simplify(indices, positions, 3, target, 1.0);
  parts.push(Uint32Array.of(out.length), out);
}
writeFileSync(outPath, Buffer.concat(parts.map((p) => Buffer.from(p.buffer, p.byteOffset, p.byteLength))));
