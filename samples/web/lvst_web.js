// Draws an LVST material in WebGL2 with the library's GLSL ES 3.00 sources, from the folder that
// lvst_sample_web_export writes (docs/integration.md, "The web"): the runtime's float layers
// (layers.bin), or the glTF asset of `lvst export --format gltf` with its KTX2 arrays uploaded
// as stored (BC, ASTC, 8-bit or half floats; the shaders' LVST_PLANES), read here from the
// asset's LVST_layered_material extension and the KTX 2.0 files it names. What `lvst render` does, in the same order: the
// parallax entry point on the mesh into an RGBA32F target cleared to the background, depth test
// LESS, back faces culled; then each pixel encoded as 8-bit sRGB (linear_to_srgb8).
//
// The page computes only the LvstView block (camera and light), at the offsets scene.json gives;
// the camera is lvst::gl::orbit_camera (runtime/gl/src/camera.cpp) and the light
// direction_from_degrees, ported below.

const DEG = Math.PI / 180;

// --- 4x4 matrices, column-major as GLSL and glm store them.
function mul(a, b) {
  const r = new Float64Array(16);
  for (let c = 0; c < 4; ++c)
    for (let row = 0; row < 4; ++row) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const normalize = (a) => { const l = Math.hypot(a[0], a[1], a[2]); return [a[0] / l, a[1] / l, a[2] / l]; };

function lookAt(eye, target, up) {  // glm::lookAt (right-handed)
  const f = normalize(sub(target, eye));
  const s = normalize(cross(f, up));
  const u = cross(s, f);
  return Float64Array.from([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
    -dot(s, eye), -dot(u, eye), dot(f, eye), 1]);
}
function perspective(fovy, aspect, n, f) {  // glm::perspective (depth -1..1)
  const t = Math.tan(fovy / 2);
  const m = new Float64Array(16);
  m[0] = 1 / (aspect * t); m[5] = 1 / t; m[10] = -(f + n) / (f - n); m[11] = -1;
  m[14] = -(2 * f * n) / (f - n);
  return m;
}
function ortho(l, r, b, t, n, f) {  // glm::ortho
  const m = new Float64Array(16);
  m[0] = 2 / (r - l); m[5] = 2 / (t - b); m[10] = -2 / (f - n);
  m[12] = -(r + l) / (r - l); m[13] = -(t + b) / (t - b); m[14] = -(f + n) / (f - n); m[15] = 1;
  return m;
}
export function directionFromDegrees(theta, phi) {
  const t = theta * DEG, p = phi * DEG;
  return [Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t)];
}
function defaultUp(dir) {
  return Math.abs(normalize(dir)[2]) > 0.999 ? [0, -1, 0] : [0, 0, 1];
}
// lvst::gl::orbit_camera: bounds = [x, y, z, r]; distance <= 0: orthographic.
export function orbitCamera(bounds, theta, phi, distance, aspect) {
  const dir = directionFromDegrees(theta, phi);
  const centre = [bounds[0], bounds[1], bounds[2]];
  const r = bounds[3] > 0 ? bounds[3] : 1;
  const fit = aspect >= 1 ? 1 : 1 / aspect;
  if (distance <= 0) {
    const hh = 1.05 * r * fit, range = 3 * r;
    const d = normalize(dir);
    const eye = [centre[0] + d[0] * range, centre[1] + d[1] * range, centre[2] + d[2] * range];
    return { viewProj: mul(ortho(-hh * aspect, hh * aspect, -hh, hh, 0, 2 * range),
                           lookAt(eye, centre, defaultUp(dir))), eye: [...d, 0] };
  }
  const d = Math.max(distance, 1.05) * r;
  const halfFov = Math.asin(Math.min(1, 1.05 * r / d));
  const fov = 2 * Math.atan(Math.tan(halfFov) * fit);
  const eye = [centre[0] + dir[0] * d, centre[1] + dir[1] * d, centre[2] + dir[2] * d];
  return { viewProj: mul(perspective(fov, aspect, Math.max(1e-3 * r, d - 1.5 * r), d + 1.5 * r),
                         lookAt(eye, centre, defaultUp(dir))), eye: [...eye, 1] };
}

