// Progressive refinement (gi/lightmap_refiner) on its own and in the render
// server's loop: adaptive stop, visible texels first, reset on a light
// change, no pop when the first noisy paths arrive, convergence to the
// Embree reference, and no frames once converged.
#include "apps/common/render_server.h"
#include "engine/scene_loader.h"
#include "gi/lightmap_refiner.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <thread>
#include <iostream>

using namespace lc;

namespace {

constexpr int kLightmap = 32;

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

std::unique_ptr<test::BakedScene> cornell() {
    return test::bake_scene(make_builtin_scene("cornell"), test::bake_options(kLightmap, 32, glm::vec3(0.0f, 1.0f, 3.0f)));
}

RefineOptions quick_options(RefineEngine engine = RefineEngine::Gpu) {
    RefineOptions o;
    o.engine = engine;
    o.target_rel_se = 0.1;   // converges in seconds at 32^2 on llvmpipe
    o.min_paths = 16;
    o.max_paths = 4096;
    return o;
}

// An in-process server (no network) at the tests' size, refining with `engine`.
RenderServerOptions server_options(RefineEngine engine) {
    RenderServerOptions o;
    o.listen = false;
    o.bake.lightmap = kLightmap;
    o.bake.voxels = 32;
    o.refine = true;
    o.refine_options = quick_options(engine);
    return o;
}

// Paths for every open texel until none is left (bounded).
int refine_to_convergence(LightmapRefiner& r, const LightSet& lights) {
    for (int i = 0; i < 400; ++i)
        if (r.refine_paths(lights, 1u << 20).converged) return i;
    return -1;
}

// Mean luminance of `img` over the refiner's texels, and the relative RMS change between two images there.
double mean_over_texels(const LightmapRefiner& r, const FloatImage& img) {
    double sum = 0.0;
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) sum += luminance(img.at(r.tracer().texel(i).x, r.tracer().texel(i).y));
    return sum / double(std::max<std::size_t>(r.tracer().texel_count(), 1));
}

double relative_rms_change(const LightmapRefiner& r, const FloatImage& a, const FloatImage& b) {
    double d2 = 0.0;
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) {
        const glm::ivec2 t = r.tracer().texel(i);
        const double d = luminance(a.at(t.x, t.y)) - luminance(b.at(t.x, t.y));
        d2 += d * d;
    }
    return std::sqrt(d2 / double(std::max<std::size_t>(r.tracer().texel_count(), 1))) / mean_over_texels(r, a);
}

}  // namespace

TEST_CASE("refinement: texels stop at their target error and a converged lightmap costs nothing", "[refine]") {
    auto b = cornell();
    LightmapRefiner r(b->scene, kLightmap, quick_options());
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    const int rounds = refine_to_convergence(r, *b->lights);
    REQUIRE(rounds >= 0);
    CHECK(r.converged());
    // Every texel met the target, or was buried, or hit the cap.
    const std::vector<TexelEstimate> est = r.tracer().read_estimates();
    double mean = 0.0;
    for (const TexelEstimate& e : est) mean += e.luminance();
    mean /= double(est.size());
    float fewest = 1e30f, most = 0.0f;
    for (const TexelEstimate& e : est) {
        // The rule: SE (the per-path spread at least the floor) within 0.1 x max(Y, floor).
        const double floor = r.luminance_floor();
        const double se = std::max<double>(e.std_error(), floor / std::sqrt(std::max(e.paths, 1.0f)));
        const bool met = e.paths >= 16.0f && se <= 0.1 * std::max<double>(e.luminance(), floor) * 1.0001;
        CHECK((met || (e.buried() && e.paths >= 64.0f) || e.paths >= 4096.0f));
        if (!e.buried()) {
            fewest = std::min(fewest, e.paths);
            most = std::max(most, e.paths);
        }
    }
    std::cout << "refinement: converged in " << rounds << " rounds, " << r.paths_since_reset() << " paths, per texel "
              << fewest << " to " << most << "\n";
    // Adaptive: noisy texels took more paths than quiet ones.
    CHECK(most > 2.0f * fewest);
    // Nothing more to trace, nothing more to publish.
    const RefineStats again = r.refine(*b->lights, 1000.0);
    CHECK(again.converged);
    CHECK(again.paths == 0);
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    CHECK(r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {}) == 0);
}

