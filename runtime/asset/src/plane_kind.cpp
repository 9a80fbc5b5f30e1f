#include <lvst/asset/plane_kind.hpp>

#include <stdexcept>

namespace lvst::asset {

namespace {

using C = Channel;
using F = GpuFormat;

// Each kind's channels, where they lie in the packed slices, and the range it is encoded from
// (widened to the data's).
const PlaneKindInfo kKinds[] = {
    {"colour", "colour.ktx2", 3, {C::KdR, C::KdG, C::KdB, C::KdR}, 0, 0, 0.f, 1.f, false},
    {"attenuation", "attenuation.ktx2", 1, {C::A, C::A, C::A, C::A}, 0, 3, 0.f, 1.f, false},
    {"normal", "normal.ktx2", 2, {C::Nx, C::Ny, C::Nx, C::Nx}, 1, 1, -1.f, 1.f, false},
    {"radiance", "radiance.ktx2", 1, {C::Ld, C::Ld, C::Ld, C::Ld}, 1, 0, 0.f, 0.f, false},
    {"specular", "specular.ktx2", 4, {C::KsR, C::KsG, C::KsB, C::K}, 2, 0, 0.f, 1.f, true},
    {"lobe", "lobe.ktx2", 3, {C::Cx, C::Cy, C::Cz, C::Cx}, 3, 0, -1.f, 1.f, true},
};

const PlaneKind kDiffuseKinds[] = {PlaneKind::Colour, PlaneKind::Attenuation, PlaneKind::Normal,
                                   PlaneKind::Radiance};
const PlaneKind kLafortuneKinds[] = {PlaneKind::Colour,   PlaneKind::Attenuation, PlaneKind::Normal,
                                     PlaneKind::Radiance, PlaneKind::Specular,    PlaneKind::Lobe};

const F kAuto1[] = {F::Astc8x8, F::Astc6x6, F::BC4, F::Astc4x4, F::R8, F::R16F};
const F kAuto2[] = {F::Astc8x8, F::Astc6x6, F::BC5, F::Astc4x4, F::RG8, F::RG16F};
const F kAuto3[] = {F::Astc8x8, F::Astc6x6, F::BC1, F::Astc4x4, F::RGBA8, F::RGBA16F};
const F kAuto4[] = {F::Astc8x8, F::Astc6x6, F::BC3, F::Astc4x4, F::RGBA8, F::RGBA16F};
const F kHalf[] = {F::R16F, F::RG16F, F::RGBA16F, F::RGBA16F};
const F kUnorm[] = {F::R8, F::RG8, F::RGBA8, F::RGBA8};
const F kBc[] = {F::BC4, F::BC5, F::BC1, F::BC3};
const F kAstc[] = {F::Astc4x4, F::Astc6x6, F::Astc8x8};
const F kAstcHdr[] = {F::Astc4x4Hdr, F::Astc6x6Hdr, F::Astc8x8Hdr};
// AutoHdr: each HDR block next to the LDR one of its size (at equal bits the renders' higher
// PSNR wins).
const F kAutoHdr1[] = {F::Astc8x8, F::Astc8x8Hdr, F::Astc6x6, F::Astc6x6Hdr, F::BC4,
                       F::Astc4x4, F::Astc4x4Hdr, F::R8,      F::R16F};
const F kAutoHdr2[] = {F::Astc8x8, F::Astc8x8Hdr, F::Astc6x6, F::Astc6x6Hdr, F::BC5,
                       F::Astc4x4, F::Astc4x4Hdr, F::RG8,     F::RG16F};
const F kAutoHdr3[] = {F::Astc8x8, F::Astc8x8Hdr, F::Astc6x6, F::Astc6x6Hdr, F::BC1,
                       F::Astc4x4, F::Astc4x4Hdr, F::RGBA8,   F::RGBA16F};
const F kAutoHdr4[] = {F::Astc8x8, F::Astc8x8Hdr, F::Astc6x6, F::Astc6x6Hdr, F::BC3,
                       F::Astc4x4, F::Astc4x4Hdr, F::RGBA8,   F::RGBA16F};

constexpr std::string_view kCompressionNames[] = {
    "auto",    "none",       "unorm8",     "bc",         "astc4x4", "astc6x6",
    "astc8x8", "astc4x4hdr", "astc6x6hdr", "astc8x8hdr", "auto-hdr"};

}  // namespace

const PlaneKindInfo& plane_kind_info(PlaneKind k) {
    const auto i = static_cast<std::size_t>(k);
    if (i >= std::size(kKinds)) throw std::invalid_argument("plane_kind_info: unknown kind");
    return kKinds[i];
}

std::span<const PlaneKind> plane_kinds(BrdfModel brdf) {
    if (brdf == BrdfModel::Lafortune) return kLafortuneKinds;
    return kDiffuseKinds;
}

std::optional<Compression> compression_from_name(std::string_view name) {
    for (std::size_t i = 0; i < std::size(kCompressionNames); ++i)
        if (kCompressionNames[i] == name) return static_cast<Compression>(i);
    return std::nullopt;
}

std::string_view compression_name(Compression c) {
    return kCompressionNames[static_cast<std::size_t>(c)];
}

std::span<const GpuFormat> candidate_formats(PlaneKind k, Compression c) {
    const PlaneKindInfo& info = plane_kind_info(k);
    const auto n = static_cast<std::size_t>(info.components - 1);
    const auto one = [](const F* list, std::size_t i) { return std::span<const F>(list + i, 1); };
    switch (c) {
        case Compression::Auto: {
            static constexpr std::span<const F> lists[] = {kAuto1, kAuto2, kAuto3, kAuto4};
            return lists[n];
        }
        case Compression::AutoHdr: {
            static constexpr std::span<const F> lists[] = {kAutoHdr1, kAutoHdr2, kAutoHdr3,
                                                           kAutoHdr4};
            return lists[n];
        }
        case Compression::None:
            return one(kHalf, n);
        case Compression::Unorm8:
            return one(kUnorm, n);
        case Compression::Bc:
            return one(kBc, n);
        case Compression::Astc4x4:
            return one(kAstc, 0);
        case Compression::Astc6x6:
            return one(kAstc, 1);
        case Compression::Astc8x8:
            return one(kAstc, 2);
        case Compression::Astc4x4Hdr:
            return one(kAstcHdr, 0);
        case Compression::Astc6x6Hdr:
            return one(kAstcHdr, 1);
        case Compression::Astc8x8Hdr:
            return one(kAstcHdr, 2);
    }
    throw std::invalid_argument("candidate_formats: unknown compression");
}

}  // namespace lvst::asset
