// What Renderer::draw costs beyond the GPU's work, and where it puts the mesh in the stack.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include <glm/gtc/matrix_transform.hpp>

#include <lvst/gl_tools/gl_call_counter.hpp>
#include <lvst/runtime/direction.hpp>

#include "gl/gl_test_support.hpp"

// Every C++ allocation of this test process is counted (the GL driver's own C allocations are
// not: what is checked is the library's code).
namespace {
std::atomic<std::size_t> g_allocations{0};
}
void* operator new(std::size_t size) {
    ++g_allocations;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace lvst;
using namespace lvst::gl;

TEST_CASE("a draw allocates nothing and creates or re-specifies no GL object", "[gl][renderer]") {
    test::context();
    const GlApi counted = GlApi::load(counting_loader(OffscreenContext::proc_loader()));
    REQUIRE(counted.ok());
    const Material m =
        test::random_material(16, 16, BrdfModel::Lafortune, {2.f, 1.f, 0.f}, true, 5u);
    const MeshData sphere = make_sphere();
    Framebuffer fb(counted, 64, 64);
    fb.bind();
    for (DrawMode mode : {DrawMode::Parallax, DrawMode::Shells}) {
        RendererOptions ro;
        ro.mode = mode;
        ro.fins = true;
        Renderer r(counted, m, ro);
        r.set_mesh(sphere);
        Light light;
        const auto draw = [&](int i) {
            const float a = 10.f * float(i);
            light.direction = direction_from_degrees(30.f + a, 2.f * a);
            r.draw(orbit_camera(bounding_sphere(sphere), 40.f + a, a, 3.f, 1.f), light,
                   glm::rotate(glm::mat4(1.f), 0.1f * float(i), glm::vec3(0.f, 0.f, 1.f)));
        };
        draw(0);  // compiles the programs and uploads the material block
        draw(1);
        reset_gl_call_counts();
        const std::size_t before = g_allocations.load();
        constexpr int kDraws = 5;
        for (int i = 2; i < 2 + kDraws; ++i) draw(i);
        const std::size_t allocations = g_allocations.load() - before;
        // Control: the counter sees an allocation, so zero above means none happened.
        const std::size_t control = g_allocations.load();
        // (a direct call: new-expressions may be elided, calls of operator new may not)
        ::operator delete(::operator new(16));
        REQUIRE(g_allocations.load() == control + 1);
        const GlCallCounts c = gl_call_counts();
        INFO("mode " << int(mode));
        CHECK(allocations == 0);
        CHECK(c.creations == 0);
        CHECK(c.storage == 0);
        // The view and object blocks are rewritten in place, the material block not at all.
        CHECK(c.updates == 2 * kDraws);
    }
}

TEST_CASE("the mesh surface lies at the bottom layer unless the material or the caller moves it",
          "[gl][renderer]") {
    test::context();
    // The same stack twice: measured from a reference plane 7.9 texels below its floor (as a
    // fit of a raised weave is), and from its floor.
    const Material raised =
        test::random_material(16, 16, BrdfModel::Diffuse, {10.4f, 9.1f, 7.9f}, true, 21u);
    Material floored = raised;
    for (Layer& l : floored.layers) l.height -= 7.9f;
    const MeshData sphere = make_sphere();
    const Camera cam = orbit_camera(bounding_sphere(sphere), 70.f, -60.f, 3.f, 1.f);
    Light light;
    light.direction = direction_from_degrees(50.f, 20.f);
    const auto render = [&](const Material& m, RendererOptions ro) {
        Renderer r(test::gl(), m, ro);
        r.set_mesh(sphere);
        return test::render(r, cam, light, 96, 96);
    };
    const auto max_difference = [](const std::vector<float>& a, const std::vector<float>& b) {
        float d = 0.f;
        for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
        return d;
    };
    for (DrawMode mode : {DrawMode::Parallax, DrawMode::Shells}) {
        RendererOptions ro;
        ro.mode = mode;
        ro.fins = true;
        const std::vector<float> reference = render(floored, ro);
        // Tolerance 1e-3: h_n - 7.9 in float differs from the floored heights by ~1e-6 texels.
        CHECK(max_difference(render(raised, ro), reference) < 1e-3f);
        // Drawn from the reference plane instead, the raised stack floats above the mesh.
        RendererOptions from_plane = ro;
        from_plane.surface_height = 0.f;
        CHECK(max_difference(render(raised, from_plane), reference) > 0.05f);
        // The material's own surface height, and the caller's override, move it alike.
        Material declared = raised;
        declared.surface_height = 9.1f;
        RendererOptions at_middle = ro;
        at_middle.surface_height = 9.1f - 7.9f;
        CHECK(max_difference(render(declared, ro), render(floored, at_middle)) < 1e-3f);
    }
}