TEST_CASE("refinement: visible texels are traced first", "[refine]") {
    auto b = cornell();
    LightmapRefiner r(b->scene, kLightmap, quick_options());
    // A markmap marking the left half of the lightmap as visible.
    Texture mark = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(mark.id(), 1, GL_R8UI, kLightmap, kLightmap);
    std::vector<std::uint8_t> bits(kLightmap * kLightmap, 0);
    for (int y = 0; y < kLightmap; ++y)
        for (int x = 0; x < kLightmap / 2; ++x) bits[std::size_t(y) * kLightmap + x] = kMarkSpecular;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(mark.id(), 0, 0, 0, kLightmap, kLightmap, GL_RED_INTEGER, GL_UNSIGNED_BYTE, bits.data());
    std::size_t visible = 0;
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) visible += r.tracer().texel(i).x < kLightmap / 2;
    REQUIRE(visible > 20);
    REQUIRE(visible < r.tracer().texel_count());
    const RefineStats s = r.refine_paths(*b->lights, visible / 2, mark.id(), true);
    CHECK(s.visible_open == visible);
    CHECK(s.paths == visible / 2);
    const std::vector<TexelEstimate> est = r.tracer().read_estimates();
    std::size_t traced_visible = 0, traced_hidden = 0;
    for (std::size_t i = 0; i < est.size(); ++i) (r.tracer().texel(i).x < kLightmap / 2 ? traced_visible : traced_hidden) += est[i].paths + est[i].dropped > 0.0f;
    CHECK(traced_visible == visible / 2);
    CHECK(traced_hidden == 0);
    // The next call goes on from the visible texels not traced yet (a rotating
    // window over the visible ones), then the rest.
    r.refine_paths(*b->lights, visible + 10, mark.id(), false);
    std::size_t untraced_visible = 0;
    traced_hidden = 0;
    const std::vector<TexelEstimate> est2 = r.tracer().read_estimates();
    for (std::size_t i = 0; i < est2.size(); ++i) {
        const bool traced = est2[i].paths + est2[i].dropped > 0.0f;
        if (r.tracer().texel(i).x < kLightmap / 2) untraced_visible += !traced;
        else traced_hidden += traced;
    }
    CHECK(untraced_visible == 0);
    CHECK(traced_hidden == 10);
}

TEST_CASE("refinement: the first noisy paths do not pop, and the blend is what prevents it", "[refine]") {
    auto b = cornell();
    const auto first_step = [&](bool blend) {
        RefineOptions o = quick_options();
        o.blend = blend;
        LightmapRefiner r(b->scene, kLightmap, o);
        r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
        const FloatImage before = b->baker->read_texture(r.output());
        r.refine_paths(*b->lights, r.tracer().texel_count());   // one path per texel
        r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
        return relative_rms_change(r, before, b->baker->read_texture(r.output()));
    };
    const double with_blend = first_step(true), without = first_step(false);
    std::cout << "refinement: first path per texel moves the published lightmap by " << with_blend
              << " (relative RMS) with the blend, " << without << " without\n";
    // One path per texel has a relative spread of order 1; the blend weighs it
    // as 1 / (1 + 16) of the cone tracer's answer before the error is measured.
    CHECK(with_blend < 0.2);
    CHECK(without > 0.5);
}

