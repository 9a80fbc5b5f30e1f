// Layers that hold texels beyond the window (Layer::extent): how runtime_gl packs them into one
// texture array (the union of the extents, each layer padded by edge replication), that the
// shaders' lvst_fetch finds layer texel (x, y) at window position (x, y), that the uniform
// block the renderer writes by hand matches the one the shaders declare, and that the parts
// that only need the window (fin slices, baseline colour) read the window part.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/material_textures.hpp>
#include <lvst/runtime/gl/renderer.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/gl/uniform_blocks.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

constexpr int kW = 5, kH = 4;  // the window

// The value that names texel coordinate i (in [0.45, 0.6] for the coordinates used here).
float code(int i) { return 0.5f + 0.01f * float(i); }

// Two layers over a 5x4 window: the top one holds 3 columns before the window and 1 after, 2
// rows before and 2 after; the bottom one only the window. Kd.R codes the column and Kd.G the
// row of the texel (steps of 0.01 per texel), Kd.B the layer, so a value names its texel.
Material coded_material() {
    const std::vector<float> heights{1.f, 0.f};
    const std::vector<TexelRect> extents{{-3, -2, kW + 4, kH + 4}, {0, 0, kW, kH}};
    Material m = Material::create(kW, kH, BrdfModel::Diffuse, heights, false, extents);
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[n];
        const TexelRect& e = l.extent;
        for (int y = e.y; y < e.y_end(); ++y) {
            for (int x = e.x; x < e.x_end(); ++x) {
                l.plane(Channel::KdR)[e.index(x, y)] = code(x);
                l.plane(Channel::KdG)[e.index(x, y)] = code(y);
                l.plane(Channel::KdB)[e.index(x, y)] = 0.25f * float(n + 1);
                l.plane(Channel::A)[e.index(x, y)] = n == 0 ? 0.5f : 0.f;
            }
        }
    }
    validate(m, "coded material");
    return m;
}

}  // namespace

TEST_CASE("texture_extent is the union of the layer extents, the window when tileable",
          "[gl][extents]") {
    const Material m = coded_material();
    CHECK(texture_extent(m) == TexelRect{-3, -2, kW + 4, kH + 4});
    const Material tile = test::random_material(6, 4, BrdfModel::Diffuse, {1.f, 0.f}, true, 1u);
    CHECK(texture_extent(tile) == tile.window());
    CHECK(texture_extent(crop_to_window(m)) == m.window());
}

TEST_CASE(
    "pack_layer_slices puts layer texel (x, y) at (x - union.x, y - union.y) and pads "
    "by edge replication",
    "[gl][extents]") {
    // Exact: packing copies floats, it computes nothing.
    const Material m = coded_material();
    const TexelRect u = texture_extent(m);
    const std::vector<float> slices = pack_layer_slices(m);
    const int spl = slices_per_layer(m.brdf);
    REQUIRE(slices.size() == static_cast<std::size_t>(m.layer_count() * spl) * u.count() * 4);
    for (int n = 0; n < m.layer_count(); ++n) {
        const TexelRect& e = m.layers[n].extent;
        const float* slice0 = slices.data() + static_cast<std::size_t>(n) * spl * u.count() * 4;
        for (int y = u.y; y < u.y_end(); ++y) {
            for (int x = u.x; x < u.x_end(); ++x) {
                const float* texel = slice0 + u.index(x, y) * 4;
                INFO("layer " << n << " window position (" << x << ", " << y << ")");
                // Inside the layer's extent its own texel, outside it the nearest edge texel.
                CHECK(texel[0] == code(std::clamp(x, e.x, e.x_end() - 1)));
                CHECK(texel[1] == code(std::clamp(y, e.y, e.y_end() - 1)));
                CHECK(texel[2] == 0.25f * float(n + 1));
            }
        }
    }
    // The union's first texel is the top layer's texel (-3, -2).
    CHECK(slices[0] == code(-3));
    CHECK(slices[1] == code(-2));
}

