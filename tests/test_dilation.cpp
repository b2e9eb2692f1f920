// Dilation (gi/dilation.h) against the rule it implements, computed on the
// CPU the plain way (one sweep of the whole lightmap per step): each unfilled
// texel takes the mean of its 8 neighbours filled by an earlier step, and what
// no step reaches is 0. The GPU's level lists must give the same lightmap
// (up to the rounding of half floats), and rebuild their order only when the mask changes.
#include "engine/atlas.h"
#include "engine/gpu_scene.h"
#include "engine/scene_loader.h"
#include "gi/dilation.h"
#include "gi/texel_gbuffer.h"
#include "tests/gl_fixture.h"

#include <catch2/catch.hpp>
#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <random>

using namespace lc;

namespace {

float to_half(float v) { return glm::unpackHalf1x16(glm::packHalf1x16(v)); }

// The rule, sweep by sweep; steps round up to even as the GPU's do.
std::vector<float> dilate_on_cpu(std::vector<float> values, std::vector<bool> filled, int n, int steps) {
    const int total = steps + steps % 2;
    for (int s = 0; s < total; ++s) {
        std::vector<float> next = values;
        std::vector<bool> next_filled = filled;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const std::size_t i = std::size_t(y) * n + x;
                if (filled[i]) continue;
                float sum[4] = {0, 0, 0, 0};
                float count = 0.0f;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int qx = x + dx, qy = y + dy;
                        if (qx < 0 || qy < 0 || qx >= n || qy >= n) continue;
                        const std::size_t q = std::size_t(qy) * n + qx;
                        if (!filled[q]) continue;
                        for (int c = 0; c < 4; ++c) sum[c] += values[q * 4 + c];
                        count += 1.0f;
                    }
                for (int c = 0; c < 4; ++c) next[i * 4 + c] = count > 0.0f ? to_half(sum[c] / count) : 0.0f;
                next_filled[i] = count > 0.0f;
            }
        values = std::move(next);
        filled = std::move(next_filled);
    }
    return values;
}

struct Fixture {
    static constexpr int n = 64;
    GlContext& context = test::gl_context();   // first: the members below need it
    Scene scene;
    std::unique_ptr<GpuScene> gpu;
    TexelGBuffer tsg{n};
    std::vector<float> position;
    Texture lightmap = Texture::create(GL_TEXTURE_2D), mask = Texture::create(GL_TEXTURE_2D);

    Fixture() {
        scene = make_builtin_scene("cornell");
        AtlasOptions atlas;
        atlas.resolution = n;
        atlas_scene(scene, atlas);
        gpu = std::make_unique<GpuScene>(scene);
        tsg.run(*gpu);
        position.resize(std::size_t(n) * n * 4);
        glGetTextureImage(tsg.position(), 0, GL_RGBA, GL_FLOAT, GLsizei(position.size() * 4), position.data());
        glTextureStorage2D(lightmap.id(), 1, GL_RGBA16F, n, n);
        glTextureStorage2D(mask.id(), 1, GL_R8, n, n);
    }
    bool has_surface(std::size_t i) const { return position[i * 4 + 3] > 0.0f; }
    std::vector<float> upload_values(unsigned seed) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(0.0f, 8.0f);
        std::vector<float> v(std::size_t(n) * n * 4);
        for (float& x : v) x = to_half(u(rng));
        glTextureSubImage2D(lightmap.id(), 0, 0, 0, n, n, GL_RGBA, GL_FLOAT, v.data());
        return v;
    }
    // Flags about one surface texel in `every`; returns the seed: surface and not flagged.
    std::vector<bool> upload_mask(int every, unsigned seed) {
        std::mt19937 rng(seed);
        std::vector<std::uint8_t> m(std::size_t(n) * n, 0);
        std::vector<bool> filled(m.size());
        for (std::size_t i = 0; i < m.size(); ++i) {
            m[i] = every > 0 && rng() % every == 0 ? 255 : 0;
            filled[i] = has_surface(i) && m[i] == 0;
        }
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTextureSubImage2D(mask.id(), 0, 0, 0, n, n, GL_RED, GL_UNSIGNED_BYTE, m.data());
        return filled;
    }
    std::vector<float> read() const {
        std::vector<float> v(std::size_t(n) * n * 4);
        glGetTextureImage(lightmap.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(v.size() * 4), v.data());
        return v;
    }
};

// Values further apart than the half float rounding of a few steps allows
// (GL leaves the rounding mode of a half float store to the implementation:
// llvmpipe truncates). A wrong neighbour in a mean of random values in 0..8
// moves it by far more.
std::size_t mismatches(const std::vector<float>& a, const std::vector<float>& b) {
    std::size_t m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m += std::abs(a[i] - b[i]) > 4e-3f * std::max(std::abs(b[i]), 1e-3f);
    return m;
}

}  // namespace

TEST_CASE("dilation fills ring by ring with the means of earlier rings, as one sweep per step would", "[gi][dilation]") {
    Fixture f;
    Dilation dilation(Fixture::n);
    std::size_t surface = 0;
    for (std::size_t i = 0; i < std::size_t(Fixture::n) * Fixture::n; ++i) surface += f.has_surface(i);
    REQUIRE(surface > 0);
    REQUIRE(surface < std::size_t(Fixture::n) * Fixture::n);   // there is padding to fill

    for (int steps : {4, 1, 2}) {
        INFO("steps " << steps);
        const std::vector<bool> seed = f.upload_mask(9, 7);
        const std::vector<float> values = f.upload_values(11);
        dilation.run(f.tsg, f.mask.id(), f.lightmap.id(), steps);
        const std::vector<float> expected = dilate_on_cpu(values, seed, Fixture::n, steps);
        CHECK(mismatches(f.read(), expected) == 0);
        // Surface texels that are not flagged keep their own values.
        std::size_t kept = 0;
        for (std::size_t i = 0; i < seed.size(); ++i)
            if (seed[i]) kept += expected[i * 4] == values[i * 4];
        CHECK(kept == std::size_t(std::count(seed.begin(), seed.end(), true)));
    }
}

TEST_CASE("dilation builds its fill order again only when the mask changes", "[gi][dilation]") {
    Fixture f;
    Dilation dilation(Fixture::n);
    std::vector<bool> seed = f.upload_mask(0, 1);   // nothing flagged
    dilation.run(f.tsg, f.mask.id(), f.lightmap.id(), 4);
    CHECK(dilation.rebuilds() == 1);
    const std::size_t padding = dilation.padding_texels();
    CHECK(padding > 0);

    // New values, same mask: the order is reused and the result still exact.
    std::vector<float> values = f.upload_values(5);
    dilation.run(f.tsg, f.mask.id(), f.lightmap.id(), 4);
    CHECK(dilation.rebuilds() == 1);
    CHECK(mismatches(f.read(), dilate_on_cpu(values, seed, Fixture::n, 4)) == 0);

    // Flagged texels: built again, and the flagged texels are filled too.
    seed = f.upload_mask(5, 3);
    values = f.upload_values(6);
    dilation.run(f.tsg, f.mask.id(), f.lightmap.id(), 4);
    CHECK(dilation.rebuilds() == 2);
    CHECK(dilation.padding_texels() > padding);
    CHECK(mismatches(f.read(), dilate_on_cpu(values, seed, Fixture::n, 4)) == 0);
    // Other steps need another order.
    dilation.run(f.tsg, f.mask.id(), f.lightmap.id(), 2);
    CHECK(dilation.rebuilds() == 3);
}