TEST_CASE("refinement: after a reset the cone-traced value shows at once; refined, it agrees with Embree", "[refine]") {
    auto b = cornell();
    LightmapRefiner r(b->scene, kLightmap, quick_options());
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    REQUIRE(refine_to_convergence(r, *b->lights) >= 0);
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    const FloatImage vct = b->baker->read_lightmap(), refined = b->baker->read_texture(r.output());
    // Against the Embree reference of the same texels: the refined lightmap is
    // closer than the cone tracer's, and unbiased within its noise.
    ReferenceOptions ro;
    ro.lightmap = kLightmap;
    ro.spp = 1024;
    ro.seed = 5;
    const ReferenceResult ref = trace_reference(b->scene, ro);
    double e_vct = 0.0, e_ref = 0.0, sum_ref = 0.0, sum_out = 0.0, se2 = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) {
        const glm::ivec2 t = r.tracer().texel(i);
        if (!ref.valid[std::size_t(t.y) * kLightmap + t.x]) continue;
        const double y = luminance(ref.lightmap.at(t.x, t.y));
        e_vct += std::pow(luminance(vct.at(t.x, t.y)) - y, 2.0);
        e_ref += std::pow(luminance(refined.at(t.x, t.y)) - y, 2.0);
        sum_ref += y;
        sum_out += luminance(refined.at(t.x, t.y));
        se2 += double(ref.lightmap.at(t.x, t.y)[3]) * ref.lightmap.at(t.x, t.y)[3];
        ++n;
    }
    REQUIRE(n > 300);
    const double mean_ref = sum_ref / n, rmse_vct = std::sqrt(e_vct / n) / mean_ref, rmse_ref = std::sqrt(e_ref / n) / mean_ref;
    std::cout << "refinement: relative RMSE against Embree: cone tracer " << rmse_vct << ", refined " << rmse_ref
              << "; mean ratio " << sum_out / sum_ref << "; measured cone-tracer error " << r.vct_rel_error() << "\n";
    // Converged texels hold their path-traced mean: the error left is their
    // noise (the 0.1 target) and the reference's own.
    const double expected = std::sqrt(0.1 * 0.1 + se2 / n / (mean_ref * mean_ref));
    CHECK(rmse_ref < 1.4 * expected);
    CHECK(rmse_ref < 0.6 * rmse_vct);
    // Unbiased: the mean within about 3 standard errors of the mean (0.1 / sqrt(n) relative).
    CHECK(sum_out / sum_ref == Approx(1.0).epsilon(3.0 * 0.1 / std::sqrt(double(n)) + 0.005));
    // The refiner's own measure of the cone tracer's error is the real one.
    CHECK(r.vct_rel_error() == Approx(rmse_vct).epsilon(0.25));

    // A light change: every estimate is forgotten; the new cone-traced lightmap shows at once.
    b->scene.lights[0].intensity *= 3.0f;
    b->lights->update(*b->gpu, b->scene.lights);
    b->baker->bake();
    r.reset(*b->lights);
    CHECK_FALSE(r.converged());
    CHECK(r.paths_since_reset() == 0);
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    const FloatImage vct2 = b->baker->read_lightmap(), shown = b->baker->read_texture(r.output());
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) {
        const glm::ivec2 t = r.tracer().texel(i);
        if (b->positions.at(t.x, t.y)[3] <= 0.0f) continue;
        for (int c = 0; c < 3; ++c) REQUIRE(shown.at(t.x, t.y)[c] == vct2.at(t.x, t.y)[c]);
    }
    CHECK(mean_over_texels(r, vct2) > 1.05 * mean_over_texels(r, vct));
}

