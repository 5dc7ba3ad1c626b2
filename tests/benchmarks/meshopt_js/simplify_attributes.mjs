// meshopt_simplifyWithAttributes from meshoptimizer 1.3.0 (npm, WASM) for
// lod_attr_bench (issue 26, attributes): the anchor for the texture-space
// and normal error of LOD. Benchmark-only, installed by install.sh.
//
//   usage: node simplify_attributes.mjs MODULE_DIR IN.bin OUT.bin
// IN.bin (little endian): u32 vertices, u32 indices, u32 requests, u32 attribute
//   stride; f32 xyz per vertex; f32 attributes (stride per vertex); f32 weight
//   per attribute; u32 indices; per request u32 target index count, u32 mode
//   (0: simplify, positions only; 1: simplifyWithAttributes).
// OUT.bin: per request, u32 index count then the indices.
// target_error 1, no flags: what lod_bench asks of meshopt_simplify.
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [moduleDir, inPath, outPath] = process.argv.slice(2);
if (!moduleDir || !inPath || !outPath) {
  console.error('usage: node simplify_attributes.mjs MODULE_DIR IN.bin OUT.bin');
  process.exit(2);
}
const { MeshoptSimplifier } = await import(pathToFileURL(join(moduleDir, 'node_modules', 'meshoptimizer', 'index.js')).href);
await MeshoptSimplifier.ready;

const buf = readFileSync(inPath);
const data = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
const nv = data.getUint32(0, true), ni = data.getUint32(4, true), nr = data.getUint32(8, true), stride = data.getUint32(12, true);
let at = 16;
const floats = (count) => {
  const a = new Float32Array(buf.buffer.slice(buf.byteOffset + at, buf.byteOffset + at + 4 * count));
  at += 4 * count;
  return a;
};
const positions = floats(3 * nv);
const attributes = floats(stride * nv);
const weights = Array.from(floats(stride));
const indices = new Uint32Array(buf.buffer.slice(buf.byteOffset + at, buf.byteOffset + at + 4 * ni));
at += 4 * ni;
const parts = [];
for (let r = 0; r < nr; ++r) {
  const target = data.getUint32(at, true), mode = data.getUint32(at + 4, true);
  at += 8;
  const [out] = mode === 1
    ? MeshoptSimplifier.simplifyWithAttributes(indices, positions, 3, attributes, stride, weights, null, target, 1.0)
    : MeshoptSimplifier.simplify(indices, positions, 3, target, 1.0);
  parts.push(Uint32Array.of(out.length), out);
}
writeFileSync(outPath, Buffer.concat(parts.map((p) => Buffer.from(p.buffer, p.byteOffset, p.byteLength))));
