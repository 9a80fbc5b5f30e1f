// Placing one patch (image quilting, Efros & Freeman 2001): what is placed under its footprint
// decides the overlap shape; the search gives a shortlist by exact overlap error; the few best
// each get their boundary cut, and the patch is drawn among those whose cut is nearly the
// cheapest (the cut's cost is what the seam shows); its texels outside what the cut keeps are
// written into the output.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <lvst/io/parallel.hpp>

#include "synthesizer.hpp"

namespace lvst::synth::detail {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

}  // namespace

// The pipeline for patch (row i, column j) of an nx x ny grid: site, overlap, verbatim filter,
// then a random position (nothing placed yet) or the shortlist and the choice by cut, written
// into the output. Gives what the placement measured.
PatchOutcome Synthesizer::place(int i, int j, int nx, int ny) {
    PatchOutcome r;
    const PatchSite site = patch_site(i, j, nx, ny);
    // Per-patch random numbers: the result does not depend on the order threads finish in.
    std::mt19937_64 rng(splitmix64(opt_.seed ^ splitmix64(site.index + 1)));
    const Overlap overlap = placed_under(site);
    const ContinuationFilter excluded = continuation_filter(site, nx, ny);

    Placement chosen;
    if (overlap.constraints.empty()) {
        chosen = unconstrained_placement(site, rng);
    } else {
        r.constrained = true;
        // A patch that closes the torus (placed sides on the right or below) must match three
        // or four sides; its seams are the output's wrap seams.
        const bool closing = site.key.right || site.key.bottom;
        const Shortlist list = shortlist(site, overlap.constraints, excluded, closing, r);
        chosen = choose_by_cut(site, list, closing, rng);
        r.overlap_error = chosen.overlap_cost / double(overlap.constraints.size());
    }
    r.cut_error = chosen.cut.cost;
    r.cut_texels = chosen.cut.texels;
    write_patch(site, overlap, chosen);
    return r;
}

// Takes the grid position; gives the footprint and the overlap shape: which direct neighbours
// are placed already (across the wrap when the output tiles).
PatchSite Synthesizer::patch_site(int i, int j, int nx, int ny) const {
    PatchSite site;
    site.row = i;
    site.column = j;
    site.x0 = xs_.start[static_cast<std::size_t>(j)];
    site.y0 = ys_.start[static_cast<std::size_t>(i)];
    site.pw = xs_.size[static_cast<std::size_t>(j)];
    site.ph = ys_.size[static_cast<std::size_t>(i)];
    site.index = static_cast<std::size_t>(i) * nx + j;
    auto placed = [&](int ii, int jj) {
        if (!opt_.tileable && (ii < 0 || jj < 0 || ii >= ny || jj >= nx)) return false;
        ii = (ii + ny) % ny;
        jj = (jj + nx) % nx;
        const std::size_t n = static_cast<std::size_t>(ii) * nx + jj;
        return n != site.index && placed_u_[n] >= 0;
    };
    site.key = {placed(i, j - 1), placed(i - 1, j), placed(i, j + 1), placed(i + 1, j),
                site.pw, site.ph};
    return site;
}

// Takes the site; gives the placed output texels under its footprint, with their features.
Overlap Synthesizer::placed_under(const PatchSite& site) const {
    Overlap o;
    o.written.assign(static_cast<std::size_t>(site.pw) * site.ph, 0);
    for (int dy = 0; dy < site.ph; ++dy)
        for (int dx = 0; dx < site.pw; ++dx) {
            const std::int32_t s = src_[static_cast<std::size_t>(out_y(site.y0 + dy)) * opt_.width +
                                        out_x(site.x0 + dx)];
            if (s < 0) continue;
            o.written[static_cast<std::size_t>(dy) * site.pw + dx] = 1;
            o.constraints.push_back(
                {dx, dy, ex_.features.data() + static_cast<std::size_t>(s) * ex_.dims});
        }
    return o;
}

// Takes the site; gives the continuations of its placed neighbours (of all eight), the
// positions that would copy the exemplar verbatim across a seam, and how near to them counts.
ContinuationFilter Synthesizer::continuation_filter(const PatchSite& site, int nx, int ny) const {
    ContinuationFilter f;
    f.ex = &ex_;
    for (int di = -1; di <= 1; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
            if (di == 0 && dj == 0) continue;
            int ii = site.row + di, jj = site.column + dj, sx = 0, sy = 0;
            if (jj < 0 || jj >= nx) {
                if (!opt_.tileable) continue;
                sx = jj < 0 ? -opt_.width : opt_.width;
                jj = (jj + nx) % nx;
            }
            if (ii < 0 || ii >= ny) {
                if (!opt_.tileable) continue;
                sy = ii < 0 ? -opt_.height : opt_.height;
                ii = (ii + ny) % ny;
            }
            const std::size_t nidx = static_cast<std::size_t>(ii) * nx + jj;
            if (nidx == site.index || placed_u_[nidx] < 0) continue;
            const int ddx = site.x0 - (xs_.start[static_cast<std::size_t>(jj)] + sx);
            const int ddy = site.y0 - (ys_.start[static_cast<std::size_t>(ii)] + sy);
            f.continuations.emplace_back(placed_u_[nidx] + ddx, placed_v_[nidx] + ddy);
        }
    f.jump = std::max(1, std::min(xs_.overlap, ys_.overlap) / 2);
    return f;
}

