// GL contexts and the direct-light renderer, rendered for real on llvmpipe.
#include "engine/camera.h"
#include "engine/direct_renderer.h"
#include "engine/gl_state.h"
#include "engine/gpu_scene.h"
#include "engine/mesh_builder.h"
#include "engine/scene_loader.h"
#include "gi/gi_sources.h"
#include "tests/gl_fixture.h"
#include "tests/image_compare.h"
#include "tests/temp_dir.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>

using namespace lc;

namespace {

// Pixel position of a world point for a camera and image size.
glm::ivec2 project(const Camera& c, int w, int h, glm::vec3 p) {
    const glm::vec4 clip = projection_matrix(c, float(w) / h) * view_matrix(c) * glm::vec4(p, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int((ndc.x * 0.5f + 0.5f) * w), int((0.5f - ndc.y * 0.5f) * h)};
}

float luminance(const FloatImage& img, glm::ivec2 p) {
    const glm::vec3 c = test::mean_rgb(img, p.x - 1, p.y - 1, p.x + 2, p.y + 2);
    return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b;
}

// A floor with a box floating above its centre.
Scene occluder_scene(const Light& light) {
    Scene s;
    Material white;
    white.base_color = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
    s.materials = {white};
    s.meshes.push_back(MeshBuilder("floor", 0).quad({-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, {-3, 0, -3}).build());
    s.meshes.push_back(MeshBuilder("occluder", 0).box({-0.5f, 1.0f, -0.5f}, {0.5f, 1.2f, 0.5f}).build());
    s.lights = {light};
    return s;
}

}  // namespace

TEST_CASE("the EGL context is OpenGL 4.5 core with the limits the engine needs", "[gl]") {
    const GlInfo& info = test::gl_context().info();
    std::cout << "GL: " << test::gl_context().describe() << "\n";
    CHECK(info.major * 10 + info.minor >= 45);
    CHECK(info.max_compute_invocations >= 256);
    CHECK(info.khr_debug);
}

TEST_CASE("the capability check names each missing capability", "[gl]") {
    GlInfo weak;
    weak.renderer = "toy";
    weak.version = "3.3";
    weak.major = 3;
    weak.minor = 3;
    try {
        check_gl_capabilities(weak);
        FAIL("expected an error");
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        CHECK(what.find("OpenGL 4.5 core (have 3.3)") != std::string::npos);
        CHECK(what.find("GL_MAX_3D_TEXTURE_SIZE") != std::string::npos);
        CHECK(what.find("compute shaders") != std::string::npos);
    }
    CHECK_THROWS_AS(parse_gl_backend("vulkan"), std::invalid_argument);
}

TEST_CASE("OSMesa renders the same Cornell box as EGL", "[gl][osmesa]") {
    const Scene scene = load_scene("builtin:cornell");
    const Camera camera = choose_camera(scene, {});
    auto render_with = [&](GlContext& ctx) {
        ctx.make_current();
        GpuScene gpu(scene);
        DirectRenderer renderer(gpu, {256});
        return to_display(renderer.render(camera, 96, 72));
    };
    const ByteImage egl = render_with(test::gl_context());
    ByteImage osmesa;
    {
        GlContextOptions o;
        o.backend = GlBackend::Osmesa;
        o.width = 96;
        o.height = 72;
        auto ctx = GlContext::create(o);
        CHECK(ctx->info().major * 10 + ctx->info().minor >= 45);
        osmesa = render_with(*ctx);
    }
    const test::ImageDifference d = test::compare_images(egl, osmesa, 2);
    std::cout << "EGL vs OSMesa: mean |diff| " << d.mean_abs << ", pixels over 2/255: " << d.fraction_over << "\n";
    CHECK(d.mean_abs < 0.5);
    test::gl_context();   // EGL current again for the tests that follow in this process
}

TEST_CASE("shadows fall under an occluder for directional, point and spot lights", "[gl][render]") {
    test::gl_context();
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = {0, -1, 0};
    sun.intensity = 3.0f;
    Light point;
    point.type = LightType::Point;
    point.position = {0, 3, 0};
    point.intensity = 20.0f;
    Light spot = point;
    spot.type = LightType::Spot;
    spot.direction = {0, -1, 0};
    spot.outer_cone = glm::radians(60.0f);
    for (const Light& light : {sun, point, spot}) {
        const Scene scene = occluder_scene(light);
        CameraChoice choice;
        choice.look_at = std::make_pair(glm::vec3(0, 6, 4.5f), glm::vec3(0, 0, 0));
        const Camera camera = choose_camera(scene, choice);
        GpuScene gpu(scene);
        DirectRenderer renderer(gpu, {512});
        const int w = 128, h = 96;
        const FloatImage img = renderer.render(camera, w, h);
        const float shadowed = luminance(img, project(camera, w, h, {0, 0, 0}));
        const float lit = luminance(img, project(camera, w, h, {1.6f, 0, 0}));
        INFO("light type " << int(light.type) << ": shadowed " << shadowed << ", lit " << lit);
        CHECK(lit > 0.05f);
        CHECK(shadowed < 0.02f * lit);   // only the floor's own direct light: none under the box
    }
}

TEST_CASE("direct light follows the inverse square law and emission adds", "[gl][render]") {
    test::gl_context();
    // A floor lit from straight above: radiance = BRDF * I / d^2.
    Light point;
    point.type = LightType::Point;
    point.position = {0, 2, 0};
    point.intensity = 8.0f;
    Scene scene = occluder_scene(point);
    scene.meshes.pop_back();   // no occluder
    scene.materials[0].roughness = 1.0f;
    CameraChoice choice;
    choice.look_at = std::make_pair(glm::vec3(0, 5, 0.01f), glm::vec3(0, 0, 0));
    const Camera camera = choose_camera(scene, choice);
    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {256});
    const FloatImage img = renderer.render(camera, 64, 64);
    const glm::vec3 centre = test::mean_rgb(img, 31, 31, 33, 33);
    // View, light and normal coincide: F = F0 = 0.04, GGX with alpha 1 gives
    // D = 1/pi and V = 1/4, so BRDF = (1 - F) albedo / pi + F D V.
    const float pi = 3.14159265f, f0 = 0.04f, irradiance = 8.0f / 4.0f;
    const float expected = ((1.0f - f0) * 0.8f / pi + f0 / pi * 0.25f) * irradiance;
    std::cout << "floor under a point light: " << centre.g << " (expected " << expected << ")\n";
    CHECK(centre.g == Approx(expected).epsilon(0.01));

