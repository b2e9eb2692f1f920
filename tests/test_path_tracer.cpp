// The GPU texture-space path tracer (gi/gpu_path_tracer) against closed forms
// and against the independent Embree reference on the same texels.
#include "engine/atlas.h"
#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "engine/mesh_builder.h"
#include "engine/light_spec.h"
#include "engine/scene_loader.h"
#include "gi/gpu_path_tracer.h"
#include "gi/reference_tracer.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>

using namespace lc;

namespace {

using test::atlased;

double luminance(glm::dvec3 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

struct Agreement {
    double gpu_mean = 0.0, ref_mean = 0.0, se_mean = 0.0;   // mean luminance over common texels, SE of their difference
    double within3 = 0.0;                                   // fraction of texels within 3 combined SE
    std::size_t texels = 0;
};

Agreement compare(const GpuPathTracer& gpu, const ReferenceResult& ref) {
    Agreement a;
    double se2 = 0.0;
    std::size_t within = 0;
    const std::vector<TexelEstimate> est = gpu.read_estimates();
    for (std::size_t i = 0; i < est.size(); ++i) {
        const glm::ivec2 t = gpu.texel(i);
        if (!ref.valid[std::size_t(t.y) * ref.lightmap.width + t.x] || est[i].buried()) continue;
        const float* p = ref.lightmap.at(t.x, t.y);
        const double yr = luminance(glm::dvec3(p[0], p[1], p[2])), yg = est[i].luminance();
        const double s2 = double(p[3]) * p[3] + double(est[i].std_error()) * est[i].std_error();
        a.gpu_mean += yg;
        a.ref_mean += yr;
        se2 += s2;
        within += std::abs(yg - yr) <= 3.0 * std::sqrt(s2);
        ++a.texels;
    }
    if (!a.texels) return a;
    const double n = double(a.texels);
    a.gpu_mean /= n;
    a.ref_mean /= n;
    a.se_mean = std::sqrt(se2) / n;
    a.within3 = within / n;
    return a;
}

}  // namespace

TEST_CASE("gpu path tracer: furnace box gives Le / (1 - albedo)", "[pathtracer]") {
    test::gl_context();
    const float rho = 0.5f;
    const glm::vec3 le(0.2f, 0.3f, 0.4f);
    const Scene scene = test::furnace_box(rho, le);
    LightSet lights(64);
    PathTracerOptions o;
    o.max_bounces = 200;
    GpuPathTracer tracer(scene, 32, o);
    REQUIRE(tracer.texel_count() > 200);
    tracer.trace_all(lights, 128);
    const glm::dvec3 expected = glm::dvec3(le) / (1.0 - rho);
    const double expected_y = luminance(expected);
    glm::dvec3 sum(0.0);
    double se2 = 0.0;
    std::size_t within3 = 0, buried = 0;
    const std::vector<TexelEstimate> est = tracer.read_estimates();
    for (const TexelEstimate& e : est) {
        CHECK(e.paths == 128.0f);
        buried += e.buried();
        sum += glm::dvec3(e.mean());
        se2 += double(e.std_error()) * e.std_error();
        within3 += std::abs(e.luminance() - expected_y) <= 3.0 * e.std_error();
    }
    const double n = double(est.size());
    const glm::dvec3 mean = sum / n;
    const double se_mean = std::sqrt(se2) / n;
    std::cout << "gpu furnace: expected " << expected_y << ", mean " << luminance(mean) << " (SE of the mean " << se_mean
              << "), texels within 3 SE " << within3 / n << "\n";
    CHECK(buried == 0);
    CHECK(se_mean > 0.0);
    CHECK(std::abs(luminance(mean) - expected_y) < 4.0 * se_mean);
    for (int c = 0; c < 3; ++c) CHECK(mean[c] == Approx(expected[c]).epsilon(0.02));
    CHECK(within3 / n > 0.95);
}

TEST_CASE("gpu path tracer: agrees with the Embree reference on the Cornell box, texel by texel", "[pathtracer]") {
    test::gl_context();
    Scene scene = atlased(make_builtin_scene("cornell"), 32);
    LightSet lights(256);
    GpuScene gpu_scene(scene);
    lights.update(gpu_scene, scene.lights);
    const int kPaths = 256;
    GpuPathTracer tracer(scene, 32);
    tracer.trace_all(lights, kPaths);
    ReferenceOptions ro;
    ro.lightmap = 32;
    ro.spp = kPaths;
    ro.seed = 3;
    const ReferenceResult ref = trace_reference(scene, ro);
    const Agreement a = compare(tracer, ref);
    std::cout << "gpu vs embree, cornell 32^2 at 256 paths: mean " << a.gpu_mean << " vs " << a.ref_mean << " (SE of the difference "
              << a.se_mean << "), texels within 3 combined SE " << a.within3 << " of " << a.texels << "\n";
    REQUIRE(a.texels > 300);
    CHECK(std::abs(a.gpu_mean - a.ref_mean) < 4.0 * a.se_mean);
    CHECK(a.within3 > 0.95);
}


// Not part of ./scripts/test (the suite needs no ../shared): run by hand with
// LIGHTCAST_SHARED_SCENES=../shared/scenes ./build/bin/lc_tests "[pathtracer-shared]"
// (docs/refinement.md has the result).
namespace {

// The GPU tracer against Embree on a scene of ../shared/scenes (LIGHTCAST_SHARED_SCENES).
void check_shared_scene_agreement(const std::string& file, const std::string& light, int resolution, int paths) {
    const char* dir = std::getenv("LIGHTCAST_SHARED_SCENES");
    if (!dir) {
        WARN("LIGHTCAST_SHARED_SCENES is not set: skipped");
        return;
    }
    test::gl_context();
    Scene scene = load_scene(std::string(dir) + "/" + file);
    if (!light.empty()) scene.lights.push_back(parse_light_spec(light));
    scene = atlased(scene, resolution);
    LightSet lights(1024);
    GpuScene gpu_scene(scene);
    lights.update(gpu_scene, scene.lights);
    GpuPathTracer tracer(scene, resolution);
    tracer.trace_all(lights, paths);
    ReferenceOptions ro;
    ro.lightmap = resolution;
    ro.spp = paths;
    ro.seed = 3;
    const ReferenceResult ref = trace_reference(scene, ro);
    const Agreement a = compare(tracer, ref);
    std::cout << "gpu vs embree, " << file << " " << resolution << "^2 at " << paths << " paths: mean " << a.gpu_mean << " vs "
              << a.ref_mean << " (SE of the difference " << a.se_mean << "), texels within 3 combined SE " << a.within3 << " of "
              << a.texels << ", truncated paths " << tracer.truncated_paths() << " of " << tracer.paths_dispatched() << "\n";
    REQUIRE(a.texels > 300);
    CHECK(std::abs(a.gpu_mean - a.ref_mean) < 4.0 * a.se_mean);
    CHECK(a.within3 > 0.95);
}

}  // namespace

namespace {

// The gradient u of the fit at floor point p (normal +y): E[Y (w - 2n/3)] and
// E[Y] over cosine-distributed w by a k x k midpoint rule.
glm::dvec3 one_wall_gradient(glm::vec3 p, int k = 512) {
    const glm::dvec3 n(0, 1, 0);
    glm::dvec3 moment(0.0);
    double mean = 0.0;
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            const double u1 = (i + 0.5) / k, u2 = (j + 0.5) / k;
            const double r = std::sqrt(u1), phi = 2.0 * M_PI * u2;
            const glm::dvec3 w(r * std::cos(phi), std::sqrt(1.0 - u1), r * std::sin(phi));
            if (w.x <= 0.0) continue;
            const double t = (0.99 - p.x) / w.x;
            const double y = p.y + t * w.y, z = p.z + t * w.z;
            if (y < 0.0 || y > 2.0 || z < -1.0 || z > 1.0) continue;
            moment += w - (2.0 / 3.0) * n;
            mean += 1.0;
        }
    // The luminance Le cancels in the ratio; Cov^-1 = diag(4, 18, 4) here.
    return mean > 0.0 ? glm::dvec3(4.0 * moment.x, 18.0 * moment.y, 4.0 * moment.z) / mean : glm::dvec3(0.0);
}

struct GradientAgreement {
    glm::dvec3 mean_truth{0.0}, mean_difference{0.0}, se{0.0};
    double squared_error = 0.0, predicted = 0.0;   // mean |u - truth|^2, and the paths' own variance / n
    std::size_t texels = 0;
};

// Over floor texels away from the walls: path gradients (per texel, from
// `gradient_of(i)`: u and its variance over the paths taken) against the quadrature.
template <class GradientOf>
GradientAgreement compare_gradients(const std::vector<ReferenceTexel>& texels, GradientOf gradient_of) {
    GradientAgreement a;
    glm::dvec3 sum_d2(0.0);
    for (std::size_t i = 0; i < texels.size(); ++i) {
        const ReferenceTexel& t = texels[i];
        if (t.normal.y < 0.99f || std::abs(t.position.x) > 0.7f || std::abs(t.position.z) > 0.7f) continue;
        const glm::dvec3 truth = one_wall_gradient(t.position);
        const auto [u, variance] = gradient_of(i);
        const glm::dvec3 d = glm::dvec3(u) - truth;
        a.squared_error += glm::dot(d, d);
        a.predicted += variance;
        a.mean_truth += truth;
        a.mean_difference += d;
        sum_d2 += d * d;
        ++a.texels;
    }
    if (a.texels < 2) return a;
    const double n = double(a.texels);
    a.mean_truth /= n;
    a.mean_difference /= n;
    a.squared_error /= n;
    a.predicted /= n;
    a.se = glm::sqrt(glm::max(sum_d2 / n - a.mean_difference * a.mean_difference, glm::dvec3(0.0)) / (n - 1.0));
    return a;
}

void check_gradients(const GradientAgreement& a, const char* who) {
    std::cout << who << ": one-wall box, " << a.texels << " floor texels: true gradient " << a.mean_truth.x << " "
              << a.mean_truth.y << " " << a.mean_truth.z << ", mean difference " << a.mean_difference.x << " "
              << a.mean_difference.y << " " << a.mean_difference.z << " (SE " << a.se.x << " " << a.se.y << " " << a.se.z
              << "); squared error " << a.squared_error << " against the paths' own variance " << a.predicted << "\n";
    REQUIRE(a.texels > 30);
    // The light comes from +x and from below the horizon's height: the field
    // has a real gradient, which a wrong attribution of the next-event part
    // (to the path's first direction) shrinks by its share.
    CHECK(a.mean_truth.x > 1.0);
    for (int c = 0; c < 3; ++c) CHECK(std::abs(a.mean_difference[c]) < 4.0 * a.se[c] + 0.02);
}

}  // namespace