// The first patch (nothing placed under it): a uniformly random candidate position, no cut.
Placement Synthesizer::unconstrained_placement(const PatchSite& site, std::mt19937_64& rng) const {
    std::vector<std::int32_t> cu, cv;
    candidate_positions(ex_, site.pw, site.ph, cu, cv);
    const std::size_t pick = rng() % cu.size();
    Placement p;
    p.u = cu[pick];
    p.v = cv[pick];
    p.cut.keep.assign(static_cast<std::size_t>(site.pw) * site.ph, 0);
    return p;
}

// Takes the site, its constraints and the verbatim filter; gives the candidates by exact
// overlap error, best first. Closing patches are only about nx + ny, so they afford the exact
// error of every candidate position up to a bound on the work (beyond it, FLANN's widened
// shortlist; docs/synthesis.md, What it does, 5); the others query the shape's FLANN index
// (or, with BruteForce, search exhaustively too).
Shortlist Synthesizer::shortlist(const PatchSite& site, const std::vector<Constraint>& cons,
                                 const ContinuationFilter& excluded, bool closing,
                                 PatchOutcome& r) {
    Shortlist list;
    const std::size_t positions =
        ex_.wraps ? std::size_t(ex_.width) * ex_.height
                  : std::size_t(ex_.width - site.pw + 1) * std::size_t(ex_.height - site.ph + 1);
    const bool exhaustive = closing && opt_.closing_exhaustive &&
                            positions * cons.size() <= tune_.exhaustive_work;
    if (opt_.search == CandidateSearch::BruteForce || exhaustive) {
        candidate_positions(ex_, site.pw, site.ph, list.u, list.v);
        list.choices = brute_force(cons, list.u, list.v, excluded);
    } else {
        list.shape = &shape_index(site.key);
        const int widen = closing ? (opt_.closing_exhaustive ? tune_.closing_widen_exhaustive
                                                             : tune_.closing_widen_flann)
                                  : 1;
        list.choices = flann_candidates(*list.shape, cons, site.x0, site.y0, excluded, widen);
        if (opt_.measure_recall) check_recall(*list.shape, cons, excluded, list.choices, r);
    }
    std::sort(list.choices.begin(), list.choices.end());
    return list;
}

// Takes the shortlist; gives the chosen position and its cut. The best few by overlap error
// are re-ranked by the cost of their boundary cut (what the seam will show, not the error the
// cut will hide) and one is drawn among those within the tolerance of the cheapest. A closing
// patch has the hardest match to make: it compares many more cuts and takes the cheapest.
Placement Synthesizer::choose_by_cut(const PatchSite& site, const Shortlist& list, bool closing,
                                     std::mt19937_64& rng) const {
    const std::vector<Choice>& choices = list.choices;
    const double tol = closing ? 0.0 : double(tune_.tolerance);
    const std::size_t n_cut = std::min<std::size_t>(
        choices.size(),
        static_cast<std::size_t>(
            std::max(1, closing ? opt_.closing_cut_candidates : tune_.cut_candidates)));
    if (n_cut == 0) throw std::logic_error("synthesis: no candidate patch");
    std::vector<Cut> cuts(n_cut);
    const auto placed_here = placed_features(site.x0, site.y0, site.pw, site.ph);
    parallel_for(n_cut, opt_.threads, 1, [&](std::size_t b, std::size_t en) {
        for (std::size_t c = b; c < en; ++c)
            cuts[c] = boundary_cut(site.key, placed_here, list.u_of(choices[c].candidate),
                                   list.v_of(choices[c].candidate));
    });
    std::vector<Choice> by_cut(n_cut);
    for (std::size_t c = 0; c < n_cut; ++c) by_cut[c] = {cuts[c].cost, static_cast<std::uint32_t>(c)};
    std::sort(by_cut.begin(), by_cut.end());
    const double threshold = by_cut[0].cost * (1.0 + tol);
    std::size_t near = 1;
    while (near < by_cut.size() && by_cut[near].cost <= threshold) ++near;
    const std::size_t pick = by_cut[rng() % near].candidate;
    Placement p;
    p.u = list.u_of(choices[pick].candidate);
    p.v = list.v_of(choices[pick].candidate);
    p.overlap_cost = choices[pick].cost;
    p.cut = std::move(cuts[pick]);
    return p;
}

// Records the patch's source and writes its texels into the output: every texel not yet
// written, and those the cut does not keep.
void Synthesizer::write_patch(const PatchSite& site, const Overlap& overlap, const Placement& p) {
    placed_u_[site.index] = p.u;
    placed_v_[site.index] = p.v;
    const auto& keep = p.cut.keep;
    for (int dy = 0; dy < site.ph; ++dy)
        for (int dx = 0; dx < site.pw; ++dx) {
            const std::size_t l = static_cast<std::size_t>(dy) * site.pw + dx;
            if (overlap.written[l] && keep[l]) continue;
            const int sx = ex_.wrap_x(p.u + dx), sy = ex_.wrap_y(p.v + dy);
            src_[static_cast<std::size_t>(out_y(site.y0 + dy)) * opt_.width + out_x(site.x0 + dx)] =
                sy * ex_.width + sx;
        }
}

}  // namespace lvst::synth::detail