    scene.materials[0].emissive = glm::vec3(1.0f);
    scene.materials[0].emissive_strength = 2.0f;
    GpuScene gpu2(scene);
    DirectRenderer renderer2(gpu2, {256});
    const glm::vec3 glowing = test::mean_rgb(renderer2.render(camera, 64, 64), 31, 31, 33, 33);
    CHECK(glowing.g == Approx(centre.g + 2.0f).epsilon(0.01));
}

TEST_CASE("the surface AOVs give each pixel's point, roughness, normal, the specular part's Fresnel factor and the GI's irradiance",
          "[gl][render]") {
    test::gl_context();
    // A metal floor 2 m wide seen from above and aside: the image's corners see nothing.
    Scene scene;
    Material metal;
    metal.base_color = glm::vec4(0.9f, 0.5f, 0.2f, 1.0f);
    metal.metallic = 1.0f;
    metal.roughness = 0.35f;
    scene.materials = {metal};
    scene.meshes.push_back(MeshBuilder("floor", 0).quad({-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}).build());
    CameraChoice choice;
    choice.look_at = std::make_pair(glm::vec3(0.5f, 3.0f, 1.5f), glm::vec3(0, 0, 0));
    const Camera camera = choose_camera(scene, choice);
    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {256});
    const int size = 96;
    renderer.set_output(RenderOutput::SurfacePoint);
    const FloatImage points = renderer.render(camera, size, size);
    renderer.set_output(RenderOutput::SurfaceNormal);
    const FloatImage normals = renderer.render(camera, size, size);
    renderer.set_output(RenderOutput::SpecularFresnel);
    const FloatImage fresnel = renderer.render(camera, size, size);
    for (const glm::vec3 world : {glm::vec3(0.3f, 0.0f, 0.4f), glm::vec3(-0.6f, 0.0f, -0.5f)}) {
        const glm::ivec2 px = project(camera, size, size, world);
        const float* p = points.at(px.x, px.y);
        // Within a pixel's footprint of the projected point (about 0.05 m here).
        CHECK(glm::distance(glm::vec3(p[0], p[1], p[2]), world) < 0.08f);
        CHECK(p[1] == Approx(0.0f).margin(1e-5));
        CHECK(p[3] == Approx(0.35f));
        const float* n = normals.at(px.x, px.y);
        CHECK(glm::vec3(n[0], n[1], n[2]) == glm::vec3(0.0f, 1.0f, 0.0f));
        // Schlick with F0 = the base colour (metal) at the pixel's own angle.
        const glm::vec3 v = glm::normalize(camera.position - glm::vec3(p[0], p[1], p[2]));
        const float m = std::pow(1.0f - v.y, 5.0f);
        const float* f = fresnel.at(px.x, px.y);
        for (int c = 0; c < 3; ++c) CHECK(f[c] == Approx(metal.base_color[c] + (1.0f - metal.base_color[c]) * m).epsilon(1e-4));
    }
    // Where no surface is, the normal is 0 (ground truth skips the pixel).
    const float* corner = normals.at(0, 0);
    CHECK(glm::vec3(corner[0], corner[1], corner[2]) == glm::vec3(0.0f));

    // The lightmap's RGB as it is, whatever the surface: this metal has no
    // diffuse part, so its indirect AOV holds none of it.
    FloatImage constant;
    constant.width = constant.height = 4;
    for (int i = 0; i < 16; ++i) constant.rgba.insert(constant.rgba.end(), {0.25f, 0.5f, 0.125f, 0.0f});
    LightmapGi gi(constant);
    renderer.set_gi(&gi);
    renderer.set_output(RenderOutput::LightmapIrradiance);
    const FloatImage irradiance = renderer.render(camera, size, size);
    renderer.set_output(RenderOutput::IndirectDiffuse);
    const FloatImage diffuse = renderer.render(camera, size, size);
    const glm::ivec2 px = project(camera, size, size, glm::vec3(0.3f, 0.0f, 0.4f));
    const float* e = irradiance.at(px.x, px.y);
    CHECK(glm::vec3(e[0], e[1], e[2]) == glm::vec3(0.25f, 0.5f, 0.125f));
    CHECK(diffuse.at(px.x, px.y)[1] == 0.0f);
    const float* none = irradiance.at(0, 0);
    CHECK(glm::vec3(none[0], none[1], none[2]) == glm::vec3(0.0f));
    renderer.set_gi(nullptr);
}