TEST_CASE("path tracers: directional specular's gradient from paths matches the quadrature", "[pathtracer][directional]") {
    test::gl_context();
    const Scene scene = test::one_wall_lit_box({1.0f, 1.0f, 1.0f});
    const std::vector<ReferenceTexel> texels = reference_texels(scene, 32);
    SECTION("embree (the refinement's cpu engine)") {
        TexelPathSampler sampler(scene, 32);
        std::vector<TexelPathSampler::Sums> sums(sampler.texel_count());
        const GradientAgreement a = compare_gradients(texels,
                                          [&](std::size_t i) {
                                              sampler.add_paths(i, 1024, sums[i]);
                                              TexelEstimate e;
                                              e.paths = sums[i].paths;
                                              e.sum_y = sums[i].sum_y;
                                              e.y_dir = sums[i].y_dir;
                                              e.y_dir_norm2 = sums[i].y_dir_norm2;
                                              return std::pair(directional_gradient(e.y_dir, e.sum_y, texels[i].normal),
                                                               e.gradient_variance(texels[i].normal) / e.paths);
                                          });
        check_gradients(a, "embree");
        // Stratified first directions: the per-path variance overstates the error (docs/refinement.md).
        CHECK(a.squared_error < 1.2 * a.predicted);
    }
    SECTION("gpu") {
        LightSet lights(64);
        GpuPathTracer tracer(scene, 32);
        REQUIRE(tracer.texel_count() == texels.size());
        tracer.trace_all(lights, 256);
        const std::vector<TexelEstimate> est = tracer.read_estimates();
        const GradientAgreement a =
            compare_gradients(texels, [&](std::size_t i) {
                return std::pair(directional_gradient(est[i].y_dir, est[i].sum_y, texels[i].normal),
                                 est[i].gradient_variance(texels[i].normal) / est[i].paths);
            });
        check_gradients(a, "gpu");
        // Independent paths: the per-path variance predicts the error (what the blend's weight rests on).
        CHECK(a.squared_error == Approx(a.predicted).epsilon(0.35));
    }
}

TEST_CASE("gpu path tracer: agrees with the Embree reference on Sponza, texel by texel", "[.][pathtracer-shared]") {
    check_shared_scene_agreement("sponza/sponza.gltf", "directional dir=0.2,-1,0.3 intensity=4", 256, 64);
}

// The shared Cornell box, lit by its emissive quad alone: the emitter NEE on a glTF of another origin.
TEST_CASE("gpu path tracer: agrees with the Embree reference on the shared Cornell box", "[.][pathtracer-shared]") {
    check_shared_scene_agreement("cornell-box/CornellBox-Original.gltf", "", 64, 256);
}
