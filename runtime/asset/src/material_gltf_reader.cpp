#include <lvst/asset/material_gltf_reader.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>
#include <system_error>

#include <tiny_gltf.h>

#include <lvst/asset/ktx2_file.hpp>
#include <lvst/asset/material_gltf.hpp>
#include <lvst/runtime/error.hpp>

namespace fs = std::filesystem;

namespace lvst::asset {

namespace {

using tinygltf::Value;

// The largest .gltf read: export's JSON is a few KiB plus its mesh as a data URI (a few hundred
// KiB for the sample meshes, 64 bytes a vertex for a user's OBJ: 1 GiB is some 16 million
// vertices); the bound keeps a wrong file from being read whole.
constexpr std::uintmax_t kMaxGltfBytes = std::uintmax_t(1) << 30;
// A .glb holds the KTX2 arrays too; its lengths are 32-bit (glTF 2.0, 4.4.3), so nothing
// longer is one.
constexpr std::uintmax_t kMaxGlbBytes = std::numeric_limits<std::uint32_t>::max();

// Whether `file` begins with the GLB magic "glTF" (a .gltf is JSON and begins with '{' or
// white space).
bool is_glb_file(const fs::path& file) {
    char magic[4] = {};
    std::FILE* f = std::fopen(file.string().c_str(), "rb");
    if (!f) return false;
    const std::size_t got = std::fread(magic, 1, 4, f);
    std::fclose(f);
    return got == 4 && std::string_view(magic, 4) == "glTF";
}

// The file's bytes, or an InputError naming it. C stdio: GCC 12 reports false null
// dereferences in istreambuf_iterator under -Wnull-dereference.
std::vector<std::uint8_t> read_bytes(const fs::path& file, std::uintmax_t limit) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec) throw InputError(file, "cannot be read: " + ec.message());
    if (size > limit)
        throw InputError(file, "is " + std::to_string(size) + " bytes, more than the " +
                                   std::to_string(limit) + " this reader accepts");
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    std::FILE* f = std::fopen(file.string().c_str(), "rb");
    if (!f) throw InputError(file, "cannot be opened");
    const std::size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    if (got != bytes.size()) throw InputError(file, "could not be read whole");
    return bytes;
}

// tinygltf decodes the images it finds (here the fallback baseline.png) unless given a loader;
// the layered material does not use them, so they are left undecoded.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
    return true;
}

// Typed access to the extension's JSON; every failure names the field.
struct Fields {
    const fs::path& file;
    [[noreturn]] void fail(const std::string& problem) const {
        throw InputError(file, std::string(kGltfExtension) + ": " + problem);
    }
    const Value& member(const Value& o, const std::string& key, const std::string& where) const {
        if (!o.IsObject() || !o.Has(key)) fail(where + " has no \"" + key + "\"");
        return o.Get(key);
    }
    double number(const Value& o, const std::string& key, const std::string& where) const {
        const Value& v = member(o, key, where);
        if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble()))
            fail(where + "." + key + " is not a finite number");
        return v.GetNumberAsDouble();
    }
    int integer(const Value& v, const std::string& what, int lo, int hi) const {
        const double d = v.IsNumber() ? v.GetNumberAsDouble() : std::nan("");
        if (!(d >= lo && d <= hi) || d != std::floor(d))
            fail(what + " is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "]");
        return int(d);
    }
    std::string string(const Value& o, const std::string& key, const std::string& where) const {
        const Value& v = member(o, key, where);
        if (!v.IsString()) fail(where + "." + key + " is not a string");
        return v.Get<std::string>();
    }
    const Value& array(const Value& o, const std::string& key, const std::string& where,
                       std::size_t length) const {
        const Value& v = member(o, key, where);
        if (!v.IsArray() || (length && v.ArrayLen() != length))
            fail(where + "." + key + " is not an array" +
                 (length ? " of " + std::to_string(length) : std::string()));
        return v;
    }
};

