// unpack_material() (lvst/runtime/material_pack.hpp) on arbitrary bytes. Its contract: a status
// for every buffer, never a crash or an exception (it is noexcept: an escaping one would
// terminate); on a rejection `out` untouched; on Ok a material that material_problem() accepts
// and that packs and unpacks back to itself.
#include <cstring>
#include <random>

#include <lvst/runtime/material_pack.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "material_pack";

namespace {

constexpr std::size_t kChecksumBytes = 8;
constexpr std::size_t kScalarOffset = 22;  // the u8 scalar field (material_pack.hpp layout)

// FNV-1a 64, written from the format description rather than taken from the reader.
std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::uint8_t b : bytes) {
        h ^= b;
        h *= 0x100000001b3ull;
    }
    return h;
}

bool unpack_and_check(std::span<const std::uint8_t> bytes) {
    // A marker the reader must leave alone when it rejects the buffer.
    Material out;
    out.width = -12345;
    std::string detail;
    const PackStatus status = unpack_material(bytes, out, &detail);
    if (status != PackStatus::Ok) {
        if (out.width != -12345 || !out.layers.empty())
            finding("a rejected buffer (" + std::string(pack_status_text(status)) +
                    ") changed the output material");
        return false;
    }
    const std::string problem = material_problem(out);
    if (!problem.empty()) finding("an accepted buffer breaks an invariant: " + problem);
    const PackScalar scalar = bytes[kScalarOffset] == 1 ? PackScalar::Float32 : PackScalar::Half;
    const std::vector<std::uint8_t> again = pack_material(out, scalar);
    if (again.size() != packed_size(out, scalar))
        finding("packed_size disagrees with pack_material");
    Material back;
    if (unpack_material(again, back) != PackStatus::Ok)
        finding("a repacked accepted material is rejected");
    const std::string difference = material_difference(out, back);
    if (!difference.empty()) finding("pack -> unpack changes an accepted material: " + difference);
    return true;
}

// A small material with layers beyond the window, every plane holding distinct values in range.
Material seed_material(BrdfModel brdf, bool tileable) {
    const float heights[] = {2.f, 0.5f, -1.f};
    const TexelRect extents[] = {{-1, -1, 5, 4}, {0, -1, 4, 3}, {0, 0, 3, 2}};
    Material m = Material::create(3, 2, brdf, heights, tileable,
                                  tileable ? std::span<const TexelRect>{} : extents);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB, Channel::Ld})
            for (float& v : layer.plane(c)) v = u(rng);
        for (float& v : layer.plane(Channel::Nx)) v = 0.6f * (u(rng) - 0.5f);
        if (l + 1 < m.layers.size())
            for (float& v : layer.plane(Channel::A)) v = u(rng);
        if (brdf == BrdfModel::Lafortune)
            for (float& v : layer.plane(Channel::K)) v = 1.f + 10.f * u(rng);
    }
    quantize_to_half(m);
    return m;
}

}  // namespace

void prepare(const std::filesystem::path& /*scratch*/) {}

bool run_one(std::span<const std::uint8_t> input) {
    bool accepted = unpack_and_check(input);
    // Random bytes rarely carry a valid checksum, which is checked before the planes are
    // decoded; the same bytes with the checksum made right reach the layer records, the sizes
    // and the planes too.
    if (input.size() > kChecksumBytes + kScalarOffset) {
        std::vector<std::uint8_t> fixed(input.begin(), input.end());
        const std::size_t body = fixed.size() - kChecksumBytes;
        const std::uint64_t sum = fnv1a64(std::span(fixed).first(body));
        for (std::size_t i = 0; i < kChecksumBytes; ++i)
            fixed[body + i] = static_cast<std::uint8_t>(sum >> (8 * i));
        accepted = unpack_and_check(fixed) || accepted;
    }
    return accepted;
}

std::vector<Seed> seeds() {
    std::vector<Seed> out;
    for (BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune})
        for (bool tileable : {false, true})
            for (PackScalar scalar : {PackScalar::Half, PackScalar::Float32}) {
                Material m = seed_material(brdf, tileable);
                if (brdf == BrdfModel::Lafortune) {
                    m.surface_height = 0.25f;
                    m.transmittance = Transmittance::Slab;
                    m.shadow_correlation = 2.f;
                    m.phase_weight = 0.5f;
                    m.slope_variance = 0.25f;
                }
                std::string name(brdf_model_name(brdf));
                name += tileable ? "-tileable" : "-window";
                name += scalar == PackScalar::Half ? "-half" : "-float32";
                name += ".lvstpack";
                out.push_back({name, pack_material(m, scalar)});
            }
    return out;
}

}  // namespace lvst::fuzz