TEST_CASE("refinement in the server: refines, resets on a light edit, and sends nothing once converged", "[refine][server]") {
    test::gl_context();
    RenderServerOptions o = server_options(RefineEngine::Gpu);
    o.fps = 2.0;            // a long period: the budget, not the period, bounds refinement
    o.refine_ms = 400.0;
    const Scene scene = test::atlased(load_scene("builtin:cornell"), kLightmap);   // the server keeps a reference
    RenderServer server(scene, o);
    REQUIRE(server.refiner());
    int frames = 0;
    while (!server.refiner()->converged() && frames < 300) {
        server.frame();
        ++frames;
    }
    REQUIRE(server.refiner()->converged());
    const double paths = double(server.refiner()->paths_since_reset());
    server.frame();
    CHECK(server.last_refine().paths == 0);
    CHECK(server.refiner()->paths_since_reset() == paths);
    std::vector<Light> lights = server.lights();
    lights[0].intensity *= 2.0f;
    server.set_lights(lights);
    server.frame();
    CHECK_FALSE(server.refiner()->converged());
    CHECK(server.refiner()->paths_since_reset() == server.last_refine().paths);
    std::cout << "refinement in the server: converged in " << frames << " frames (" << paths
              << " paths); after a light edit the frame traced " << server.last_refine().paths << " paths\n";
}

TEST_CASE("refinement, CPU engine: background Embree paths converge, publish, stop and reset", "[refine]") {
    auto b = cornell();
    RefineOptions o = quick_options(RefineEngine::Cpu);
    o.cpu_threads = 2;
    LightmapRefiner r(b->scene, kLightmap, o);
    REQUIRE(r.engine() == RefineEngine::Cpu);
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    const auto start = std::chrono::steady_clock::now();
    while (!r.refine(*b->lights, 10.0).converged &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(120))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    REQUIRE(r.converged());
    CHECK(r.refine(*b->lights, 10.0).paths == 0);
    // The same stop rule as the GPU engine: every texel met it.
    for (const TexelEstimate& e : r.tracer().read_estimates())
        CHECK(((e.buried() && e.paths >= 64.0f) || e.paths >= 4096.0f ||
               (e.paths >= 16.0f && std::max<double>(e.std_error(), r.luminance_floor() / std::sqrt(e.paths)) <=
                                        0.1 * std::max<double>(e.luminance(), r.luminance_floor()) * 1.0001)));
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
    ReferenceOptions ro;
    ro.lightmap = kLightmap;
    ro.spp = 1024;
    ro.seed = 9;
    const ReferenceResult ref = trace_reference(b->scene, ro);
    const FloatImage out = b->baker->read_texture(r.output());
    double sum_ref = 0.0, sum_out = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) {
        const glm::ivec2 t = r.tracer().texel(i);
        if (!ref.valid[std::size_t(t.y) * kLightmap + t.x]) continue;
        sum_ref += luminance(ref.lightmap.at(t.x, t.y));
        sum_out += luminance(out.at(t.x, t.y));
        ++n;
    }
    std::cout << "refinement, CPU engine: " << r.paths_since_reset() << " paths, mean ratio " << sum_out / sum_ref << "\n";
    CHECK(sum_out / sum_ref == Approx(1.0).epsilon(3.0 * 0.1 / std::sqrt(double(n)) + 0.005));
    // A reset forgets the worker's sums too.
    r.reset(*b->lights);
    r.refine(*b->lights, 10.0);
    CHECK_FALSE(r.converged());
}

TEST_CASE("refinement: a texel whose paths all found nothing stays open until the floor says enough", "[refine]") {
    auto b = cornell();
    LightmapRefiner r(b->scene, kLightmap, quick_options());
    r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});   // sets the floor
    REQUIRE(r.luminance_floor() > 0.0);
    const std::size_t n = r.tracer().texel_count();
    const auto all_dark = [&](float paths) {
        std::vector<float> sums(4 * n, 0.0f), moments(4 * n, 0.0f), directions(4 * n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) sums[4 * i + 3] = paths;
        r.tracer_for_tests().upload_sums(sums, moments, directions);
    };
    // 16 paths of zero: a sample variance of 0 is no evidence; the texel stays open.
    all_dark(16.0f);
    CHECK(r.refine_paths(*b->lights, 1).open == n);
    // 1 / 0.1^2 = 100 paths of zero: within the target relative to the floor.
    all_dark(101.0f);
    CHECK(r.refine_paths(*b->lights, 1).converged);
}