// The KTX2 file a plane's URI names, inside `folder`; refuses what could read elsewhere.
fs::path plane_path(const Fields& f, const fs::path& folder, const std::string& uri,
                    const std::string& kind) {
    const std::string where = "planes." + kind + ".uri '" + uri + "'";
    if (uri.empty()) f.fail(where + " is empty");
    if (uri.find(':') != std::string::npos)
        f.fail(where + " has a scheme (a URI relative to the .gltf expected)");
    if (uri.find('%') != std::string::npos)
        f.fail(where + " has percent escapes (lvst writes plain file names)");
    if (uri.find('\\') != std::string::npos) f.fail(where + " has a backslash");
    const fs::path rel(uri);
    if (rel.is_absolute() || uri.front() == '/') f.fail(where + " is absolute");
    for (const fs::path& part : rel)
        if (part == "..") f.fail(where + " leads outside the .gltf's folder");
    const fs::path p = folder / rel;
    // Symbolic links resolved: the file must still lie inside the folder (resolved too).
    std::error_code ec_real, ec_root;
    const fs::path real = fs::weakly_canonical(p, ec_real);
    const fs::path root = fs::weakly_canonical(folder, ec_root);
    const auto [r, _] = std::mismatch(root.begin(), root.end(), real.begin(), real.end());
    if (ec_real || ec_root || r != root.end())
        f.fail(where + " leads outside the .gltf's folder (a symbolic link)");
    return p;
}

// The first material with the extension, and its extension object.
const Value& find_extension(const tinygltf::Model& model, const Fields& f) {
    for (const tinygltf::Material& m : model.materials) {
        const auto it = m.extensions.find(std::string(kGltfExtension));
        if (it != m.extensions.end()) {
            if (!it->second.IsObject()) f.fail("the extension is not an object");
            return it->second;
        }
    }
    throw InputError(f.file, "no material carries the " + std::string(kGltfExtension) +
                                 " extension (not an asset lvst export wrote)");
}

// layers[l].extent, [x, y, width, height] in window texels: inside the arrays' `array` extent
// and containing the window (the window itself when tileable). An asset without it (written
// before layers carried it) has every layer over the arrays' extent.
TexelRect layer_extent(const Fields& f, const Value& layer, std::size_t l, const TexelRect& array,
                       const Material& shape) {
    if (!layer.Has("extent")) return array;
    const std::string where = "layers[" + std::to_string(l) + "].extent";
    const Value& v = layer.Get("extent");
    if (!v.IsArray() || v.ArrayLen() != 4) f.fail(where + " is not an array of 4");
    const TexelRect e{f.integer(v.Get(0), where + "[0]", array.x, 0),
                      f.integer(v.Get(1), where + "[1]", array.y, 0),
                      f.integer(v.Get(2), where + "[2]", 1, array.width),
                      f.integer(v.Get(3), where + "[3]", 1, array.height)};
    if (!array.contains(e)) f.fail(where + " leaves the arrays' extent");
    if (!e.contains(shape.window()) || (shape.tileable && e != shape.window()))
        f.fail(where + " does not contain the window (or differs from it in a tileable material)");
    return e;
}

