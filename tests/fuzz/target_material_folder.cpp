// read_material() (lvst/io/material_folder.hpp) on an arbitrary material.json. The layer images
// stay fixed: prepare() writes a valid three-layer Lafortune material once, as EXRs (which hold
// every channel, so a fuzzed "diffuse" reads too) and as 8-bit PNGs beside them, and each input
// replaces only its material.json.
// Decoding the EXRs themselves is OpenImageIO's work, not fuzzed here. The contract: InputError
// for anything bad, never another exception or a crash; an accepted material passes
// material_problem().
#include <random>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "material_folder";

namespace fs = std::filesystem;

namespace {

fs::path g_folder;     // the material folder every input is read from
std::string g_json;    // material.json as write_material() wrote it
std::string g_png_json;  // ... and as it wrote the 8-bit PNG encoding, whose images lie beside

Material written_material() {
    const float heights[] = {2.f, 0.5f, -1.f};
    const TexelRect extents[] = {{-1, -1, 6, 4}, {0, -1, 5, 3}, {0, 0, 4, 2}};
    Material m = Material::create(4, 2, BrdfModel::Lafortune, heights, false, extents);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB, Channel::Ld, Channel::KsR})
            for (float& v : layer.plane(c)) v = u(rng);
        for (float& v : layer.plane(Channel::Ny)) v = 0.6f * (u(rng) - 0.5f);
        if (l + 1 < m.layers.size())
            for (float& v : layer.plane(Channel::A)) v = u(rng);
        for (float& v : layer.plane(Channel::K)) v = 1.f + 10.f * u(rng);
    }
    m.surface_height = 0.f;
    m.shadow_correlation = 1.5f;
    m.phase_weight = 0.25f;
    m.slope_variance = 0.125f;
    m.transmittance = Transmittance::Slab;
    m.fit.source = "fuzz seed";
    quantize_to_half(m);
    return m;
}

std::string text_of(const std::vector<std::uint8_t>& bytes) { return {bytes.begin(), bytes.end()}; }

}  // namespace

void prepare(const fs::path& scratch) {
    // One thread: the fuzzer runs inputs one after another, and a pool per open costs more
    // than it saves on 6x4 images.
    OIIO::attribute("threads", 1);
    g_folder = scratch / "material.lvst";
    write_material(written_material(), g_folder);
    g_json = text_of(read_file(g_folder / "material.json"));
    // The PNG planes of the same material in the same folder, so that inputs can name either.
    const fs::path png = scratch / "png.lvst";
    write_material(written_material(), png, PlaneEncoding::Png8);
    for (const auto& e : fs::directory_iterator(png))
        if (e.path().extension() == ".png")
            fs::copy_file(e.path(), g_folder / e.path().filename(),
                          fs::copy_options::overwrite_existing);
    g_png_json = text_of(read_file(png / "material.json"));
}

bool run_one(std::span<const std::uint8_t> input) {
    write_file(g_folder / "material.json", input);
    Material m;
    try {
        m = read_material(g_folder);
    } catch (const InputError&) {
        return false;
    }
    const std::string problem = material_problem(m);
    if (!problem.empty())
        finding("an accepted material.json gives a material that breaks an invariant: " +
                problem);
    return true;
}

std::vector<Seed> seeds() {
    std::vector<Seed> out;
    out.push_back({"lafortune.json", to_bytes(g_json)});
    // The same layers read as diffuse, with only the fields a reader requires: no extents, no
    // transmittance, correlation, phase, slope variance, surface height or fit record (they all default).
    nlohmann::json doc = nlohmann::json::parse(g_json);
    doc["brdf"] = "diffuse";
    for (const char* key : {"transmittance", "shadow_correlation", "phase_weight",
                            "slope_variance", "surface_height", "fit", "channels", "color_space"})
        doc.erase(key);
    for (auto& layer : doc["layers"]) layer.erase("extent");
    out.push_back({"diffuse-minimal.json", to_bytes(doc.dump())});
    out.push_back({"png8.json", to_bytes(g_png_json)});
    return out;
}

}  // namespace lvst::fuzz
