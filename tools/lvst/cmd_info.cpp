// `lvst info M.lvst|DIR`: what a material or a BTF data set holds.
#include <cstdio>
#include <filesystem>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/ubo2014.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/packed_file.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

void print_material(const fs::path& path) {
    const lvst::tool::OpenedMaterial opened = lvst::tool::open_material(path);
    const lvst::Material& m = opened.material;
    const lvst::PlaneEncoding encoding = opened.encoding;
    const bool gltf = opened.file == lvst::tool::MaterialFile::Gltf;
    std::printf("material   %s%s\n", path.string().c_str(),
                opened.file == lvst::tool::MaterialFile::Packed ? " (packed)"
                : gltf ? " (glTF 2.0 asset, decoded from its KTX2 arrays)"
                       : "");
    std::printf("size       %d x %d texels%s\n", m.width, m.height, m.tileable ? ", tileable" : "");
    std::printf("brdf       %s (%d channels per layer)\n",
                std::string(lvst::brdf_model_name(m.brdf)).c_str(), m.channels());
    std::printf("reading    %s transmittance, shadow correlation %g texels, phase weight %g, "
                "slope variance %g\n",
                std::string(lvst::transmittance_name(m.transmittance)).c_str(),
                static_cast<double>(m.shadow_correlation), static_cast<double>(m.phase_weight),
                static_cast<double>(m.slope_variance));
    std::printf("layers     %d, mesh surface at height %+.3f%s\n", m.layer_count(),
                lvst::mesh_surface_height(m), m.surface_height ? "" : " (the bottom layer)");
    for (int n = 0; n < m.layer_count(); ++n) {
        const auto a = m.layers[n].plane(lvst::Channel::A);
        double mean_a = 0;
        for (float v : a) mean_a += v;
        mean_a /= static_cast<double>(a.size());
        const lvst::TexelRect& e = m.layers[n].extent;
        std::printf("  layer %d  height %+.3f  mean transmittance %.3f  holds %d x %d from (%d, %d)\n",
                    n + 1, m.layers[n].height, mean_a, e.width, e.height, e.x, e.y);
    }
    if (gltf) {
        // The arrays as a GPU holds them (every mip level), one per parameter kind.
        std::size_t gpu = 0;
        for (const lvst::tool::StoredArray& a : opened.arrays) gpu += a.level_bytes;
        std::printf("arrays     %zu KTX2 texture arrays, %.1f KiB on GPU (every level)\n",
                    opened.arrays.size(), static_cast<double>(gpu) / 1024.0);
        for (const lvst::tool::StoredArray& a : opened.arrays)
            std::printf("  %-12s %-8s %5.2f bits/texel %9.1f KiB, %d levels  (%s)\n",
                        (a.kind + ":").c_str(), a.format.c_str(), a.bits_per_texel,
                        static_cast<double>(a.level_bytes) / 1024.0, a.levels, a.uri.c_str());
        return;
    }
    const char* stored_as = encoding == lvst::PlaneEncoding::Png8    ? "8-bit PNG"
                            : encoding == lvst::PlaneEncoding::Png16 ? "16-bit PNG"
                                                                     : "half-float";
    std::printf("storage    %.1f KiB of %s parameters (%zu values, %.2f per window texel)\n",
                static_cast<double>(lvst::material_parameter_bytes(m, encoding)) / 1024.0,
                stored_as, m.stored_floats(), double(m.stored_floats()) / double(m.texel_count()));
    if (!m.fit.source.empty()) std::printf("source     %s\n", m.fit.source.c_str());
    if (m.fit.rmse >= 0)
        std::printf("fit        rmse %.5g, psnr %.2f dB (sRGB), %.1f s, %zu samples\n", m.fit.rmse,
                    m.fit.psnr_srgb, m.fit.seconds, m.fit.samples);
    if (m.fit.samples > 0) {
        // The raw BTF the fit read: one RGB image of the window per training sample. Its
        // values against the stored parameters; its bytes as 8-bit images (what a capture
        // stores at the least) against the half floats.
        const double raw_values =
            double(m.fit.samples) * double(m.texel_count()) * 3.0;
        const double stored = double(m.stored_floats());
        const double stored_bytes = double(lvst::material_parameter_bytes(m, encoding));
        if (stored > 0 && stored_bytes > 0)
            std::printf("compression %.1fx fewer values than the raw BTF of the fit (%zu images of "
                        "%d x %d RGB, %.0f values), %.1fx fewer bytes than it holds as 8-bit "
                        "images\n",
                        raw_values / stored, m.fit.samples, m.width, m.height, raw_values,
                        raw_values / stored_bytes);
    }
}

// A UBO2014 .btf: header facts only (opening reads the factors, which also validates them).
void print_ubo2014(const fs::path& path) {
    const lvst::btf::Ubo2014File f = lvst::btf::Ubo2014File::open(path);
    std::printf("data set   %s (UBO2014 DFMF)\n", path.string().c_str());
    std::printf("size       %d x %d texels\n", f.width(), f.height());
    std::printf("colour     linear, model %d%s\n", static_cast<int>(f.color_model()),
                f.cosine_flag() ? ", cosine-weighted (divided out)" : "");
    std::printf("samples    %zu (%d views x %d lights)\n", f.sample_count(), f.views(), f.lights());
    std::printf("ranks      %d %d %d, %.1f MiB of factors\n", f.channels()[0].rank,
                f.channels()[1].rank, f.channels()[2].rank,
                static_cast<double>(f.bytes()) / (1024.0 * 1024.0));
    float max_view = 0, max_light = 0;
    for (const auto& d : f.view_directions_deg()) max_view = std::max(max_view, d.first);
    for (const auto& d : f.light_directions_deg()) max_light = std::max(max_light, d.first);
    std::printf("theta max  view %.1f deg, light %.1f deg\n", max_view, max_light);
}

void print_dataset(const fs::path& path) {
    if (lvst::btf::is_ubo2014_file(path)) return print_ubo2014(path);
    const lvst::btf::BtfDataset set = lvst::btf::open_dataset(path);
    std::printf("data set   %s\n", path.string().c_str());
    std::printf("size       %d x %d texels%s\n", set.width, set.height,
                set.tileable ? ", tileable" : "");
    std::printf("colour     %s\n", set.color_space == lvst::btf::ColorSpace::Srgb ? "srgb" : "linear");
    std::printf("samples    %zu\n", set.samples.size());
    float max_view = 0, max_light = 0;
    for (const auto& s : set.samples) {
        max_view = std::max(max_view, s.view_theta);
        max_light = std::max(max_light, s.light_theta);
    }
    std::printf("theta max  view %.1f deg, light %.1f deg\n", max_view, max_light);
}

}  // namespace

LVST_COMMAND(50, [](CLI::App& app) {
    auto* sub = app.add_subcommand(
        "info",
        "describe a material (.lvst, .lvstpack, an exported .gltf or .glb) or a BTF data set");
    auto path = std::make_shared<std::string>();
    sub->add_option("path", *path,
                    "an .lvst folder, a packed material, an exported .gltf or .glb, or a data set")
        ->required();
    sub->callback([path] {
        const fs::path p(*path);
        // A folder named like a material is read as one, so that a missing material.json is
        // reported as such rather than as an empty data set.
        const bool named_material =
            p.extension() == ".lvst" || p.extension() == ".gltf" || p.extension() == ".glb" ||
            (p.filename().empty() && p.parent_path().extension() == ".lvst");
        if (fs::exists(p / "material.json") || lvst::is_packed_material_file(p) || named_material)
            print_material(p);
        else
            print_dataset(p);
    });
});