TEST_CASE("viewers cull a single-sided material's back faces and draw both faces of a double-sided one",
          "[gl][render]") {
    test::gl_context();
    // A glowing quad facing +z in front of a glowing backdrop facing +z too;
    // the camera looks from -z at the quad's back. Emission needs no light.
    Scene scene;
    Material quad, backdrop;
    quad.emissive = glm::vec3(1.0f, 0.0f, 0.0f);
    backdrop.emissive = glm::vec3(0.0f, 0.0f, 1.0f);
    backdrop.double_sided = true;
    scene.materials = {quad, backdrop};
    scene.meshes.push_back(MeshBuilder("quad", 0).quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}).build());
    scene.meshes.push_back(MeshBuilder("backdrop", 1).quad({-4, -4, 2}, {4, -4, 2}, {4, 4, 2}, {-4, 4, 2}).build());
    CameraChoice front, back;
    back.look_at = std::make_pair(glm::vec3(0, 0, -3), glm::vec3(0, 0, 0));
    front.look_at = std::make_pair(glm::vec3(0, 0, 1.5f), glm::vec3(0, 0, 0));
    for (DepthPrepass prepass : {DepthPrepass::Off, DepthPrepass::On}) {
        CAPTURE(static_cast<int>(prepass));
        for (bool double_sided : {false, true}) {
            CAPTURE(double_sided);
            scene.materials[0].double_sided = double_sided;
            GpuScene gpu(scene);
            DirectRenderer renderer(gpu, {128, prepass});
            // From its front the quad always shows.
            const glm::vec3 seen_front = test::mean_rgb(renderer.render(choose_camera(scene, front), 32, 32), 14, 14, 18, 18);
            CHECK(seen_front.r > 0.9f);
            // From behind: culled (the backdrop's back shows through) unless double-sided.
            const glm::vec3 seen_back = test::mean_rgb(renderer.render(choose_camera(scene, back), 32, 32), 14, 14, 18, 18);
            if (double_sided) {
                CHECK(seen_back.r > 0.9f);
                CHECK(seen_back.b < 0.01f);
            } else {
                CHECK(seen_back.r < 0.01f);
                CHECK(seen_back.b > 0.9f);   // a double-sided backdrop shows its back
            }
        }
    }
}