TEST_CASE(
    "lvst_fetch finds layer texel (x, y) of an extent starting at (-3, -2) at window "
    "position (x, y)",
    "[gl][extents]") {
    test::context();
    const Material m = coded_material();
    MaterialTextures textures(test::gl(), m, TextureFormat::Float, nullptr);
    const TexelRect u = textures.extent();
    REQUIRE(u == TexelRect{-3, -2, kW + 4, kH + 4});

    // The library's own lookup, in a fragment shader that draws one pixel per window texel
    // position over the union grown by 2 on every side (so the clamp beyond the union is seen
    // too): fragment (i, j) fetches slice 0 of layer lvst_test_layer at position
    // (i, j) + lvst_test_origin, a texel centre.
    ShaderFeatures f = ShaderFeatures::of(m);
    const std::string vs = shader_prologue(GlslDialect::Glsl330Core, f) +
                           "void main() {\n"
                           "    vec2 c = vec2(gl_VertexID == 1 ? 3.0 : -1.0,"
                           " gl_VertexID == 2 ? 3.0 : -1.0);\n"
                           "    gl_Position = vec4(c, 0.0, 1.0);\n"
                           "}\n";
    const std::string fs = assemble_shader("lvst_layers.glsl", GlslDialect::Glsl330Core, f) +
                           "uniform vec2 lvst_test_origin;\n"
                           "uniform int lvst_test_layer;\n"
                           "layout(location = 0) out vec4 lvst_out_color;\n"
                           "void main() {\n"
                           "    vec2 p = floor(gl_FragCoord.xy) + lvst_test_origin;\n"
                           "    lvst_out_color = lvst_fetch(lvst_test_layer, 0, p);\n"
                           "}\n";
    const GLuint program = build_program(test::gl(), vs, fs);

    // The material block as the renderer fills it, with what lvst_fetch reads: lvst_extent.
    LvstMaterialBlock block;
    block.size = {float(m.width), float(m.height), 1.f / float(m.width), 1.f / float(m.height)};
    block.extent = {float(u.x), float(u.y), 1.f / float(u.width), 1.f / float(u.height)};
    GLuint ubo = 0, vao = 0;
    glGenBuffers(1, &ubo);
    glBindBuffer(GL_UNIFORM_BUFFER, ubo);
    glBufferData(GL_UNIFORM_BUFFER,
                 static_cast<GLsizeiptr>(LvstMaterialBlock::upload_size(m.layer_count())), &block,
                 GL_STATIC_DRAW);
    glBindBufferBase(GL_UNIFORM_BUFFER, static_cast<GLuint>(Bindings{}.material_block), ubo);
    glGenVertexArrays(1, &vao);  // a core profile needs one even for a buffer-less draw

    constexpr int kMargin = 2;
    const int fw = u.width + 2 * kMargin, fh = u.height + 2 * kMargin;
    const int ox = u.x - kMargin, oy = u.y - kMargin;
    Framebuffer target(test::gl(), fw, fh);
    for (int n = 0; n < m.layer_count(); ++n) {
        target.bind();
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_BLEND);
        glUseProgram(program);
        glUniform2f(glGetUniformLocation(program, "lvst_test_origin"), float(ox), float(oy));
        glUniform1i(glGetUniformLocation(program, "lvst_test_layer"), n);
        textures.bind();
        glBindVertexArray(vao);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
        glUseProgram(0);
        check_gl("lvst_fetch test draw");
        const std::vector<float> px = target.read_rgba(false);  // row j = fragment row j
        const TexelRect& e = m.layers[n].extent;
        for (int j = 0; j < fh; ++j) {
            for (int i = 0; i < fw; ++i) {
                const int x = ox + i, y = oy + j;
                const float* v = px.data() + (static_cast<std::size_t>(j) * fw + i) * 4;
                INFO("layer " << n << " window position (" << x << ", " << y << ")");
                // At a texel centre the bilinear weights of the neighbours are 0 up to the
                // GPU's coordinate rounding; neighbouring codes differ by 0.01, so 1e-3 still
                // tells every texel from its neighbours. Beyond the layer's extent: its edge.
                CHECK(v[0] == Approx(code(std::clamp(x, e.x, e.x_end() - 1))).margin(1e-3));
                CHECK(v[1] == Approx(code(std::clamp(y, e.y, e.y_end() - 1))).margin(1e-3));
                CHECK(v[2] == Approx(0.25f * float(n + 1)).margin(1e-3));
            }
        }
    }
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(1, &ubo);
    glDeleteProgram(program);
}

