// The patch grid along one output axis (see AxisLayout in synthesizer.hpp).
#include <algorithm>
#include <string>

#include <lvst/runtime/error.hpp>

#include "synthesizer.hpp"

namespace lvst::synth::detail {

AxisLayout layout_axis(int extent, int patch, int overlap, bool wrap) {
    AxisLayout a;
    a.overlap = overlap;
    const int step = patch - overlap;
    if (!wrap && extent <= patch) {
        a.start = {0};
        a.size = {extent};
        return a;
    }
    const int span = wrap ? extent : extent - overlap;
    int n = (span + step - 1) / step;
    if (wrap) {
        n = std::max(n, 2);
        // Steps must exceed the overlap so that only neighbouring patches overlap.
        const int min_step = extent / n;
        if (min_step <= a.overlap) a.overlap = min_step - 1;
        if (a.overlap < 1)
            throw InputError("synthesis: a tileable output of " + std::to_string(extent) +
                             " texels is too small (at least 4 per side)");
    }
    std::vector<int> bounds(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k)
        bounds[static_cast<std::size_t>(k)] =
            static_cast<int>((static_cast<long long>(k) * span + n / 2) / n);
    for (int k = 0; k < n; ++k) {
        a.start.push_back(bounds[static_cast<std::size_t>(k)]);
        a.size.push_back(bounds[static_cast<std::size_t>(k) + 1] - bounds[static_cast<std::size_t>(k)] +
                         a.overlap);
    }
    return a;
}

}  // namespace lvst::synth::detail