TEST_CASE("refinement: pooling neighbours' paths lowers the error at few paths per texel, without bias", "[refine]") {
    constexpr int kRes = 64;   // charts wide enough for a 5x5 window
    auto b = test::bake_scene(make_builtin_scene("cornell"), test::bake_options(kRes, 32, glm::vec3(0.0f, 1.0f, 3.0f)));
    ReferenceOptions ro;
    ro.lightmap = kRes;
    ro.spp = 1024;
    ro.seed = 11;
    const ReferenceResult ref = trace_reference(b->scene, ro);
    const auto published = [&](int radius) {
        RefineOptions o = quick_options();
        o.blend = false;   // the paths alone: what pooling does to them
        o.filter_radius = radius;
        LightmapRefiner r(b->scene, kRes, o);
        r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
        for (int k = 0; k < 8; ++k) r.refine_paths(*b->lights, r.tracer().texel_count());   // 8 paths per texel
        r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
        const FloatImage out = b->baker->read_texture(r.output());
        double e2 = 0.0, se2 = 0.0, sum_ref = 0.0, sum_out = 0.0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < r.tracer().texel_count(); ++i) {
            const glm::ivec2 t = r.tracer().texel(i);
            if (!ref.valid[std::size_t(t.y) * kRes + t.x]) continue;
            const double y = luminance(ref.lightmap.at(t.x, t.y));
            e2 += std::pow(luminance(out.at(t.x, t.y)) - y, 2.0);
            se2 += double(ref.lightmap.at(t.x, t.y)[3]) * ref.lightmap.at(t.x, t.y)[3];
            sum_ref += y;
            sum_out += luminance(out.at(t.x, t.y));
            ++n;
        }
        REQUIRE(n > 1000);
        const double mean_ref = sum_ref / double(n);
        return std::pair{std::sqrt(std::max(0.0, e2 - se2) / double(n)) / mean_ref, sum_out / sum_ref};
    };
    const auto [pooled, pooled_mean] = published(2);
    const auto [alone, alone_mean] = published(0);
    std::cout << "refinement: 8 paths per texel at 64^2, relative RMSE against Embree " << alone << " alone, " << pooled
              << " pooled (radius 2); mean ratios " << alone_mean << ", " << pooled_mean << "\n";
    // 25 texels of a window would cut the noise by up to 5x; edges, seams and
    // the agreement test keep some of it. Pooling must not shift the mean.
    CHECK(pooled < 0.6 * alone);
    CHECK(pooled_mean == Approx(alone_mean).epsilon(0.03));
}