// The stack the extension describes, every plane at its defaults, each layer over its extent
// (layer_extent()) inside the arrays' `extent`.
Material material_shape(const Fields& f, const Value& e, TexelRect& extent) {
    const int version = f.integer(f.member(e, "version", "the extension"), "version", 0, 1 << 30);
    if (version != 1) f.fail("version " + std::to_string(version) + " (this lvst reads version 1)");
    const std::string brdf_name = f.string(e, "brdf", "the extension");
    const auto brdf = brdf_model_from_name(brdf_name);
    if (!brdf) f.fail("brdf '" + brdf_name + "' is not diffuse or lafortune");
    const std::string reading = f.string(e, "transmittance", "the extension");
    const auto transmittance = transmittance_from_name(reading);
    if (!transmittance) f.fail("transmittance '" + reading + "' is not discrete or slab");
    const Value& window = f.array(e, "window", "the extension", 2);
    const int width = f.integer(window.Get(0), "window[0]", 1, 65536);
    const int height = f.integer(window.Get(1), "window[1]", 1, 65536);
    const Value& ext = f.array(e, "extent", "the extension", 4);
    extent = {f.integer(ext.Get(0), "extent[0]", -(1 << 20), 0),
              f.integer(ext.Get(1), "extent[1]", -(1 << 20), 0),
              f.integer(ext.Get(2), "extent[2]", 1, 16 * width + 4096),
              f.integer(ext.Get(3), "extent[3]", 1, 16 * height + 4096)};
    const Value& tileable = f.member(e, "tileable", "the extension");
    if (!tileable.IsBool()) f.fail("tileable is not true or false");
    Material shape;
    shape.width = width;
    shape.height = height;
    shape.tileable = tileable.Get<bool>();
    if (!extent.contains(shape.window()) || (shape.tileable && extent != shape.window()))
        f.fail("extent does not contain the window (or differs from it in a tileable material)");
    const Value& layers = f.array(e, "layers", "the extension", 0);
    if (layers.ArrayLen() < 1 || layers.ArrayLen() > 4096)
        f.fail("layers holds " + std::to_string(layers.ArrayLen()) + " entries (1 to 4096)");
    std::vector<float> heights;
    std::vector<TexelRect> extents;
    for (std::size_t l = 0; l < layers.ArrayLen(); ++l) {
        const Value& layer = layers.Get(int(l));
        heights.push_back(float(f.number(layer, "height", "layers[" + std::to_string(l) + "]")));
        extents.push_back(layer_extent(f, layer, l, extent, shape));
    }
    Material m = Material::create(width, height, *brdf, heights, shape.tileable, extents);
    m.transmittance = *transmittance;
    m.surface_height = float(f.number(e, "surface_height", "the extension"));
    m.shadow_correlation = float(f.number(e, "shadow_correlation", "the extension"));
    m.phase_weight = float(f.number(e, "phase_weight", "the extension"));
    m.slope_variance = float(f.number(e, "slope_variance", "the extension"));
    return m;
}

