#include <lvst/runtime/lighting.hpp>

#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

namespace lvst {

namespace {

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool non_negative(glm::vec3 v) { return v.x >= 0.f && v.y >= 0.f && v.z >= 0.f; }

// The per-light parts of one pixel's evaluation: EvalOptions for light k alone.
EvalOptions light_options(const EvalOptions& base, float radiance, bool diffuse_term) {
    EvalOptions o = base;
    o.incident_radiance = radiance;
    o.ambient = glm::vec3(0.f);
    o.environment.reset();
    o.diffuse_term = diffuse_term;
    return o;
}

}  // namespace

std::string lighting_problem(const Lighting& l) {
    if (l.lights.size() > static_cast<std::size_t>(kMaxLights))
        return std::to_string(l.lights.size()) + " lights: at most " + std::to_string(kMaxLights);
    for (std::size_t k = 0; k < l.lights.size(); ++k) {
        const LightSource& s = l.lights[k];
        const std::string which = "light " + std::to_string(k) + ": ";
        if (!finite(s.vector) || !finite(s.radiance)) return which + "not a finite number";
        if (!non_negative(s.radiance)) return which + "negative radiance";
        if (s.kind == LightKind::Directional && glm::dot(s.vector, s.vector) <= 0.f)
            return which + "zero direction";
    }
    if (!finite(l.ambient) || !non_negative(l.ambient)) return "ambient: negative or not finite";
    if (l.environment)
        for (const glm::vec3& c : l.environment->coefficients)
            if (!finite(c)) return "environment: a coefficient is not finite";
    return {};
}

LightIncidence light_incidence(const LightSource& light, glm::vec3 point) {
    LightIncidence r;
    if (light.kind == LightKind::Directional) {
        r.wi = glm::normalize(light.vector);
        r.radiance = light.radiance;
        return r;
    }
    const glm::vec3 d = light.vector - point;
    const float d2 = glm::dot(d, d);
    if (!(d2 > 0.f)) return r;  // at the point itself: no defined direction, no light
    r.wi = d / std::sqrt(d2);
    r.radiance = light.radiance / d2;
    return r;
}

RgbImage render_rectified_lit(const Material& m, glm::vec3 wo, const Lighting& lighting,
                              const EvalOptions& options, const ParallelFor& parallel,
                              ValidityMask* valid) {
    assert(lighting_problem(lighting).empty());
    RgbImage image(m.width, m.height);
    if (valid) valid->assign(image.pixel_count(), 0);
    const glm::vec3 view = glm::normalize(wo);
    // Lights with one direction for every pixel get their geometry once.
    std::vector<std::optional<RayGeometry>> fixed(lighting.lights.size());
    for (std::size_t k = 0; k < lighting.lights.size(); ++k)
        if (lighting.lights[k].kind == LightKind::Directional)
            fixed[k] = make_ray_geometry({glm::normalize(lighting.lights[k].vector), view}, options);
    const LightSource overhead{};
    // Ld and the environment need no light radiance: the key light's direction (overhead
    // without lights, where only the environment's geometry, the view's, matters).
    const LightSource& key = lighting.lights.empty() ? overhead : lighting.lights[0];
    EvalOptions diffuse = light_options(options, 0.f, true);
    EvalOptions environment = light_options(options, 0.f, false);
    environment.ambient = lighting.ambient;
    environment.environment = lighting.environment;
    const bool has_environment = lighting.ambient != glm::vec3(0.f) || lighting.environment;
    run_parallel(parallel, static_cast<std::size_t>(m.height), 4, [&](std::size_t y0,
                                                                      std::size_t y1) {
        for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y)
            for (int x = 0; x < m.width; ++x) {
                const glm::vec2 p(static_cast<float>(x), static_cast<float>(y));
                const glm::vec3 at(p, 0.f);
                auto geometry = [&](std::size_t k, const LightSource& s) {
                    if (k < fixed.size() && fixed[k]) return *fixed[k];
                    return make_ray_geometry({light_incidence(s, at).wi, view}, options);
                };
                glm::vec3 sum(0.f);
                bool ok = true;
                for (std::size_t k = 0; k < lighting.lights.size(); ++k) {
                    const LightSource& s = lighting.lights[k];
                    const LightIncidence in = light_incidence(s, at);
                    // Linear in Li: the light's colour scales the render at Li = 1.
                    const RayResult r =
                        evaluate_ray(m, geometry(k, s), light_options(options, 1.f, false), p);
                    sum += in.radiance * r.radiance;
                    ok = ok && r.valid;
                }
                const RayGeometry g0 = geometry(0, key);
                const RayResult ld = evaluate_ray(m, g0, diffuse, p);
                sum += ld.radiance;
                ok = ok && ld.valid;
                if (has_environment) {
                    const RayResult e = evaluate_ray(m, g0, environment, p);
                    sum += e.radiance;
                    ok = ok && e.valid;
                }
                float* px = image.pixel(x, y);
                px[0] = sum.r;
                px[1] = sum.g;
                px[2] = sum.b;
                if (valid) (*valid)[static_cast<std::size_t>(y) * m.width + x] = ok;
            }
    });
    return image;
}

}  // namespace lvst