// --- KTX 2.0 (the Khronos KTX File Format Specification 2.0), as lvst writes it: one 2D array
// texture, no supercompression, levels in the level index.
// vkFormat -> how WebGL2 takes it: the extension (null: core), the internal format's name on
// the extension object or the context, and for uncompressed formats the format, type and the
// typed array of a level's bytes.
const KTX2_FORMATS = {
  76: { name: 'r16f', internal: 'R16F', format: 'RED', type: 'HALF_FLOAT', array: Uint16Array },
  83: { name: 'rg16f', internal: 'RG16F', format: 'RG', type: 'HALF_FLOAT', array: Uint16Array },
  97: { name: 'rgba16f', internal: 'RGBA16F', format: 'RGBA', type: 'HALF_FLOAT', array: Uint16Array },
  9: { name: 'r8', internal: 'R8', format: 'RED', type: 'UNSIGNED_BYTE', array: Uint8Array },
  16: { name: 'rg8', internal: 'RG8', format: 'RG', type: 'UNSIGNED_BYTE', array: Uint8Array },
  37: { name: 'rgba8', internal: 'RGBA8', format: 'RGBA', type: 'UNSIGNED_BYTE', array: Uint8Array },
  131: { name: 'bc1', ext: 'WEBGL_compressed_texture_s3tc', internal: 'COMPRESSED_RGB_S3TC_DXT1_EXT' },
  137: { name: 'bc3', ext: 'WEBGL_compressed_texture_s3tc', internal: 'COMPRESSED_RGBA_S3TC_DXT5_EXT' },
  139: { name: 'bc4', ext: 'EXT_texture_compression_rgtc', internal: 'COMPRESSED_RED_RGTC1_EXT' },
  141: { name: 'bc5', ext: 'EXT_texture_compression_rgtc', internal: 'COMPRESSED_RED_GREEN_RGTC2_EXT' },
  157: { name: 'astc4x4', ext: 'WEBGL_compressed_texture_astc', internal: 'COMPRESSED_RGBA_ASTC_4x4_KHR' },
  165: { name: 'astc6x6', ext: 'WEBGL_compressed_texture_astc', internal: 'COMPRESSED_RGBA_ASTC_6x6_KHR' },
  171: { name: 'astc8x8', ext: 'WEBGL_compressed_texture_astc', internal: 'COMPRESSED_RGBA_ASTC_8x8_KHR' },
  1000066000: { name: 'astc4x4hdr', ext: 'WEBGL_compressed_texture_astc', hdr: true, internal: 'COMPRESSED_RGBA_ASTC_4x4_KHR' },
  1000066004: { name: 'astc6x6hdr', ext: 'WEBGL_compressed_texture_astc', hdr: true, internal: 'COMPRESSED_RGBA_ASTC_6x6_KHR' },
  1000066007: { name: 'astc8x8hdr', ext: 'WEBGL_compressed_texture_astc', hdr: true, internal: 'COMPRESSED_RGBA_ASTC_8x8_KHR' },
};
const KTX2_MAGIC = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];

// The header and level index of a KTX2 file (`name` for messages); every level's bytes as a view
// into `buffer`, level 0 first. Refuses what it cannot upload as stored.
export function parseKtx2(buffer, name) {
  const bytes = new Uint8Array(buffer);
  const fail = (why) => { throw new Error(`${name}: ${why}`); };
  if (bytes.length < 80 || KTX2_MAGIC.some((b, i) => bytes[i] !== b)) fail('not a KTX 2.0 file');
  const dv = new DataView(buffer);
  const u32 = (o) => dv.getUint32(o, true);
  const u64 = (o) => Number(dv.getBigUint64(o, true));
  const t = {
    vkFormat: u32(12), width: u32(20), height: u32(24), depth: u32(28),
    layers: Math.max(1, u32(32)), faces: u32(36), levelCount: u32(40), supercompression: u32(44),
  };
  const format = KTX2_FORMATS[t.vkFormat];
  if (!format) fail(`vkFormat ${t.vkFormat} is not a format lvst writes`);
  if (t.depth > 1 || t.faces !== 1 || t.supercompression !== 0 || t.levelCount < 1)
    fail('not a 2D array texture without supercompression and with its levels');
  if (80 + 24 * t.levelCount > bytes.length) fail('the level index runs past the end');
  t.format = format;
  t.levels = [];
  for (let l = 0; l < t.levelCount; ++l) {
    const offset = u64(80 + 24 * l), length = u64(88 + 24 * l);
    if (offset + length > bytes.length) fail(`level ${l} runs past the end`);
    t.levels.push(new Uint8Array(buffer, offset, length));
  }
  return t;
}