TEST_CASE("the C++ uniform blocks have the offsets the GL linker gives the shaders",
          "[gl][extents][shaders]") {
    test::context();
    ShaderFeatures f;
    f.layer_count = 3;
    const ShaderStageFiles files = shader_entry_files(ShaderEntry::Parallax);
    const GLuint p =
        build_program(test::gl(), assemble_shader(files.vertex, GlslDialect::Glsl330Core, f),
                      assemble_shader(files.fragment, GlslDialect::Glsl330Core, f));
    struct Member {
        const char* name;
        std::size_t offset;
    };
    // std140 makes every member of a block active, used or not.
    const Member members[] = {
        {"lvst_view_proj", offsetof(LvstViewBlock, view_proj)},
        {"lvst_camera", offsetof(LvstViewBlock, camera)},
        {"lvst_light_dir", offsetof(LvstViewBlock, light_dir)},
        {"lvst_light_radiance", offsetof(LvstViewBlock, light_radiance)},
        {"lvst_ambient", offsetof(LvstViewBlock, ambient)},
        {"lvst_light_count", offsetof(LvstViewBlock, light_count)},
        {"lvst_lights[0].position", offsetof(LvstViewBlock, lights) + offsetof(LvstLightBlock, position)},
        {"lvst_lights[0].radiance", offsetof(LvstViewBlock, lights) + offsetof(LvstLightBlock, radiance)},
        {"lvst_lights[2].radiance",
         offsetof(LvstViewBlock, lights) + 2 * sizeof(LvstLightBlock) + offsetof(LvstLightBlock, radiance)},
        {"lvst_sh[0]", offsetof(LvstViewBlock, sh)},
        {"lvst_model", offsetof(LvstObjectBlock, model)},
        {"lvst_normal_matrix", offsetof(LvstObjectBlock, normal_matrix)},
        {"lvst_object_params", offsetof(LvstObjectBlock, params)},
        {"lvst_size", offsetof(LvstMaterialBlock, size)},
        {"lvst_extent", offsetof(LvstMaterialBlock, extent)},
        {"lvst_material_params", offsetof(LvstMaterialBlock, params)},
        {"lvst_lod_params", offsetof(LvstMaterialBlock, lod)},
        {"lvst_normal_params", offsetof(LvstMaterialBlock, normals)},
        {"lvst_layer_height[0]", offsetof(LvstMaterialBlock, layer_height)},
    };
    for (const Member& m : members) {
        GLuint index = GL_INVALID_INDEX;
        glGetUniformIndices(p, 1, &m.name, &index);
        INFO(m.name);
        REQUIRE(index != GL_INVALID_INDEX);
        GLint offset = -1;
        glGetActiveUniformsiv(p, 1, &index, GL_UNIFORM_OFFSET, &offset);
        CHECK(offset == static_cast<GLint>(m.offset));
    }
    const char* heights = "lvst_layer_height[0]";
    GLuint index = GL_INVALID_INDEX;
    glGetUniformIndices(p, 1, &heights, &index);
    GLint stride = 0;
    glGetActiveUniformsiv(p, 1, &index, GL_UNIFORM_ARRAY_STRIDE, &stride);
    CHECK(stride == 16);
    const char* sh = "lvst_sh[0]";
    glGetUniformIndices(p, 1, &sh, &index);
    glGetActiveUniformsiv(p, 1, &index, GL_UNIFORM_ARRAY_STRIDE, &stride);
    CHECK(stride == 16);
    const std::pair<const char*, std::size_t> sizes[] = {
        {"LvstView", sizeof(LvstViewBlock)},
        {"LvstObject", sizeof(LvstObjectBlock)},
        {"LvstMaterial", LvstMaterialBlock::upload_size(3)}};
    for (const auto& [name, bytes] : sizes) {
        GLint size = 0;
        glGetActiveUniformBlockiv(p, glGetUniformBlockIndex(p, name), GL_UNIFORM_BLOCK_DATA_SIZE,
                                  &size);
        INFO(name);
        CHECK(size == static_cast<GLint>(bytes));
    }
    glDeleteProgram(p);
    check_gl("offsets test");
}

TEST_CASE("fin slices and the baseline colour of an extended material are those of its window",
          "[gl][extents]") {
    // Both cover the window only; what a layer holds beyond it must change nothing (exact:
    // the same arithmetic on the same window texels).
    const std::vector<TexelRect> extents{
        {-4, -2, 20 + 7, 12 + 5}, {-1, 0, 20 + 3, 12 + 1}, {0, 0, 20, 12}};
    const Material m =
        test::random_material(20, 12, BrdfModel::Diffuse, {2.f, 1.f, 0.f}, false, 9u, extents);
    const Material window = crop_to_window(m);
    FinSliceOptions o;
    o.slices_per_axis = 4;
    o.depth = 6;
    const FinSlices a = compute_fin_slices(m, o), b = compute_fin_slices(window, o);
    CHECK(a.width == b.width);
    CHECK(a.slices_per_axis == b.slices_per_axis);
    CHECK(a.rgba == b.rgba);
    const RgbImage ca = baseline_color(m), cb = baseline_color(window);
    CHECK(ca.width == 20);
    CHECK(ca.height == 12);
    CHECK(ca.rgb == cb.rgb);
    // Guard: the extended layers do hold different texels beyond the window, so a reader
    // that indexed the planes with the window's width would have read other values.
    CHECK(m.layers[0].plane(Channel::KdR)[0] != window.layers[0].plane(Channel::KdR)[0]);
}
