// The fitter's schedule as data (lvst/fit/fit_schedule.hpp): the steps each option asks for, in
// order, and the progress total as the sum of what they draw.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <lvst/fit/fit_schedule.hpp>

using namespace lvst;
using namespace lvst::fit;

namespace {

// "B3i" = BRDF of layer 3 from the prior, "B2o" opaque, "A2" Eq. 13, "B2j" joint, "P" phase
// weight, "D1" Eq. 14, "F" fill; sweeps separated by '|'.
std::string describe(const std::vector<FitStep>& steps) {
    std::string out;
    int sweep = 0;
    for (const FitStep& s : steps) {
        if (s.sweep != sweep) {
            out += '|';
            sweep = s.sweep;
        }
        switch (s.kind) {
            case FitStepKind::Brdf:
                out += 'B';
                out += std::to_string(s.layer);
                if (s.initialise) out += 'i';
                if (s.opaque) out += 'o';
                if (s.joint) out += 'j';
                if (s.diffuse_only) out += 'd';
                if (s.shadowed) out += 's';
                break;
            case FitStepKind::Attenuation:
                out += 'A';
                out += std::to_string(s.layer);
                break;
            case FitStepKind::ViewConstants:
                out += 'P';
                break;
            case FitStepKind::DiffuseRadiance:
                out += 'D';
                out += std::to_string(s.layer);
                break;
            case FitStepKind::FillTexels:
                out += 'F';
                break;
        }
        out += ' ';
    }
    return out;
}

}  // namespace

TEST_CASE(
    "the default schedule: opaque solve, Eq. 13 and refit in the first sweep, joint solves "
    "under shadows after it",
    "[fit][schedule]") {
    // 3 sweeps, shadows from the second, joint attenuation, the fitted reading (P)
    const FitOptions o;
    const std::vector<FitStep> steps = plan_fit(o, 3);
    CHECK(describe(steps) ==
          "B2i B1io A1 B1 B0io A0 B0 P "
          "|B2s B1js B0js P "
          "|B2s B1js B0js P "
          "|D1 D2 F ");
    // Every BRDF solve draws the solve budget, Eq. 13, Eq. 14 and the phase weight theirs.
    const double solve = double(o.max_samples), blend = double(o.tuning.attenuation_samples);
    CHECK(planned_samples(steps) == solve + 2 * (2 * solve + blend) + blend  // sweep 1
                                        + 2 * (3 * solve + blend)            // sweeps 2-3
                                        + 2 * blend);                        // Eq. 14
}

TEST_CASE(
    "the schedule follows the research switches: Eq. 13 in every sweep, opaque refits, "
    "the unshadowed paper's order, a diffuse first Lafortune sweep and a warm start",
    "[fit][schedule]") {
    FitOptions o;
    o.use_paper_reading();  // no material-wide step unless a section asks for one
    o.sweeps = 2;
    SECTION("alternating Eq. 13 without opaque refits blends the current radiance") {
        o.tuning.joint_attenuation = false;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 |B1s A0 B0s |D1 F ");
    }
    SECTION("opaque_every_sweep refits opaque before every Eq. 13") {
        o.tuning.joint_attenuation = false;
        o.tuning.opaque_every_sweep = true;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 |B1s B0os A0 B0s |D1 F ");
    }
    SECTION("the paper's unshadowed sweeps end with a shadowed refit") {
        o.tuning.shadowed_from_sweep = 3;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 |B1 B0j |B1s B0s D1 F ");
    }
    SECTION("a Lafortune fit places its layers with the lobe off first") {
        o.brdf = BrdfModel::Lafortune;
        CHECK(describe(plan_fit(o, 2)) == "B1id B0iod A0 B0d |B1s B0js |D1 F ");
    }
    SECTION("a warm start skips the first sweep's opaque solve and Eq. 13") {
        const Material start =
            Material::create(4, 4, BrdfModel::Diffuse, std::vector<float>{1.f, 0.f}, true);
        o.initial = &start;
        CHECK(describe(plan_fit(o, 2)) == "B1 B0j |B1s B0js |D1 F ");
    }
    SECTION(
        "a fitted slope variance or correlation, with or without the phase weight, follows "
        "every sweep") {
        o.reading.fit_slope_variance = true;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 P |B1s B0js P |D1 F ");
        o.reading.fit_slope_variance = false;
        o.reading.fit_shadow_correlation = true;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 P |B1s B0js P |D1 F ");
        o.reading.fit_phase_weight = true;
        CHECK(describe(plan_fit(o, 2)) == "B1i B0io A0 B0 P |B1s B0js P |D1 F ");
    }
    SECTION("one layer: one solve a sweep, no Eq. 13 or 14") {
        CHECK(describe(plan_fit(o, 1)) == "B0i |B0s |F ");
    }
}
