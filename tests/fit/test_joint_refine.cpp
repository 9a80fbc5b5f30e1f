// The joint refinement's heights (lvst/fit/joint_refine.hpp): a known material rendered by the
// model, refined from its own texels with its layers placed off their true heights. Moving the
// heights is what brings such a fit back to the data; keeping them must keep them exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/joint_refine.hpp>

#include "test_fit_support.hpp"

using namespace lvst;
using namespace lvst::fit;

namespace {

struct Refined {
    Material material;
    double psnr = 0.0;  // training PSNR on 8-bit sRGB after the refinement
};

Refined refine_misplaced(const Material& truth, const btf::SampleSource& source,
                         const std::vector<float>& placed, bool heights) {
    Refined r{truth, 0.0};
    for (std::size_t n = 0; n < placed.size(); ++n) r.material.layers[n].height = placed[n];
    RefineOptions o;
    o.images = 4000;
    o.batch = 8;
    o.threads = 2;
    o.refine_heights = heights;
    refine_material(r.material, source, {}, o);
    r.psnr = evaluate_material(r.material, source, {}, {}, 2).overall.psnr_srgb();
    return r;
}

}  // namespace

TEST_CASE("the joint refinement moves misplaced layers back to their heights, and keeps them "
          "with fixed heights",
          "[fit][refine]") {
    const Material truth = test::known_material(16, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 5);
    const btf::SampleSource source = test::render_source(truth, test::ubo_pairs(4, 2));
    // The two upper layers a third of a texel too high, as a height estimate can place them.
    const std::vector<float> placed{2.35f, 1.3f, 0.f};

    const Refined moved = refine_misplaced(truth, source, placed, true);
    const Refined kept = refine_misplaced(truth, source, placed, false);
    INFO("heights " << moved.material.layers[0].height << ", " << moved.material.layers[1].height
                    << ", " << moved.material.layers[2].height << "; PSNR " << moved.psnr
                    << " dB moving them, " << kept.psnr << " dB keeping them");
    // Measured: every height within 3e-5 texels of the truth, 67.3 dB against 21.6 with the
    // heights kept (the texels, refined as well, cannot absorb a parallax error that changes
    // with the direction). Bounds: 0.02 texels (a fiftieth of the layer spacing, far below
    // the 0.3-0.35 placed off) and 20 dB, margins for another compiler's float rounding.
    for (int n = 0; n < 3; ++n)
        CHECK(std::abs(moved.material.layers[n].height - truth.layers[n].height) < 0.02f);
    for (int n = 0; n < 3; ++n) CHECK(kept.material.layers[n].height == placed[n]);
    CHECK(moved.psnr >= kept.psnr + 20.0);
}