TEST_CASE("a pass leaves the GL state as it found it", "[gl][render]") {
    test::gl_context();
    const Scene scene = load_scene("builtin:cornell");
    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {128});
    glDisable(GL_DEPTH_TEST);
    glViewport(3, 4, 50, 60);
    renderer.render(choose_camera(scene, {}), 32, 32);
    GLint viewport[4];
    glGetIntegerv(GL_VIEWPORT, viewport);
    CHECK(viewport[0] == 3);
    CHECK(viewport[3] == 60);
    CHECK_FALSE(glIsEnabled(GL_DEPTH_TEST));
    GLint fbo = -1;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
    CHECK(fbo == 0);
}

TEST_CASE("EXR keeps HDR floats, PNG is display-encoded", "[render]") {
    test::TempDir dir;
    FloatImage img;
    img.width = 2;
    img.height = 1;
    img.rgba = {12.5f, 0.5f, 0.0f, 1.0f, 0.0f, 0.2140411f, 1e-3f, 1.0f};
    write_image(dir / "a.exr", img);
    const FloatImage back = read_exr(dir / "a.exr");
    REQUIRE(back.width == 2);
    CHECK(back.rgba[0] == Approx(12.5f));
    CHECK(back.rgba[6] == Approx(1e-3f));
    write_image(dir / "a.png", img);
    const ByteImage png = read_png(dir / "a.png");
    CHECK(png.rgba[0] == 255);             // clamped
    CHECK(std::abs(png.rgba[5] - 128) <= 1);  // linear 0.214 is sRGB 0.5
    CHECK_THROWS(write_image(dir / "a.bmp", img));
}

// Visual regression: the built-in Cornell box against tests/reference/.
// Regenerate on purpose with: LIGHTCAST_UPDATE_REFERENCES=1 ./build/bin/lc_tests "[reference]"
TEST_CASE("builtin:cornell matches its reference image", "[gl][render][reference]") {
    test::gl_context();
    const Scene scene = load_scene("builtin:cornell");
    const Camera camera = choose_camera(scene, {});
    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {512});
    const int w = 160, h = 120;
    const FloatImage img = renderer.render(camera, w, h);

    // What any correct render shows, reference or not.
    const float red_wall_r = test::mean_rgb(img, 22, 40, 30, 80).r, red_wall_g = test::mean_rgb(img, 22, 40, 30, 80).g;
    CHECK(red_wall_r > 2.0f * red_wall_g);
    const glm::vec3 green_wall = test::mean_rgb(img, 130, 40, 138, 80);
    CHECK(green_wall.g > 2.0f * green_wall.r);
    const glm::vec3 ceiling = test::mean_rgb(img, 40, 2, 60, 6);   // lit only indirectly: black without GI
    CHECK(ceiling.g < 0.01f);

    const std::filesystem::path reference = std::filesystem::path(LIGHTCAST_TEST_REFERENCE_DIR) / "cornell_direct.png";
    const ByteImage got = to_display(img);
    if (std::getenv("LIGHTCAST_UPDATE_REFERENCES")) {
        write_png(reference, got);
        WARN("updated " << reference);
        return;
    }
    REQUIRE(std::filesystem::exists(reference));
    const ByteImage want = read_png(reference);
    REQUIRE(want.width == w);
    REQUIRE(want.height == h);
    const test::ImageDifference d = test::compare_images(got, want, 16);
    std::cout << "cornell vs reference: mean |diff| " << d.mean_abs << "/255, pixels over 16/255: "
              << d.fraction_over * 100 << " %\n";
    if (d.mean_abs >= 1.0 || d.fraction_over >= 0.005) write_png(reference.parent_path() / "cornell_direct.actual.png", got);
    CHECK(d.mean_abs < 1.0);
    CHECK(d.fraction_over < 0.005);
}

TEST_CASE("a renderer's GL state scope restores the face culling it changes per material", "[gl][render]") {
    test::gl_context();
    glDisable(GL_CULL_FACE);
    glCullFace(GL_FRONT);
    glFrontFace(GL_CW);
    {
        ScopedGlState saved;
        Material single_sided;
        single_sided.double_sided = false;
        GpuScene::cull_as_viewers_see(single_sided);
        CHECK(glIsEnabled(GL_CULL_FACE));
    }
    GLint mode = 0, front = 0;
    glGetIntegerv(GL_CULL_FACE_MODE, &mode);
    glGetIntegerv(GL_FRONT_FACE, &front);
    CHECK_FALSE(glIsEnabled(GL_CULL_FACE));
    CHECK(mode == GL_FRONT);
    CHECK(front == GL_CW);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
}