TEST_CASE("refinement in the server, CPU engine: paths are published even when no frame has spare time", "[refine][server]") {
    test::gl_context();
    RenderServerOptions o = server_options(RefineEngine::Cpu);
    o.fps = 1000.0;         // a 1 ms period: every frame is over it (a slow GL's light-change fill)
    const Scene scene = test::atlased(load_scene("builtin:cornell"), kLightmap);   // the server keeps a reference
    RenderServer server(scene, o);
    REQUIRE(server.refiner()->engine() == RefineEngine::Cpu);
    const auto start = std::chrono::steady_clock::now();
    std::size_t published = 0;
    while (server.refiner()->paths_since_reset() == 0 && std::chrono::steady_clock::now() - start < std::chrono::seconds(30)) {
        server.frame();
        published += server.last_resolved();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    CHECK(server.refiner()->paths_since_reset() > 0);
    CHECK(published > 0);
}

TEST_CASE("refinement, directional: converged texels publish their paths' gradient, open ones the blend with the cone tracer's", "[refine][directional]") {
    BakeOptions bake = test::bake_options(kLightmap, 32, glm::vec3(0.0f, 1.0f, 3.0f));
    bake.specular = SpecularMode::Directional;
    auto b = test::bake_scene(make_builtin_scene("cornell"), bake);
    REQUIRE(b->baker->direction() != 0);
    const std::vector<ReferenceTexel> texels = reference_texels(b->scene, kLightmap);
    const FloatImage vct = test::read_texture(b->baker->direction(), kLightmap);
    const glm::vec3 moment(0.05f, -0.02f, 0.03f);
    // Even texels: 1000 paths of the same bright luminance (closed); odd ones: 4 paths (open).
    // Every path has the same moment, so any pooling of them has the same gradient.
    const auto upload = [&](LightmapRefiner& r, glm::vec3 moment_per_path) {
        const std::size_t n = r.tracer().texel_count();
        std::vector<float> sums(4 * n), moments(4 * n), directions(4 * n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) {
            const float paths = i % 2 == 0 ? 1000.0f : 4.0f, y = 0.5f;
            for (int c = 0; c < 3; ++c) sums[4 * i + c] = paths * y;
            sums[4 * i + 3] = paths;
            moments[4 * i] = paths * y;
            moments[4 * i + 1] = paths * y * y;
            moments[4 * i + 2] = moments[4 * i + 3] = 0.0f;
            for (int c = 0; c < 3; ++c) directions[4 * i + c] = paths * y * moment_per_path[c];
        }
        r.tracer_for_tests().upload_sums(sums, moments, directions);
    };
    // The published u per texel as the weight of the paths' gradient against the cones' u
    // (NaN where they coincide), and whether it lies on the segment between them.
    struct Published {
        std::size_t closed = 0, open = 0, closed_exact = 0, open_on_segment = 0;
        std::vector<float> open_weights;
    };
    const auto publish = [&](RefineOptions o) {
        LightmapRefiner r(b->scene, kLightmap, o);
        REQUIRE(r.tracer().texel_count() == texels.size());
        upload(r, moment);
        // The first resolve measures the floor and pools the uploaded sums; no direction texture yet.
        r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {});
        CHECK(r.direction_output() == 0);
        CHECK(r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {}, nullptr, b->baker->direction()) > 0);
        REQUIRE(r.direction_output() != 0);
        // The synthetic paths have no scatter, so nothing is measured: the prior weight holds.
        CHECK(r.vct_direction_paths() == o.vct_direction_paths);
        const FloatImage out = test::read_texture(r.direction_output(), kLightmap);
        Published p;
        for (std::size_t i = 0; i < texels.size(); ++i) {
            const glm::ivec2 t = r.tracer().texel(i);
            const glm::vec3 published(out.at(t.x, t.y)[0], out.at(t.x, t.y)[1], out.at(t.x, t.y)[2]);
            const glm::vec3 cones(vct.at(t.x, t.y)[0], vct.at(t.x, t.y)[1], vct.at(t.x, t.y)[2]);
            const glm::vec3 paths = directional_gradient(0.5f * moment, 0.5f, texels[i].normal);
            const float tolerance = 2e-3f * (1.0f + glm::length(paths));
            if (i % 2 == 0) {
                p.closed_exact += glm::length(published - paths) < tolerance;
                ++p.closed;
                continue;
            }
            ++p.open;
            const glm::vec3 span = paths - cones;
            if (glm::length(span) < 0.05f) continue;
            const float w = glm::dot(published - cones, span) / glm::dot(span, span);
            p.open_on_segment += glm::length(published - (cones + w * span)) < tolerance && w > -1e-3f && w < 1.0f + 1e-3f;
            p.open_weights.push_back(w);
        }
        // Only the gradient moves: the resolve still counts (and so publishes) the closed texels.
        upload(r, -moment);
        CHECK(r.resolve(b->baker->tsg(), b->baker->lightmap(), b->baker->buried(), {}, nullptr, b->baker->direction()) >=
              p.closed / 2);
        return p;
    };
    RefineOptions own = quick_options();
    own.filter_radius = 0;
    const Published alone = publish(own);
    const float prior_weight = 4.0f / (4.0f + float(own.vct_direction_paths));
    std::size_t at_prior = 0;
    for (float w : alone.open_weights) at_prior += std::abs(w - prior_weight) < 0.01f;
    const Published pooled = publish(quick_options());
    std::size_t heavier = 0;
    for (float w : pooled.open_weights) heavier += w > prior_weight + 0.05f;
    std::cout << "directional refinement: " << alone.closed_exact << " of " << alone.closed
              << " closed texels publish their paths' gradient; open ones, own paths: " << at_prior << " of "
              << alone.open_weights.size() << " at the prior's weight " << prior_weight << "; pooled: " << heavier
              << " of " << pooled.open_weights.size() << " weigh the paths more\n";
    CHECK(alone.closed_exact == alone.closed);
    CHECK(pooled.closed_exact == pooled.closed);
    REQUIRE(alone.open_weights.size() > alone.open / 2);
    CHECK(alone.open_on_segment == alone.open_weights.size());
    CHECK(at_prior == alone.open_weights.size());
    // Pooled, an open texel's neighbours (closed ones with 1000 paths among them) add their paths.
    CHECK(pooled.open_on_segment == pooled.open_weights.size());
    CHECK(heavier > pooled.open_weights.size() * 9 / 10);
}