// Reads kind `k`'s plane entry and array, checks them against the stack and decodes the array
// into `m`.
GltfKindInfo load_kind(const Fields& f, const fs::path& folder, const tinygltf::Model& model,
                       const Value& planes, PlaneKind k, Material& m, const TexelRect& extent,
                       std::vector<gl::PlaneArray>* arrays) {
    const PlaneKindInfo& info = plane_kind_info(k);
    const std::string kind(info.name), where = "planes." + kind;
    const Value& p = f.member(planes, kind, "planes");
    GltfKindInfo out{};
    out.stored.kind = k;
    const std::string format_name = f.string(p, "format", where);
    const auto format = format_from_name(format_name);
    if (!format) f.fail(where + ".format '" + format_name + "' is not a format lvst writes");
    if (format_info(*format).components < info.components)
        f.fail(where + ".format " + format_name + " holds fewer than the kind's " +
               std::to_string(info.components) + " components");
    out.stored.format = *format;
    // One number for every component, or one per component (the Lafortune kinds).
    const auto components = [&](const std::string& key) {
        const Value& v = f.member(p, key, where);
        ComponentValues out_values{};
        if (v.IsArray()) {
            if (v.ArrayLen() != std::size_t(info.components))
                f.fail(where + "." + key + " is an array of " + std::to_string(v.ArrayLen()) +
                       ", not one per component (" + std::to_string(info.components) + ")");
            for (int c = 0; c < info.components; ++c) {
                const Value& x = v.Get(c);
                if (!x.IsNumber() || !std::isfinite(x.GetNumberAsDouble()))
                    f.fail(where + "." + key + "[" + std::to_string(c) +
                           "] is not a finite number");
                out_values[std::size_t(c)] = float(x.GetNumberAsDouble());
            }
        } else {
            out_values.fill(float(f.number(p, key, where)));
        }
        return out_values;
    };
    const ComponentValues offset = components("offset"), scale = components("scale");
    for (int c = 0; c < info.components; ++c) {
        const double o = offset[std::size_t(c)], s = scale[std::size_t(c)];
        if (std::abs(o) > 1e30 || !(s > 0 && s < 1e30))
            f.fail(where + " offset " + std::to_string(o) + ", scale " + std::to_string(s) +
                   ": the scale must be positive, both of float range");
    }
    out.stored.offset = offset;
    out.stored.scale = scale;
    const Value& channels = f.array(p, "channels", where, std::size_t(info.components));
    for (int c = 0; c < info.components; ++c) {
        const Value& ch = channels.Get(c);
        const std::string_view expected = channel_name(info.channels[std::size_t(c)]);
        if (!ch.IsString() || ch.Get<std::string>() != expected)
            f.fail(where + ".channels[" + std::to_string(c) + "] is not " + std::string(expected));
    }

    // The arrays' size bounds the file: the largest a valid one can be is its half floats with
    // a full mip chain (4/3) and its metadata; far beyond is not an export.
    const std::uintmax_t limit =
        std::uintmax_t(extent.count()) * std::uintmax_t(m.layer_count()) * 8u * 2u + (1u << 20);
    const bool has_uri = p.IsObject() && p.Has("uri"),
               has_view = p.IsObject() && p.Has("bufferView");
    if (has_uri == has_view)
        f.fail(where + " has " + (has_uri ? "both" : "neither") +
               " of \"uri\" and \"bufferView\" (one expected)");
    std::vector<std::uint8_t> bytes;
    fs::path ktx_path = f.file;  // what a problem of the KTX2 file names
    std::string in_view;         // and where in it the file lies
    if (has_uri) {
        out.uri = f.string(p, "uri", where);
        out.buffer_view = -1;
        ktx_path = plane_path(f, folder, out.uri, kind);
        bytes = read_bytes(ktx_path, limit);
    } else {
        out.buffer_view = f.integer(p.Get("bufferView"), where + ".bufferView", 0,
                                    int(model.bufferViews.size()) - 1);
        // Inside its buffer: check_buffer_views() has checked every view.
        const tinygltf::BufferView& v = model.bufferViews[std::size_t(out.buffer_view)];
        if (v.byteLength > limit)
            f.fail(where + ".bufferView " + std::to_string(out.buffer_view) + " is " +
                   std::to_string(v.byteLength) + " bytes, more than a valid array of " +
                   std::to_string(limit));
        const auto& data = model.buffers[std::size_t(v.buffer)].data;
        bytes.assign(data.begin() + std::ptrdiff_t(v.byteOffset),
                     data.begin() + std::ptrdiff_t(v.byteOffset + v.byteLength));
        in_view = where + " (bufferView " + std::to_string(out.buffer_view) + "): ";
    }
    Ktx2Texture t;
    try {
        t = decode_ktx2(bytes);
    } catch (const Ktx2Error& e) {
        throw InputError(ktx_path, in_view + e.what());
    }
    const std::string named_by = " (the " + std::string(has_uri ? ".gltf" : "extension") + " says ";
    if (t.format != *format)
        throw InputError(ktx_path, in_view + "holds " + std::string(format_info(t.format).name) +
                                       named_by + format_name + ")");
    if (t.width != extent.width || t.height != extent.height || t.layers != m.layer_count())
        throw InputError(ktx_path, in_view + "holds " + std::to_string(t.layers) + " layers of " +
                                       std::to_string(t.width) + "x" + std::to_string(t.height) +
                                       named_by + std::to_string(m.layer_count()) + " of " +
                                       std::to_string(extent.width) + "x" +
                                       std::to_string(extent.height) + ")");
    out.file_bytes = bytes.size();
    out.levels = int(t.levels.size());
    for (const auto& level : t.levels) out.level_bytes += level.size();
    decode_kind_planes(m, out.stored, extent, t.levels.front());
    if (arrays) {
        gl::PlaneArray a;
        a.kind = static_cast<gl::PlaneArray::Kind>(static_cast<int>(k));
        const GlUploadFormat gl_format = gl_upload_format(t.format);
        a.internal_format = gl_format.internal_format;
        a.compressed = gl_format.compressed;
        a.format = gl_format.format;
        a.type = gl_format.type;
        a.format_name = format_name;
        a.gl_extension = gl_format.extension;
        a.width = t.width;
        a.height = t.height;
        a.layers = t.layers;
        a.levels = std::move(t.levels);
        if (!format_info(t.format).is_float) {
            for (int c = 0; c < info.components; ++c) {
                a.offset[c] = out.stored.offset[std::size_t(c)];
                a.scale[c] = out.stored.scale[std::size_t(c)];
            }
        }
        arrays->push_back(std::move(a));
    }
    return out;
}