// The kinds of a material's planes in the order of lvst_plane_offset (PlaneArray::Kind) and
// their components.
const PLANE_COMPONENTS = { colour: 3, attenuation: 1, normal: 2, radiance: 1, specular: 4, lobe: 3 };

// The LVST_layered_material extension of a glTF asset's first material that has it.
function layeredMaterial(gltf, name) {
  for (const m of gltf.materials || [])
    if (m.extensions && m.extensions.LVST_layered_material) return m.extensions.LVST_layered_material;
  throw new Error(`${name}: no material with the LVST_layered_material extension`);
}

const GLB_MAGIC = 0x46546c67, GLB_JSON = 0x4e4f534a, GLB_BIN = 0x004e4942;

// A binary glTF's JSON and its BIN chunk (null without one); `name` for messages.
export function parseGlb(buffer, name) {
  const fail = (why) => { throw new Error(`${name}: ${why}`); };
  const dv = new DataView(buffer);
  if (buffer.byteLength < 20 || dv.getUint32(0, true) !== GLB_MAGIC) fail('not a binary glTF');
  if (dv.getUint32(4, true) !== 2) fail(`glTF version ${dv.getUint32(4, true)}, not 2`);
  if (dv.getUint32(8, true) > buffer.byteLength) fail('shorter than its header says');
  let json = null, bin = null;
  for (let o = 12; o + 8 <= buffer.byteLength;) {
    const length = dv.getUint32(o, true), type = dv.getUint32(o + 4, true);
    if (o + 8 + length > buffer.byteLength) fail('a chunk runs past the end');
    if (type === GLB_JSON && json === null)
      json = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, o + 8, length)));
    else if (type === GLB_BIN && bin === null) bin = new Uint8Array(buffer, o + 8, length);
    o += 8 + length;
  }
  if (json === null) fail('no JSON chunk');
  return { json, bin };
}

// The bytes of a .glb's buffer view `index` (the BIN chunk is buffer 0), as their own buffer.
function glbView(glb, index, name) {
  const v = (glb.json.bufferViews || [])[index];
  if (!v || (v.buffer || 0) !== 0 || !glb.bin)
    throw new Error(`${name}: buffer view ${index} is not in the BIN chunk`);
  const offset = v.byteOffset || 0;
  if (offset + v.byteLength > glb.bin.length)
    throw new Error(`${name}: buffer view ${index} runs past the BIN chunk`);
  return glb.bin.slice(offset, offset + v.byteLength).buffer;
}

// The planes of the asset at `base + file` (a .gltf with its KTX2 files beside it, or a .glb
// holding them in buffer views, told apart by the GLB magic): per kind its KTX2 texture,
// offset and scale (one per component; half floats hold the values: 0 and 1).
async function loadPlanes(base, file) {
  const bytes = await (await fetchOk(base + file)).arrayBuffer();
  const isGlb = bytes.byteLength >= 4 && new DataView(bytes).getUint32(0, true) === GLB_MAGIC;
  const glb = isGlb ? parseGlb(bytes, file) : null;
  const gltf = isGlb ? glb.json : JSON.parse(new TextDecoder().decode(bytes));
  const ext = layeredMaterial(gltf, file);
  const planes = {};
  await Promise.all(Object.entries(ext.planes).map(async ([kind, p]) => {
    if (!(kind in PLANE_COMPONENTS)) throw new Error(`${file}: planes.${kind} is not a kind`);
    let name, ktx2;
    if (p.uri !== undefined) {
      name = p.uri;
      ktx2 = await (await fetchOk(base + p.uri)).arrayBuffer();
    } else if (isGlb && Number.isInteger(p.bufferView)) {
      name = `${file} (planes.${kind}, buffer view ${p.bufferView})`;
      ktx2 = glbView(glb, p.bufferView, file);
    } else {
      throw new Error(`${file}: planes.${kind} names neither a uri nor a buffer view`);
    }
    const texture = parseKtx2(ktx2, name);
    if (texture.format.name !== p.format)
      throw new Error(`${name}: holds ${texture.format.name}, the extension says ${p.format}`);
    const n = PLANE_COMPONENTS[kind];
    const per = (v) => (Array.isArray(v) ? v : Array(n).fill(v));
    const float = texture.format.type === 'HALF_FLOAT';
    planes[kind] = { texture, uri: name,
                     offset: float ? Array(n).fill(0) : per(p.offset),
                     scale: float ? Array(n).fill(1) : per(p.scale) };
  }));
  return planes;
}

