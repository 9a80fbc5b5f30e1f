// load_material_gltf() (lvst/asset/material_gltf_reader.hpp) on an arbitrary binary glTF, the
// self-contained asset of `lvst export --format glb`: the GLB container (through tinygltf), the
// buffer views, the extension's JSON and the KTX2 arrays in the binary chunk. Each input
// replaces material.glb in the scratch folder (a file beside it is never read: the seeds name
// their arrays by buffer view). The contract: InputError for anything refused, never another
// exception or a crash; an accepted material passes material_problem().
#include <tuple>

#include <lvst/asset/material_gltf.hpp>
#include <lvst/asset/material_gltf_reader.hpp>
#include <lvst/runtime/error.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "glb";

namespace fs = std::filesystem;

namespace {

fs::path g_file;  // every input is written here and read back

// A small material whose planes vary, so that the arrays are not constant blocks.
Material seed_material(BrdfModel brdf) {
    const float heights[] = {1.f, 0.f};
    Material m = Material::create(7, 5, brdf, heights, false);
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int c = 0; c < m.channels(); ++c) {
            auto plane = m.layers[l].plane(Channel(c));
            for (std::size_t t = 0; t < plane.size(); ++t)
                plane[t] = 0.1f + 0.02f * float((t * 7 + std::size_t(c) * 3 + l) % 20);
        }
    for (float& a : m.layers.back().plane(Channel::A)) a = 0.f;
    return m;
}

}  // namespace

void prepare(const fs::path& scratch) { g_file = scratch / "material.glb"; }

bool run_one(std::span<const std::uint8_t> input) {
    write_file(g_file, input);
    try {
        const Material m = asset::load_material_gltf(g_file);
        const std::string problem = material_problem(m);
        if (!problem.empty()) finding("an accepted asset breaks an invariant: " + problem);
    } catch (const InputError&) {
        return false;
    }
    return true;
}

std::vector<Seed> seeds() {
    std::vector<Seed> out;
    const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G'};  // not decoded by the reader
    for (const auto& [name, brdf, mode] :
         {std::tuple{"diffuse_bc.glb", BrdfModel::Diffuse, asset::Compression::Bc},
          std::tuple{"lafortune_none.glb", BrdfModel::Lafortune, asset::Compression::None}}) {
        const Material m = seed_material(brdf);
        out.push_back({name, asset::material_glb(m, asset::export_material_ktx2(m, mode), png)});
    }
    return out;
}

}  // namespace lvst::fuzz