// Every buffer view inside its buffer: tinygltf does not check, and the planes' bytes are
// copied out of them. (tinygltf forms a pointer into an image's view before this runs, but
// reads nothing through it: skip_image() takes the image undecoded.)
void check_buffer_views(const tinygltf::Model& model, const fs::path& file) {
    for (std::size_t i = 0; i < model.bufferViews.size(); ++i) {
        const tinygltf::BufferView& v = model.bufferViews[i];
        const std::string name = "bufferViews[" + std::to_string(i) + "]";
        if (v.buffer < 0 || std::size_t(v.buffer) >= model.buffers.size())
            throw InputError(file, name + " names buffer " + std::to_string(v.buffer) + " of " +
                                       std::to_string(model.buffers.size()));
        const std::size_t size = model.buffers[std::size_t(v.buffer)].data.size();
        // Compared without adding offset and length, which could wrap.
        if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
            throw InputError(file, name + " (offset " + std::to_string(v.byteOffset) + ", length " +
                                       std::to_string(v.byteLength) +
                                       ") runs past the end of its buffer's " +
                                       std::to_string(size) + " bytes");
    }
}

}  // namespace

Material load_material_gltf(const fs::path& file, GltfMaterialInfo* info,
                            std::vector<gl::PlaneArray>* planes_out) {
    const bool binary = is_glb_file(file);
    const std::vector<std::uint8_t> bytes = read_bytes(file, binary ? kMaxGlbBytes : kMaxGltfBytes);
    const fs::path folder = fs::absolute(file).parent_path();
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skip_image, nullptr);
    std::string err, warn;
    const bool parsed =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                             unsigned(bytes.size()), folder.string())
               : loader.LoadASCIIFromString(&model, &err, &warn,
                                            reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), folder.string());
    if (!parsed) {
        std::string problem = err.empty() ? std::string("not a glTF 2.0 file") : err;
        std::replace(problem.begin(), problem.end(), '\n', ' ');
        while (!problem.empty() && problem.back() == ' ') problem.pop_back();
        throw InputError(file, std::string("not a glTF 2.0 ") +
                                   (binary ? "binary (.glb)" : "asset") +
                                   " tinygltf reads: " + problem);
    }
    check_buffer_views(model, file);
    const Fields f{file};
    const Value& e = find_extension(model, f);
    TexelRect extent;
    Material m = material_shape(f, e, extent);
    const Value& planes = f.member(e, "planes", "the extension");
    if (!planes.IsObject()) f.fail("planes is not an object");
    const std::span<const PlaneKind> kinds = plane_kinds(m.brdf);
    for (const std::string& key : planes.Keys())
        if (std::none_of(kinds.begin(), kinds.end(),
                         [&](PlaneKind k) { return plane_kind_info(k).name == key; }))
            f.fail("planes." + key + " is not a kind of a " + std::string(brdf_model_name(m.brdf)) +
                   " material");
    GltfMaterialInfo loaded;
    loaded.extent = extent;
    std::vector<gl::PlaneArray> arrays;
    for (const PlaneKind k : kinds)
        loaded.kinds.push_back(
            load_kind(f, folder, model, planes, k, m, extent, planes_out ? &arrays : nullptr));
    validate(m, file.string());
    if (info) *info = std::move(loaded);
    if (planes_out) *planes_out = std::move(arrays);
    return m;
}

}  // namespace lvst::asset