// --- Loading.
async function fetchOk(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return r;
}
async function loadScene(dir) {
  const base = dir.endsWith('/') ? dir : dir + '/';
  const scene = await (await fetchOk(base + 'scene.json')).json();
  const bin = async (name) => (await fetchOk(base + name)).arrayBuffer();
  const text = async (name) => (await fetchOk(base + name)).text();
  const [vs, fs, layers, vertices, indices, object, material] = await Promise.all([
    text(scene.shaders.vertex), text(scene.shaders.fragment),
    scene.planes ? loadPlanes(base, scene.planes.gltf) : bin('layers.bin'),
    bin('vertices.bin'), bin('indices.bin'), bin(scene.blocks.LvstObject.file),
    bin(scene.blocks.LvstMaterial.file)]);
  if (scene.planes) {
    // The planes' offsets and scales into the Material block, as Renderer fills them.
    const m = scene.blocks.LvstMaterial, f = new Float32Array(material);
    for (const [kind, p] of Object.entries(layers)) {
      const k = scene.planes.kinds[kind];
      f.set(p.offset, (m.plane_offset + 16 * k) / 4);
      f.set(p.scale, (m.plane_scale + 16 * k) / 4);
    }
    return { scene, vs, fs, planes: layers, vertices, indices, object, material };
  }
  return { scene, vs, fs, layers, vertices, indices, object, material };
}

function compile(gl, type, source, name) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))
    throw new Error(`${name}: ${gl.getShaderInfoLog(s)}`);
  return s;
}
function link(gl, vs, fs) {
  const p = gl.createProgram();
  gl.attachShader(p, vs);
  gl.attachShader(p, fs);
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
  return p;
}

// The final pass: the float target's pixels as 8-bit sRGB (lvst::linear_to_srgb, NaN -> 0).
const ENCODE_VS = `#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;
const ENCODE_FS = `#version 300 es
precision highp float;
uniform highp sampler2D colour;
out vec4 out_color;
float srgb(float c) {
  if (!(c > 0.0)) return 0.0;
  if (c >= 1.0) return 1.0;
  return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}
