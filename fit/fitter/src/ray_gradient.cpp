#include <lvst/fit/ray_gradient.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

namespace lvst::fit {

namespace {

// Adds g times the bilinear weights of footprint f to the four texels of a plane.
inline void add_bilinear(float* plane, const BilinearFootprint& f, float g) {
    const float gy1 = g * f.fy, gy0 = g - gy1;
    plane[f.i00] += gy0 - gy0 * f.fx;
    plane[f.i10] += gy0 * f.fx;
    plane[f.i01] += gy1 - gy1 * f.fx;
    plane[f.i11] += gy1 * f.fx;
}

// d sample_plane(plane, f) / d position, inside the footprint's texels (sample_plane's nested
// lerps differentiated). A clamped footprint's repeated texels give 0 across the edge, as the
// clamp does.
inline glm::vec2 bilinear_slope(const float* plane, const BilinearFootprint& f) {
    const float a = plane[f.i00], b = plane[f.i10], c = plane[f.i01], d = plane[f.i11];
    const float top_dx = b - a, bottom_dx = d - c;
    const float top = a + f.fx * top_dx, bottom = c + f.fx * bottom_dx;
    return {top_dx + f.fy * (bottom_dx - top_dx), bottom - top};
}

}  // namespace

ParameterLayout::ParameterLayout(const Material& m)
    : offsets_(static_cast<std::size_t>(m.layer_count()) * kChannelCount, npos) {
    for (int n = 0; n < m.layer_count(); ++n)
        for (int c = 0; c < m.channels(); ++c) {
            offsets_[static_cast<std::size_t>(n) * kChannelCount + c] = planes_size_;
            planes_size_ += m.layers[n].texel_count();
        }
    size_ = planes_size_ + kReadingConstantCount + static_cast<std::size_t>(m.layer_count());
}

void gather_parameters(const Material& m, const ParameterLayout& layout, std::span<float> out) {
    assert(out.size() == layout.size());
    for (int n = 0; n < m.layer_count(); ++n)
        for (int c = 0; c < m.channels(); ++c) {
            const auto plane = m.layers[n].plane(static_cast<Channel>(c));
            std::copy(plane.begin(), plane.end(),
                      out.begin() + static_cast<std::ptrdiff_t>(layout.offset(n, Channel(c))));
        }
    out[layout.offset(ReadingConstant::PhaseWeight)] = m.phase_weight;
    out[layout.offset(ReadingConstant::SlopeVariance)] = m.slope_variance;
    out[layout.offset(ReadingConstant::ShadowCorrelation)] = m.shadow_correlation;
    for (int n = 0; n < m.layer_count(); ++n) out[layout.height_offset(n)] = m.layers[n].height;
}

void scatter_parameters(std::span<const float> in, const ParameterLayout& layout, Material& m) {
    assert(in.size() == layout.size());
    for (int n = 0; n < m.layer_count(); ++n)
        for (int c = 0; c < m.channels(); ++c) {
            const auto plane = m.layers[n].plane(static_cast<Channel>(c));
            const auto from = in.begin() + static_cast<std::ptrdiff_t>(layout.offset(n, Channel(c)));
            std::copy(from, from + static_cast<std::ptrdiff_t>(plane.size()), plane.begin());
        }
    m.phase_weight = in[layout.offset(ReadingConstant::PhaseWeight)];
    m.slope_variance = in[layout.offset(ReadingConstant::SlopeVariance)];
    m.shadow_correlation = in[layout.offset(ReadingConstant::ShadowCorrelation)];
    for (int n = 0; n < m.layer_count(); ++n) m.layers[n].height = in[layout.height_offset(n)];
}

glm::vec3 record_ray(const Material& m, const RayGeometry& g, const EvalOptions& options,
                     glm::vec2 p, RayTape& tape, bool reading, bool heights) {
    assert(options.ambient == glm::vec3(0.f));
    const bool wrap = m.tileable;
    const bool slab = m.transmittance == Transmittance::Slab;
    const bool correlated = m.shadow_correlation > 0.f;
    const float inv_correlation = correlated ? 1.f / m.shadow_correlation : 0.f;
    const int layer_count = m.layer_count();
    tape.layers.resize(static_cast<std::size_t>(layer_count));
    tape.shadows.clear();
    tape.reading = reading;
    tape.heights = heights;
    tape.view_shift = g.view_shift;
    tape.light_shift = g.light_shift;
    glm::vec3 radiance{0.f};
    float transmittance = 1.f;
    int opaque_seen = 0;  // layers passed with b_n = 0
    int evaluated = 0;
    for (int n = 0; n < layer_count; ++n) {
        RayTape::LayerRecord& r = tape.layers[static_cast<std::size_t>(n)];
        const Layer& layer = m.layers[n];
        const glm::vec2 q = p + layer.height * g.view_shift;
        r.footprint = bilinear_footprint(layer.extent, wrap, q);
        r.params = sample_layer(layer, m.brdf, r.footprint);
        r.first_shadow = tape.shadows.size();
        float light = options.incident_radiance;
        r.shadow_count = options.shadows ? static_cast<std::size_t>(n) : 0;
        if (options.shadows) {
            for (int above = 0; above < n; ++above) {
                const Layer& occluder = m.layers[above];
                const float dh = occluder.height - layer.height;
                RayTape::ShadowRecord s;
                s.footprint = bilinear_footprint(occluder.extent, wrap, q + dh * g.light_shift);
                const float a =
                    sample_plane(occluder.planes[static_cast<int>(Channel::A)].data(), s.footprint);
                float factor = a;
                s.slope = 1.f;
                if (slab) {
                    factor = slab_transmittance(a, g.light_exponent);
                    s.slope = slab_transmittance_derivative(a, g.light_exponent, kSlabDerivativeFloor);
                }
                if (correlated) {
                    // As evaluate_ray(): 1 - (1 - rho)(1 - factor) for rho > 0.
                    const float rho = 1.f - dh * g.shift_gap * inv_correlation;
                    if (rho > 0.f) {
                        // d rho / d r = dh gap / r^2 = (1 - rho) / r.
                        s.correlation_slope = (1.f - factor) * (1.f - rho) * inv_correlation;
                        // d rho / d dh = -gap / r.
                        s.separation_slope = -(1.f - factor) * g.shift_gap * inv_correlation;
                        factor = 1.f - (1.f - rho) * (1.f - factor);
                        s.slope *= 1.f - rho;
                    }
                }
                s.factor = factor;
                s.prefix = light;
                light *= factor;
                tape.shadows.push_back(s);
            }
        }
        // Ll_n is linear in the irradiance Li_n + Ld_n: E_n and its Jacobian at unit irradiance.
        TexelParams unit = r.params;
        unit.ld = 0.f;
        r.unit = layer_reflected_jacobian(m, unit, g, 1.f, r.jacobian, reading ? &r.reading : nullptr);
        r.irradiance = light + r.params.ld;
        r.transmittance = transmittance;
        r.through = slab ? slab_transmittance(r.params.a, g.view_exponent) : r.params.a;
        r.through_slope =
            slab ? slab_transmittance_derivative(r.params.a, g.view_exponent, kSlabDerivativeFloor)
                 : 1.f;
        radiance += (r.irradiance * transmittance) * r.unit;
        transmittance *= r.through;
        ++evaluated;
        if (r.through <= 0.f && ++opaque_seen == 2) break;
    }
    tape.layers.resize(static_cast<std::size_t>(evaluated));
    return radiance;
}

void backpropagate_ray(const Material& m, const RayTape& tape, glm::vec3 d_radiance,
                       const ParameterLayout& layout, float* gradient) {
    const int np = param_count(m.brdf);
    double d_phase = 0.0, d_slope = 0.0, d_correlation = 0.0;
    // d loss / d h_n of the layers the ray read.
    std::vector<double>& d_height = tape.height_scratch;
    if (tape.heights) d_height.assign(tape.layers.size(), 0.0);
    auto plane_of = [&m](int n, Channel c) { return m.layers[n].plane(c).data(); };
    glm::vec3 below{0.f};  // B_n+1: what the layers under n send up to it
    for (int n = static_cast<int>(tape.layers.size()) - 1; n >= 0; --n) {
        const RayTape::LayerRecord& r = tape.layers[static_cast<std::size_t>(n)];
        const glm::vec3 reflected = r.irradiance * r.unit;
        if (r.transmittance > 0.f) {
            const glm::vec3 d_reflected = r.transmittance * d_radiance;
            // Through Ll_n = (Li_n + Ld_n) E_n(theta).
            float d_theta[kMaxParamCount];
            for (int j = 0; j < np; ++j)
                d_theta[j] = r.irradiance * (d_reflected.x * r.jacobian[0][j] +
                                             d_reflected.y * r.jacobian[1][j] +
                                             d_reflected.z * r.jacobian[2][j]);
            for (int j = 0; j < np; ++j)
                add_bilinear(gradient + layout.offset(n, kParamChannels[j]), r.footprint, d_theta[j]);
            const float d_irradiance = glm::dot(d_reflected, r.unit);
            if (tape.reading) {
                d_phase += r.irradiance * glm::dot(d_reflected, r.reading.phase_weight);
                d_slope += r.irradiance * glm::dot(d_reflected, r.reading.slope_variance);
            }
            add_bilinear(gradient + layout.offset(n, Channel::Ld), r.footprint, d_irradiance);
            // Through b_n: dLo/db_n = T_n B_n+1.
            const float d_through = glm::dot(d_reflected, below) * r.through_slope;
            add_bilinear(gradient + layout.offset(n, Channel::A), r.footprint, d_through);
            if (tape.heights) {
                // The view lookup q_n = p + h_n t(wo) carries every parameter read there.
                glm::vec2 d_q = d_irradiance * bilinear_slope(plane_of(n, Channel::Ld), r.footprint) +
                                d_through * bilinear_slope(plane_of(n, Channel::A), r.footprint);
                for (int j = 0; j < np; ++j)
                    d_q += d_theta[j] * bilinear_slope(plane_of(n, kParamChannels[j]), r.footprint);
                d_height[static_cast<std::size_t>(n)] += double(glm::dot(d_q, tape.view_shift));
            }
            // Through the shadows of the layers above: dLi_n/ds_nm = prod_{j != m} s_nj, the
            // recorded prefix times a suffix built from the last occluder back (no division, so
            // an opaque occluder still learns what the light would do through it).
            if (d_irradiance != 0.f) {
                const RayTape::ShadowRecord* s = tape.shadows.data() + r.first_shadow;
                float suffix = 1.f;
                for (std::size_t k = r.shadow_count; k-- > 0;) {
                    const float d_factor = d_irradiance * s[k].prefix * suffix;
                    add_bilinear(gradient + layout.offset(static_cast<int>(k), Channel::A),
                                 s[k].footprint, d_factor * s[k].slope);
                    d_correlation += double(d_factor) * s[k].correlation_slope;
                    if (tape.heights) {
                        // The lookup at q_n + (h_k - h_n) t(wi) = p + h_n (t(wo) - t(wi)) +
                        // h_k t(wi), and the correlation through h_k - h_n.
                        const glm::vec2 d_s =
                            (d_factor * s[k].slope) *
                            bilinear_slope(plane_of(static_cast<int>(k), Channel::A), s[k].footprint);
                        const double d_separation = double(d_factor) * s[k].separation_slope;
                        d_height[static_cast<std::size_t>(n)] +=
                            double(glm::dot(d_s, tape.view_shift - tape.light_shift)) - d_separation;
                        d_height[k] += double(glm::dot(d_s, tape.light_shift)) + d_separation;
                    }
                    suffix *= s[k].factor;
                }
            }
        }
        below = reflected + r.through * below;
    }
    if (tape.heights)
        for (std::size_t n = 0; n < tape.layers.size(); ++n)
            gradient[layout.height_offset(static_cast<int>(n))] += static_cast<float>(d_height[n]);
    if (tape.reading) {
        gradient[layout.offset(ReadingConstant::PhaseWeight)] += static_cast<float>(d_phase);
        gradient[layout.offset(ReadingConstant::SlopeVariance)] += static_cast<float>(d_slope);
        gradient[layout.offset(ReadingConstant::ShadowCorrelation)] += static_cast<float>(d_correlation);
    }
}

}  // namespace lvst::fit
