// Reads KTX2 files with ktx-parse (an independent reader of the KTX 2.0 format) and checks what
// `lvst export --format ktx2` promises (docs/format.md, KTX2 containers): the format, its Data
// Format Descriptor, every mip level's byte length for its size and layer count, and the
// key/value data. Prints one JSON line per file; exits 1 with the first problem.
// Usage: node check_ktx2.mjs FILE.ktx2...
import { readFileSync } from 'node:fs';
import { read } from 'ktx-parse';

// vkFormat: [name, block width, block height, bytes per block, colour model, samples]
const FORMATS = {
  76: ['r16f', 1, 1, 2, 1, 1], 83: ['rg16f', 1, 1, 4, 1, 2], 97: ['rgba16f', 1, 1, 8, 1, 4],
  9: ['r8', 1, 1, 1, 1, 1], 16: ['rg8', 1, 1, 2, 1, 2], 37: ['rgba8', 1, 1, 4, 1, 4],
  131: ['bc1', 4, 4, 8, 128, 1], 137: ['bc3', 4, 4, 16, 130, 2], 139: ['bc4', 4, 4, 8, 131, 1],
  141: ['bc5', 4, 4, 16, 132, 2], 157: ['astc4x4', 4, 4, 16, 162, 1],
  165: ['astc6x6', 6, 6, 16, 162, 1], 171: ['astc8x8', 8, 8, 16, 162, 1],
  1000066000: ['astc4x4hdr', 4, 4, 16, 162, 1], 1000066004: ['astc6x6hdr', 6, 6, 16, 162, 1],
  1000066007: ['astc8x8hdr', 8, 8, 16, 162, 1],
};
// The SFLOAT formats' sample: qualifiers float (0x80) and signed (0x40), range [-1, 1] as
// floats (the Khronos Data Format Specification's SFLOAT block formats).
const SFLOAT = new Set([76, 83, 97, 1000066000, 1000066004, 1000066007]);
const asFloat = (u) => new Float32Array(new Uint32Array([u]).buffer)[0];

function fail(file, what) {
  console.error(`${file}: ${what}`);
  process.exit(1);
}

for (const file of process.argv.slice(2)) {
  const c = read(new Uint8Array(readFileSync(file)));
  const f = FORMATS[c.vkFormat];
  if (!f) fail(file, `unexpected vkFormat ${c.vkFormat}`);
  const [name, bw, bh, bytes, model, samples] = f;
  if (c.supercompressionScheme !== 0) fail(file, 'supercompressed');
  if (c.pixelDepth !== 0 || c.faceCount !== 1) fail(file, 'not a 2D array');
  if (!(c.layerCount >= 1)) fail(file, `layerCount ${c.layerCount}`);
  const chain = Math.floor(Math.log2(Math.max(c.pixelWidth, c.pixelHeight))) + 1;
  if (c.levelCount !== c.levels.length || c.levelCount !== chain)
    fail(file, `levelCount ${c.levelCount}, ${c.levels.length} levels, a full chain has ${chain}`);
  c.levels.forEach((level, i) => {
    const w = Math.max(1, c.pixelWidth >> i), h = Math.max(1, c.pixelHeight >> i);
    const want = Math.ceil(w / bw) * Math.ceil(h / bh) * bytes * c.layerCount;
    if (level.levelData.byteLength !== want || level.uncompressedByteLength !== want)
      fail(file, `level ${i}: ${level.levelData.byteLength} bytes, ${want} expected`);
  });
  const d = c.dataFormatDescriptor[0];
  if (d.colorModel !== model) fail(file, `colorModel ${d.colorModel}, ${model} expected`);
  if (d.texelBlockDimension[0] !== bw - 1 || d.texelBlockDimension[1] !== bh - 1)
    fail(file, `texelBlockDimension ${d.texelBlockDimension}`);
  if (d.bytesPlane[0] !== bytes) fail(file, `bytesPlane0 ${d.bytesPlane[0]}`);
  if (d.samples.length !== samples) fail(file, `${d.samples.length} samples, ${samples} expected`);
  for (const sample of d.samples) {
    const qualifiers = sample.channelType & 0xF0;
    const sfloat = SFLOAT.has(c.vkFormat);
    if (qualifiers !== (sfloat ? 0xC0 : 0)) fail(file, `sample qualifiers 0x${qualifiers.toString(16)}`);
    if (sfloat && (asFloat(sample.sampleLower) !== -1 || asFloat(sample.sampleUpper) !== 1))
      fail(file, `SFLOAT sample range ${sample.sampleLower}:${sample.sampleUpper}, not -1.0:1.0`);
  }
  if (c.keyValue.KTXorientation !== 'rd') fail(file, `KTXorientation '${c.keyValue.KTXorientation}'`);
  if (!String(c.keyValue.KTXwriter).startsWith('lvst ')) fail(file, 'KTXwriter is not lvst');
  let meta;
  try {
    // ktx-parse decodes the KTX keys' text only; others stay bytes (with the NUL terminator).
    const text = new TextDecoder().decode(c.keyValue.LVSTmaterial);
    if (!text.endsWith('\0')) fail(file, 'LVSTmaterial is not NUL-terminated');
    meta = JSON.parse(text.slice(0, -1));
  } catch (e) {
    fail(file, `LVSTmaterial is not JSON: ${e.message}`);
  }
  if (meta.format !== name) fail(file, `LVSTmaterial format ${meta.format}, the file's ${name}`);
  if (meta.heights.length !== c.layerCount) fail(file, 'heights do not match layerCount');
  console.log(JSON.stringify({
    file, format: name, width: c.pixelWidth, height: c.pixelHeight, layers: c.layerCount,
    levels: c.levelCount, kind: meta.kind, offset: meta.offset, scale: meta.scale,
  }));
}
