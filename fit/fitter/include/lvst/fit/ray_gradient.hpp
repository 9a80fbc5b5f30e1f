#pragma once
// Reverse-mode derivatives of the model's one evaluation, evaluate_ray() (docs/model.md,
// Rendering), with respect to every stored parameter of a material: what the joint refinement
// (joint_refine.hpp) descends on.
//
// record_ray() runs the forward pass with the runtime's own pieces (bilinear_footprint(),
// sample_layer(), layer_reflected() through its Jacobian in fit_gradient.hpp) and keeps what the
// backward pass needs; backpropagate_ray() then adds d(loss)/d(parameter) for every texel the ray
// read, given d(loss)/d(radiance). With
//   Lo = B_0,  B_n = Ll_n + b_n B_n+1  (b_n the layer's transmittance along the view ray),
//   Ll_n = (Li_n + Ld_n) E_n           (E_n: the layer's reflection per unit irradiance),
//   Li_n = prod_{m<n} s_nm             (s_nm: the shadow factor of layer m over layer n),
// the derivatives are dLo/dLl_n = T_n, dLo/db_n = T_n B_n+1 and dLi_n/ds_nm = prod_{j!=m} s_nj,
// all without dividing by a transmittance, so a texel at a = 0 still learns that the layers
// below it would show. tests/fit/test_ray_gradient.cpp checks the radiance against
// evaluate_ray() and every derivative against central finite differences of it.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/fit/fit_gradient.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/sampling.hpp>

namespace lvst::fit {

// The material-wide constants of the reading (Material::phase_weight, slope_variance,
// shadow_correlation) as parameters of the flat vector.
enum class ReadingConstant { PhaseWeight, SlopeVariance, ShadowCorrelation };
inline constexpr int kReadingConstantCount = 3;

// Where each (layer, channel) plane of a material lives in one flat vector (the refinement's
// parameters, gradients and optimiser state): layer 0 first, the model's channels in the order
// of lvst::Channel, each plane its layer's extent, row-major; then the reading's three
// constants; then the layers' heights, layer 0 first.
class ParameterLayout {
public:
    explicit ParameterLayout(const Material& m);
    std::size_t offset(ReadingConstant c) const { return planes_size_ + static_cast<std::size_t>(c); }
    std::size_t height_offset(int layer) const {
        return planes_size_ + kReadingConstantCount + static_cast<std::size_t>(layer);
    }
    std::size_t planes_size() const { return planes_size_; }
    // The first element of the plane, or npos for a channel the model does not store.
    std::size_t offset(int layer, Channel c) const {
        return offsets_[static_cast<std::size_t>(layer) * kChannelCount + static_cast<int>(c)];
    }
    std::size_t size() const { return size_; }
    static constexpr std::size_t npos = static_cast<std::size_t>(-1);

private:
    std::vector<std::size_t> offsets_;
    std::size_t planes_size_ = 0;
    std::size_t size_ = 0;
};

// Copies between a material's planes and a flat vector laid out by `layout`.
void gather_parameters(const Material& m, const ParameterLayout& layout, std::span<float> out);
void scatter_parameters(std::span<const float> in, const ParameterLayout& layout, Material& m);

// What the backward pass of one ray needs from its forward pass. Reused from ray to ray (its
// vectors keep their capacity).
struct RayTape {
    struct LayerRecord {
        BilinearFootprint footprint{};
        TexelParams params;      // layer n at its view lookup q_n
        glm::vec3 unit{0.f};     // E_n: Ll_n per unit irradiance
        ReadingDerivatives reading;  // d E_n / d (phase weight, slope variance), when asked
        float irradiance = 0.f;  // Li_n + Ld_n
        float through = 1.f;     // b_n
        float through_slope = 1.f;  // d b_n / d a_n (slab: a floored derivative, see below)
        float transmittance = 1.f;  // T_n = prod_{m<n} b_m
        std::size_t first_shadow = 0;  // this layer's entries in `shadows`: one per m < n, or
        std::size_t shadow_count = 0;  // none when the evaluation has no shadows
        std::array<std::array<float, kMaxParamCount>, 3> jacobian{};  // d E_n / d theta
    };
    struct ShadowRecord {
        BilinearFootprint footprint{};
        float factor = 1.f;  // s_nm
        float slope = 1.f;   // d s_nm / d a_m (at the lookup)
        float prefix = 1.f;  // Li prod_{j<m} s_nj
        float correlation_slope = 0.f;  // d s_nm / d (shadow correlation length)
        float separation_slope = 0.f;   // d s_nm / d (h_m - h_n) through the correlation
    };
    bool reading = false;  // the reading's derivatives were recorded
    bool heights = false;  // the heights' derivatives are wanted
    glm::vec2 view_shift{0.f}, light_shift{0.f};  // t(wo), t(wi) of the ray's geometry
    std::vector<LayerRecord> layers;  // the layers the forward pass evaluated, top first
    std::vector<ShadowRecord> shadows;
    // The backward pass's sums of the heights' derivatives: scratch kept here for its capacity.
    mutable std::vector<double> height_scratch;
};

// The radiance of the ray through window position p, as evaluate_ray(m, g, options, p) computes
// it (to float rounding), recorded into `tape`. The forward pass goes on below the first point
// where the view transmittance reaches 0, down to the next layer opaque there (the derivative of
// the first needs what the layers below send). options.ambient must be 0 (BTF samples). With
// `reading`, the derivatives with respect to the reading's constants are recorded too (the
// correlation length's only where it is > 0: at 0, the paper's independent lookups, its
// derivative is 0). With `heights`, the backward pass also gives the derivatives with respect to
// the layers' heights: every lookup moves with them (q_n = p + h_n t(wo), the shadow lookups by
// (h_m - h_n) t(wi)), through the bilinear interpolation's slope within the footprint's texels.
glm::vec3 record_ray(const Material& m, const RayGeometry& g, const EvalOptions& options,
                     glm::vec2 p, RayTape& tape, bool reading = false, bool heights = false);

// Adds d(loss)/d(parameter) = sum_c d_radiance[c] d Lo_c / d(parameter) to `gradient` (laid out
// by `layout`) for every parameter the recorded ray read. A slab's d(a^s)/da is taken at a >=
// kSlabDerivativeFloor, as the fitter's EKF does, so that a texel driven to a = 0 can leave it.
void backpropagate_ray(const Material& m, const RayTape& tape, glm::vec3 d_radiance,
                       const ParameterLayout& layout, float* gradient);

}  // namespace lvst::fit
