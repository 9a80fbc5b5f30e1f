#include <lvst/fit/texel_fill.hpp>

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include <lvst/runtime/error.hpp>

namespace lvst::fit {

void push_pull_fill(std::span<float> plane, std::span<const float> confidence, int width,
                    int height) {
    const std::size_t texels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    if (width <= 0 || height <= 0 || plane.size() != texels || confidence.size() != texels)
        throw InputError("push_pull_fill", "plane and confidence must both hold width x height");

    // Level 0: the confidence and the confidence-weighted values.
    cv::Mat weight(height, width, CV_32F), weighted(height, width, CV_32F);
    bool any = false;
    for (std::size_t t = 0; t < texels; ++t) {
        const float w = std::clamp(confidence[t], 0.f, 1.f);
        weight.ptr<float>()[t] = w;
        weighted.ptr<float>()[t] = w * plane[t];
        any = any || w > 0.f;
    }
    if (!any) return;

    // Push: halve until the coarsest level is a few texels. pyrDown's Gaussian weights the
    // values and the confidences alike, so their ratio is a normalised convolution.
    std::vector<cv::Mat> weights{weight}, values{weighted};
    while (std::max(weights.back().cols, weights.back().rows) > 2) {
        cv::Mat w, v;
        cv::pyrDown(weights.back(), w);
        cv::pyrDown(values.back(), v);
        weights.push_back(w);
        values.push_back(v);
    }

    // Pull: from the coarsest level down, a texel keeps its own average in proportion to the
    // confidence behind it and takes the coarser level's for the rest. A level's confidence
    // is a local fraction of confident texels; half of them is enough to trust the average.
    constexpr float kTrusted = 0.5f;
    cv::Mat pulled;
    for (std::size_t l = weights.size(); l-- > 0;) {
        const cv::Mat& w = weights[l];
        const cv::Mat& v = values[l];
        cv::Mat coarse;
        if (!pulled.empty()) cv::pyrUp(pulled, coarse, w.size());
        cv::Mat out(w.size(), CV_32F);
        for (int y = 0; y < w.rows; ++y)
            for (int x = 0; x < w.cols; ++x) {
                const float wl = w.at<float>(y, x);
                const float own = wl > 0.f ? v.at<float>(y, x) / wl : 0.f;
                const float keep = l == 0 ? wl : std::min(1.f, wl / kTrusted);
                const float below = coarse.empty() ? own : coarse.at<float>(y, x);
                out.at<float>(y, x) = keep * own + (1.f - keep) * below;
            }
        pulled = out;
    }
    for (std::size_t t = 0; t < texels; ++t) plane[t] = pulled.ptr<float>()[t];
}

}  // namespace lvst::fit