void main() {
  vec3 c = texelFetch(colour, ivec2(gl_FragCoord.xy), 0).rgb;
  out_color = vec4(srgb(c.r), srgb(c.g), srgb(c.b), 1.0);
}`;

export class LvstView {
  // state: { camera: [theta, phi, distance], light: [theta, phi], intensity, ambient, background }
  constructor(canvas, data, state) {
    this.canvas = canvas;
    this.data = data;
    this.state = state;
    const gl = canvas.getContext('webgl2', {
      antialias: false, preserveDrawingBuffer: true, alpha: false, depth: false,
    });
    if (!gl) throw new Error('no WebGL2');
    this.gl = gl;
    if (!gl.getExtension('EXT_color_buffer_float'))
      throw new Error('no EXT_color_buffer_float (RGBA32F render target)');
    // RGBA32F layers need OES_texture_float_linear to be filtered; RGBA16F filters everywhere.
    this.layerFormat = gl.getExtension('OES_texture_float_linear') ? 'RGBA32F' : 'RGBA16F';
    const { scene } = data;
    this.program = link(gl, compile(gl, gl.VERTEX_SHADER, data.vs, 'parallax.vert'),
                        compile(gl, gl.FRAGMENT_SHADER, data.fs, 'parallax.frag'));
    this.encode = link(gl, compile(gl, gl.VERTEX_SHADER, ENCODE_VS, 'encode.vert'),
                       compile(gl, gl.FRAGMENT_SHADER, ENCODE_FS, 'encode.frag'));
    const p = this.program;
    // ES 3.00 states no bindings in the source: set them as Renderer does with GLSL 3.30.
    this.ubos = {};
    for (const [name, b] of Object.entries(scene.blocks)) {
      const index = gl.getUniformBlockIndex(p, name);
      if (index === gl.INVALID_INDEX) continue;
      gl.uniformBlockBinding(p, index, b.binding);
      const needed = gl.getActiveUniformBlockParameter(p, index, gl.UNIFORM_BLOCK_DATA_SIZE);
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.UNIFORM_BUFFER, buf);
      const bytes = name === 'LvstView' ? b.size : (name === 'LvstObject' ? data.object : data.material).byteLength;
      gl.bufferData(gl.UNIFORM_BUFFER, Math.max(needed, bytes), gl.DYNAMIC_DRAW);
      if (name === 'LvstObject') gl.bufferSubData(gl.UNIFORM_BUFFER, 0, new Uint8Array(data.object));
      if (name === 'LvstMaterial') gl.bufferSubData(gl.UNIFORM_BUFFER, 0, new Uint8Array(data.material));
      this.ubos[name] = { buffer: buf, binding: b.binding };
    }
    gl.useProgram(p);
    for (const [name, unit] of Object.entries(scene.samplers)) {
      const loc = gl.getUniformLocation(p, name);
      if (loc) gl.uniform1i(loc, unit);
    }
    this.layersUnit = scene.samplers.lvst_layers;
    gl.useProgram(this.encode);
    gl.uniform1i(gl.getUniformLocation(this.encode, 'colour'), 0);

    // The mesh (attribute locations 0-3 of lvst_surface.vert).
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    const vbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, data.vertices, gl.STATIC_DRAW);
    const v = scene.vertex;
    [['position', 3], ['normal', 3], ['tangent', 4], ['uv', 2]].forEach(([n, size], loc) => {
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, size, gl.FLOAT, false, v.stride, v[n]);
    });
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, data.indices, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    this.indexCount = scene.index_count;

    if (data.planes) {
      this.uploadPlanes(data.planes);
      this.resize(canvas.width, canvas.height);
      return;
    }
    // The layer slices and their mip levels.
    this.layers = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.layers);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    const levels = scene.layers.levels;
    levels.forEach((l, i) => {
      gl.texImage3D(gl.TEXTURE_2D_ARRAY, i, gl[this.layerFormat], l.width, l.height, l.slices, 0,
                    gl.RGBA, gl.FLOAT, new Float32Array(data.layers, l.offset, l.bytes / 4));
    });
    const wrap = scene.layers.repeat ? gl.REPEAT : gl.CLAMP_TO_EDGE;
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAX_LEVEL, levels.length - 1);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER,
                     scene.layers.mipmapped ? gl.LINEAR_MIPMAP_LINEAR : gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_S, wrap);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_T, wrap);
    this.resize(canvas.width, canvas.height);
  }

  // Each kind's KTX2 array as stored, on unit samplers.lvst_plane_<kind> (LVST_PLANES).
  uploadPlanes(planes) {
    const gl = this.gl, scene = this.data.scene;
    this.planeTextures = [];
    this.layerFormat = Object.entries(planes).map(([k, p]) => `${k} ${p.texture.format.name}`).join(', ');
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);  // an R8 row of odd width is tightly packed
    for (const [kind, p] of Object.entries(planes)) {
      const t = p.texture, f = t.format;
      let target = gl;
      if (f.ext) {
        target = gl.getExtension(f.ext);
        if (!target) throw new Error(`${p.uri}: ${f.name} needs ${f.ext}, which this browser lacks`);
        if (f.hdr && !(target.getSupportedProfiles && target.getSupportedProfiles().includes('hdr')))
          throw new Error(`${p.uri}: ${f.name} needs the ASTC HDR profile, which this browser lacks`);
      }
      const internal = target[f.internal];
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D_ARRAY, texture);
      const levels = scene.planes.mipmapped ? t.levels.length : 1;
      for (let l = 0; l < levels; ++l) {
        const w = Math.max(1, t.width >> l), h = Math.max(1, t.height >> l), bytes = t.levels[l];
        if (f.ext) {
          gl.compressedTexImage3D(gl.TEXTURE_2D_ARRAY, l, internal, w, h, t.layers, 0, bytes);
        } else {
          const view = new f.array(bytes.buffer, bytes.byteOffset, bytes.byteLength / f.array.BYTES_PER_ELEMENT);
          gl.texImage3D(gl.TEXTURE_2D_ARRAY, l, gl[f.internal], w, h, t.layers, 0, gl[f.format],
                        gl[f.type], view);
        }
      }
      const err = gl.getError();
      if (err !== gl.NO_ERROR) throw new Error(`${p.uri}: WebGL error 0x${err.toString(16)} uploading ${f.name}`);
      const wrap = scene.planes.repeat ? gl.REPEAT : gl.CLAMP_TO_EDGE;
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAX_LEVEL, levels - 1);
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER,
                       scene.planes.mipmapped ? gl.LINEAR_MIPMAP_LINEAR : gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_S, wrap);
      gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_T, wrap);
      this.planeTextures.push({ unit: scene.samplers[`lvst_plane_${kind}`], texture });
    }
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
  }

  resize(w, h) {
    const gl = this.gl;
    this.canvas.width = w;
    this.canvas.height = h;
    if (this.fbo) {
      gl.deleteFramebuffer(this.fbo);
      gl.deleteTexture(this.colour);
      gl.deleteRenderbuffer(this.depth);
    }
    this.colour = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, this.colour);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, w, h);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    this.depth = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, this.depth);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, w, h);
    this.fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, this.colour, 0);
    gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, this.depth);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
      throw new Error('the RGBA32F framebuffer is incomplete');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  // The LvstView block as lvst render fills it (renderer.cpp, LightRig).
  viewBlock() {
    const s = this.state, b = this.data.scene.blocks.LvstView;
    const cam = orbitCamera(this.data.scene.bounds, s.camera[0], s.camera[1], s.camera[2],
                            this.canvas.width / this.canvas.height);
    const f = new Float32Array(b.size / 4);
    f.set(cam.viewProj, b.view_proj / 4);
    f.set(cam.eye, b.camera / 4);
    f.set([...normalize(directionFromDegrees(s.light[0], s.light[1])), 0], b.light_dir / 4);
    f.set([s.intensity, s.intensity, s.intensity, 1], b.light_radiance / 4);
    const a = s.ambient * s.intensity;
    f.set([a, a, a, 0], b.ambient / 4);
    return f;
  }

  draw() {
    const gl = this.gl, w = this.canvas.width, h = this.canvas.height;
    const view = this.ubos.LvstView;
    gl.bindBuffer(gl.UNIFORM_BUFFER, view.buffer);
    gl.bufferSubData(gl.UNIFORM_BUFFER, 0, this.viewBlock());
    for (const u of Object.values(this.ubos)) gl.bindBufferBase(gl.UNIFORM_BUFFER, u.binding, u.buffer);
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.viewport(0, 0, w, h);
    const bg = this.state.background;
    gl.clearColor(bg, bg, bg, 1);
    gl.clearDepth(1);
    gl.depthMask(true);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.enable(gl.CULL_FACE);
    gl.cullFace(gl.BACK);
    gl.frontFace(gl.CCW);
    gl.disable(gl.BLEND);
    gl.useProgram(this.program);
    if (this.planeTextures) {
      for (const { unit, texture } of this.planeTextures) {
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(gl.TEXTURE_2D_ARRAY, texture);
      }
    } else {
      gl.activeTexture(gl.TEXTURE0 + this.layersUnit);
      gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.layers);
    }
    gl.bindVertexArray(this.vao);
    gl.drawElements(gl.TRIANGLES, this.indexCount, gl.UNSIGNED_INT, 0);
    gl.bindVertexArray(null);
    // Encode into the canvas.
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(this.encode);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.colour);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const err = gl.getError();
    if (err !== gl.NO_ERROR) throw new Error(`WebGL error 0x${err.toString(16)}`);
  }

  // The canvas as 8-bit RGB, top row first (as the PNG `lvst render` writes).
  readRgb() {
    const gl = this.gl, w = this.canvas.width, h = this.canvas.height;
    const rgba = new Uint8Array(w * h * 4);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, rgba);
    const rgb = new Uint8Array(w * h * 3);
    for (let y = 0; y < h; ++y)
      for (let x = 0; x < w; ++x)
        for (let c = 0; c < 3; ++c) rgb[(y * w + x) * 3 + c] = rgba[((h - 1 - y) * w + x) * 4 + c];
    return rgb;
  }
}

export { loadScene };