TEST_CASE("refinement in the server, directional: the streamed gradient becomes the paths' once converged", "[refine][server][directional]") {
    test::gl_context();
    RenderServerOptions o = server_options(RefineEngine::Gpu);
    o.bake.specular = SpecularMode::Directional;
    o.fps = 2.0;
    o.refine_ms = 400.0;
    const Scene scene = test::atlased(load_scene("builtin:cornell"), kLightmap);
    RenderServer server(scene, o);
    REQUIRE(server.refiner());
    REQUIRE(server.directional());
    int frames = 0;
    while (!server.refiner()->converged() && frames < 300) {
        server.frame();
        ++frames;
    }
    REQUIRE(server.refiner()->converged());
    server.frame();
    REQUIRE(server.published_direction() == server.refiner()->direction_output());
    const FloatImage streamed = server.direction();
    const FloatImage cones = server.baker().read_texture(server.baker().direction());
    const std::vector<TexelEstimate> est = server.refiner()->tracer().read_estimates();
    const std::vector<ReferenceTexel> texels = reference_texels(scene, kLightmap);
    REQUIRE(texels.size() == est.size());
    std::size_t paths_u = 0, differ = 0, counted = 0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        if (est[i].buried()) continue;
        const glm::ivec2 t = server.refiner()->tracer().texel(i);
        const glm::vec3 s(streamed.at(t.x, t.y)[0], streamed.at(t.x, t.y)[1], streamed.at(t.x, t.y)[2]);
        const glm::vec3 c(cones.at(t.x, t.y)[0], cones.at(t.x, t.y)[1], cones.at(t.x, t.y)[2]);
        const glm::vec3 expected = directional_gradient(est[i].y_dir, est[i].sum_y, texels[i].normal);
        // A texel is re-sent only when a component moves by refine_change_codes of the
        // stream's direction codes (4 / 127 each), so the last steps of the blend may not be.
        const float codes = o.refine_change_codes * 4.0f / 127.0f;
        const glm::vec3 off = glm::abs(s - expected);
        paths_u += std::max(off.x, std::max(off.y, off.z)) <= codes + 2e-3f * (1.0f + glm::length(expected));
        differ += glm::length(s - c) > 0.05f;
        ++counted;
    }
    std::cout << "directional refinement in the server: " << paths_u << " of " << counted
              << " texels stream their paths' gradient, " << differ << " differ from the cones' by more than 0.05\n";
    CHECK(paths_u == counted);
    CHECK(differ > counted / 2);
}
