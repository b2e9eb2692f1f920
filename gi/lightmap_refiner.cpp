#include "gi/lightmap_refiner.h"

#include "engine/gl_context.h"
#include "engine/log.h"
#include "engine/texture_readback.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace lc {
namespace {

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

double elapsed_ms(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

const char* to_string(RefineEngine e) {
    switch (e) {
        case RefineEngine::Auto: return "auto";
        case RefineEngine::Gpu: return "gpu";
        case RefineEngine::Cpu: return "cpu";
    }
    return "?";
}

LightmapRefiner::LightmapRefiner(const Scene& scene, int resolution, const RefineOptions& options)
    : resolution_(resolution),
      options_(options),
      tracer_(scene, resolution, options.tracer),
      list_program_({{GL_COMPUTE_SHADER, "refine_list.comp"}}),
      pool_program_({{GL_COMPUTE_SHADER, "refine_pool.comp"}}),
      resolve_program_({{GL_COMPUTE_SHADER, "refine_resolve.comp"}}),
      direction_program_({{GL_COMPUTE_SHADER, "refine_direction.comp"}}),
      work_(Buffer::create()),
      counts_(Buffer::create()),
      changed_(Buffer::create()),
      pooled_(Buffer::create()),
      pooled_directions_(Buffer::create()),
      direction_changed_(Buffer::create()),
      output_(Texture::create(GL_TEXTURE_2D)),
      visible_(Texture::create(GL_TEXTURE_2D)),
      replace_(Texture::create(GL_TEXTURE_2D)),
      dilation_(resolution),
      vct_paths_(options.vct_paths),
      vct_direction_paths_(options.vct_direction_paths) {
    if (!(options.target_rel_se > 0.0) || options.min_paths < 2 || options.max_paths < options.min_paths ||
        options.max_paths_per_frame < 1 || !(options.vct_paths >= 0.0) || !(options.vct_direction_paths >= 0.0))
        throw std::runtime_error("refinement: target SE > 0, min paths >= 2, max paths >= min paths, "
                                 "paths per frame >= 1 and VCT paths >= 0 are required");
    const GLsizeiptr texels = std::max<GLsizeiptr>(GLsizeiptr(tracer_.texel_count()), 1);
    glNamedBufferStorage(work_.id(), 3 * texels * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(counts_.id(), 4 * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(changed_.id(), sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(direction_changed_.id(), sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(pooled_.id(), texels * 4 * sizeof(float), nullptr, 0);
    glNamedBufferStorage(pooled_directions_.id(), texels * 4 * sizeof(float), nullptr, 0);
    glTextureStorage2D(output_.id(), 1, GL_RGBA16F, resolution, resolution);
    glTextureParameteri(output_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(output_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(output_.id(), 0, GL_RGBA, GL_FLOAT, zero);
    glTextureStorage2D(visible_.id(), 1, GL_R8UI, resolution, resolution);
    glTextureStorage2D(replace_.id(), 1, GL_R8, resolution, resolution);
    engine_ = options.engine == RefineEngine::Auto ? (software_gl_renderer() ? RefineEngine::Cpu : RefineEngine::Gpu) : options.engine;
    if (engine_ == RefineEngine::Cpu) {
        const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
        // All cores but one at normal priority: the server's own work (the GL
        // driver's threads, on a software GL) keeps one; one more at the lowest
        // priority takes what that core leaves idle (once the cone tracer has
        // settled, most of it). Measured on 2 cores, Cornell 512^2: see
        // docs/refinement.md.
        const bool automatic = options.cpu_threads <= 0;
        const int threads = automatic ? std::max(1, cores - 1) : options.cpu_threads;
        const int spare = automatic && cores > 1 ? 1 : 0;
        cpu_ = std::make_unique<CpuRefineWorker>(scene, resolution, threads, spare, options.tracer.max_bounces,
                                                 options.tracer.roulette_from, options.tracer.seed);
        if (cpu_->texel_count() != tracer_.texel_count()) throw std::logic_error("refinement: CPU and GPU texel sets differ");
    }
    log_info("refinement: ", to_string(engine_), " engine",
             engine_ == RefineEngine::Cpu ? cat(", ", cpu_->threads(), " threads + ", cpu_->spare_threads(), " at the lowest priority")
                                          : "");
    tracer_.reset();
}

void LightmapRefiner::reset(const LightSet& lights) {
    tracer_.reset();
    if (cpu_) cpu_->reset(lights.lights());
    sums_changed_ = true;
    cpu_paths_seen_ = 0;
    converged_ = false;
    floor_ = 0.0;
    vct_paths_ = options_.vct_paths;
    vct_rel_error_ = 0.0;
    vct_direction_paths_ = options_.vct_direction_paths;
    vct_direction_error_ = 0.0;
    paths_since_reset_ = 0;
    cursor_ = {0, 0, 0};
    next_estimate_ = std::chrono::steady_clock::now();
}

void LightmapRefiner::set_state_uniforms(const Program& program) const {
    program.set("u_min_paths", float(options_.min_paths));
    program.set("u_max_paths", float(options_.max_paths));
    program.set("u_target_rel_se", float(options_.target_rel_se));
    program.set("u_floor", float(floor_));
}

std::array<std::uint32_t, 4> LightmapRefiner::list_open(GLuint visible, bool visible_fresh, StageTimer* timer) {
    StageScope stage(timer, "refine_list");
    if (visible && visible_fresh) {
        glCopyImageSubData(visible, GL_TEXTURE_2D, 0, 0, 0, 0, visible_.id(), GL_TEXTURE_2D, 0, 0, 0, 0, resolution_,
                           resolution_, 1);
        have_visible_ = true;
    }
    const GLuint zero[4] = {0, 0, 0, 0};
    glNamedBufferSubData(counts_.id(), 0, sizeof(zero), zero);
    list_program_.use();
    glProgramUniform1ui(list_program_.id(), list_program_.location("u_texels"), GLuint(tracer_.texel_count()));
    set_state_uniforms(list_program_);
    list_program_.set("u_has_visible", have_visible_ ? 1 : 0);
    glBindImageTexture(0, visible_.id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, tracer_.texel_data());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, work_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, tracer_.sums());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, tracer_.moments());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, counts_.id());
    glDispatchCompute(GLuint((tracer_.texel_count() + 63) / 64), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    std::array<std::uint32_t, 4> counts{};
    glGetNamedBufferSubData(counts_.id(), 0, sizeof(GLuint) * 4, counts.data());
    return counts;
}

RefineStats LightmapRefiner::refine(const LightSet& lights, double budget_ms, GLuint visible, bool visible_fresh,
                                    StageTimer* timer) {
    // Paths this budget buys at the measured cost per texel-path (the first
    // call measures it on a small dispatch).
    const std::size_t paths = ms_per_path_ <= 0.0 ? 256 : std::size_t(std::max(0.0, budget_ms / ms_per_path_));
    return refine_paths(lights, budget_ms > 0.0 ? std::max<std::size_t>(paths, 1) : 0, visible, visible_fresh, timer);
}

RefineStats LightmapRefiner::refine_paths(const LightSet& lights, std::size_t budget_paths, GLuint visible,
                                          bool visible_fresh, StageTimer* timer) {
    RefineStats stats;
    const auto start = std::chrono::steady_clock::now();
    if (visible && visible_fresh && converged_) {
        // Keep the visible set current for after the next reset.
        glCopyImageSubData(visible, GL_TEXTURE_2D, 0, 0, 0, 0, visible_.id(), GL_TEXTURE_2D, 0, 0, 0, 0, resolution_,
                           resolution_, 1);
        have_visible_ = true;
    }
    // The CPU engine traces in the background; a call without a budget
    // (a frame that does not publish) only reads its counts.
    if (cpu_) {
        if (budget_paths > 0) return refine_on_cpu(visible, visible_fresh);
        count_cpu_texels(stats);
        stats.converged = converged_;
        return stats;
    }
    if (converged_ || tracer_.texel_count() == 0 || budget_paths == 0) {
        stats.converged = converged_;
        return stats;
    }
    const std::array<std::uint32_t, 4> counts = list_open(visible, visible_fresh, timer);
    stats.visible_open = counts[0];
    stats.open = std::size_t(counts[0]) + counts[1] + counts[2];
    stats.closed = counts[3];
    if (stats.open == 0) {
        converged_ = stats.converged = true;
        log_info("refinement: converged after ", paths_since_reset_, " paths (",
                 double(paths_since_reset_) / double(tracer_.texel_count()), " per texel)");
        stats.ms = elapsed_ms(start);
        return stats;
    }
    const auto trace_start = std::chrono::steady_clock::now();
    const std::uint32_t texels = std::uint32_t(tracer_.texel_count());
    std::size_t traced = 0;
    if (budget_paths >= stats.open) {
        // Every open texel, several times if the budget allows.
        const int rounds = int(std::clamp<std::size_t>(budget_paths / stats.open, 1, std::size_t(options_.max_paths_per_frame)));
        for (int r = 0; r < rounds; ++r)
            for (int seg = 0; seg < 3; ++seg) tracer_.trace(lights, work_.id(), seg * texels, counts[seg], 1, timer);
        traced = stats.open * std::size_t(rounds);
    } else {
        // Visible first, then fresh, then the rest; a rotating window within the segment the budget ends in.
        std::size_t left = budget_paths;
        for (int seg = 0; seg < 3 && left > 0; ++seg) {
            const std::uint32_t n = counts[seg];
            if (n == 0) continue;
            const std::uint32_t take = std::uint32_t(std::min<std::size_t>(left, n));
            const std::uint32_t begin = cursor_[seg] % n;
            const std::uint32_t first = std::min(take, n - begin);
            tracer_.trace(lights, work_.id(), seg * texels + begin, first, 1, timer);
            if (take > first) tracer_.trace(lights, work_.id(), seg * texels, take - first, 1, timer);
            cursor_[seg] = (begin + take) % n;
            left -= take;
            traced += take;
        }
    }
    glFinish();
    const double ms = elapsed_ms(trace_start);
    const double per_path = ms / double(std::max<std::size_t>(traced, 1));
    ms_per_path_ = ms_per_path_ <= 0.0 ? per_path : 0.7 * ms_per_path_ + 0.3 * per_path;
    stats.paths = traced;
    paths_since_reset_ += traced;
    sums_changed_ = sums_changed_ || traced > 0;
    stats.ms = elapsed_ms(start);
    return stats;
}

void LightmapRefiner::count_cpu_texels(RefineStats& stats) const {
    stats.open = cpu_->open_texels();
    stats.visible_open = cpu_->visible_open_texels();
    stats.closed = tracer_.texel_count() - std::min(stats.open, tracer_.texel_count());
}

RefineStats LightmapRefiner::refine_on_cpu(GLuint visible, bool visible_fresh) {
    RefineStats stats;
    const auto start = std::chrono::steady_clock::now();
    cpu_->set_rule(stop_rule());
    if (visible && visible_fresh) {
        // The visible set per texel index, from the markmap.
        std::vector<std::uint8_t> mark(std::size_t(resolution_) * resolution_);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glGetTextureImage(visible, 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE, GLsizei(mark.size()), mark.data());
        std::vector<std::uint8_t> per_texel(tracer_.texel_count());
        for (std::size_t i = 0; i < per_texel.size(); ++i) {
            const glm::ivec2 t = tracer_.texel(i);
            per_texel[i] = mark[std::size_t(t.y) * resolution_ + t.x] != 0;
        }
        cpu_->set_visible(std::move(per_texel));
    }
    // The worker's sums so far, into the buffers the resolve reads.
    const bool was_converged = cpu_->converged();
    if (cpu_->snapshot(cpu_sums_, cpu_moments_, cpu_directions_)) {
        tracer_.upload_sums(cpu_sums_, cpu_moments_, cpu_directions_);
        sums_changed_ = true;
    }
    const std::uint64_t paths = cpu_->paths();
    stats.paths = std::size_t(paths >= cpu_paths_seen_ ? paths - cpu_paths_seen_ : paths);
    cpu_paths_seen_ = paths;
    paths_since_reset_ = paths;
    count_cpu_texels(stats);
    if (was_converged && stats.paths == 0 && !converged_) {
        converged_ = true;
        log_info("refinement: converged after ", paths, " paths (", double(paths) / double(tracer_.texel_count()), " per texel)");
    }
    stats.converged = converged_;
    stats.ms = elapsed_ms(start);
    return stats;
}

void LightmapRefiner::measure_vct_error(GLuint vct, GLuint vct_direction) {
    const FloatImage img = read_texture_rgba(vct, resolution_, resolution_);
    const std::vector<TexelEstimate> est = tracer_.read_estimates();
    double sum_vct = 0.0, error2 = 0.0, variance = 0.0, mean_y = 0.0;
    std::size_t measured = 0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const glm::ivec2 t = tracer_.texel(i);
        sum_vct += luminance(img.at(t.x, t.y));
    }
    floor_ = est.empty() ? 0.0 : options_.floor_fraction * sum_vct / double(est.size());
    for (std::size_t i = 0; i < est.size(); ++i) {
        const TexelEstimate& e = est[i];
        if (e.paths < float(options_.min_paths) || e.buried()) continue;
        const glm::ivec2 t = tracer_.texel(i);
        const double yv = luminance(img.at(t.x, t.y)), yp = e.luminance(), se = e.std_error();
        // The VCT's squared error with the paths' noise taken out, and the per-path variance.
        error2 += (yv - yp) * (yv - yp) - se * se;
        variance += se * se * e.paths;
        mean_y += yp;
        ++measured;
    }
    // The GPU engine on llvmpipe ends paths at the loop limit (their tail is
    // lost: shaders/gi/bvh_trace.glsl); on big scenes that is most of them.
    if (engine_ == RefineEngine::Gpu && !truncation_reported_ && tracer_.paths_dispatched() > 0) {
        const double cut = double(tracer_.truncated_paths()) / double(tracer_.paths_dispatched());
        if (cut > 0.01) {
            log_warn("refinement: the gpu engine cut ", int(100.0 * cut), " % of its paths at the GL driver's loop limit "
                     "(llvmpipe): their light beyond that point is missing; use --refine-engine cpu");
            truncation_reported_ = true;
        }
    }
    // Enough texels for the figures to mean something; else keep the prior.
    if (measured >= 64 && variance > 0.0) {
        const double e2 = std::max(error2, 1e-6 * variance);
        vct_paths_ = std::clamp(variance / e2, 0.25, 1e5);
        vct_rel_error_ = mean_y > 0.0 ? std::sqrt(std::max(error2, 0.0) / double(measured)) / (mean_y / double(measured)) : 0.0;
    }
    if (vct_direction) measure_vct_direction_error(est, vct_direction);
}

void LightmapRefiner::measure_vct_direction_error(const std::vector<TexelEstimate>& est, GLuint vct_direction) {
    const FloatImage dir = read_texture_rgba(vct_direction, resolution_, resolution_);
    // As for RGB: the cone tracer's squared error with the paths' noise taken out, over the
    // fit's per-path variance (both relative to the texel's luminance, as u is).
    double error2 = 0.0, variance = 0.0;
    std::size_t measured = 0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const TexelEstimate& e = est[i];
        if (e.paths < float(options_.min_paths) || e.buried() || !(e.sum_y > 0.0f)) continue;
        const glm::vec3 normal = tracer_.normal(i);
        const double v = e.gradient_variance(normal);
        const glm::ivec2 t = tracer_.texel(i);
        const float* c = dir.at(t.x, t.y);
        const glm::vec3 d = glm::vec3(c[0], c[1], c[2]) - directional_gradient(e.y_dir, e.sum_y, normal);
        error2 += double(glm::dot(d, d)) - v / e.paths;
        variance += v;
        ++measured;
    }
    if (measured >= 64 && variance > 0.0) {
        const double e2 = std::max(error2, 1e-6 * variance);
        vct_direction_paths_ = std::clamp(variance / e2, 0.25, 1e5);
        vct_direction_error_ = std::sqrt(std::max(error2, 0.0) / double(measured));
    }
}

std::size_t LightmapRefiner::resolve(const TexelGBuffer& tsg, GLuint vct, GLuint buried, const ChangeThreshold& change,
                                     StageTimer* timer, GLuint vct_direction) {
    if (std::chrono::steady_clock::now() >= next_estimate_ || floor_ <= 0.0) {
        measure_vct_error(vct, vct_direction);
        next_estimate_ = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long long>(options_.estimate_interval_s * 1000.0));
    }
    if (sums_changed_) pool(tsg, timer);
    GLuint changed = 0, direction_changed = 0;
    {
    StageScope stage(timer, "refine_resolve");
    const GLuint zero = 0;
    glNamedBufferSubData(changed_.id(), 0, sizeof(zero), &zero);
    resolve_program_.use();
    resolve_program_.set("u_resolution", resolution_);
    resolve_program_.set("u_vct_paths", float(vct_paths_));
    set_state_uniforms(resolve_program_);
    resolve_program_.set("u_blend", options_.blend ? 1 : 0);
    resolve_program_.set("u_exposure", change.exposure);
    resolve_program_.set("u_white", change.white);
    resolve_program_.set("u_change_codes", change.codes);
    tsg.bind();
    glBindImageTexture(0, tracer_.texel_map(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32I);
    glBindImageTexture(1, vct, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
    glBindImageTexture(2, output_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
    glBindImageTexture(3, buried, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(4, replace_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, tracer_.sums());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, tracer_.moments());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, changed_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, options_.filter_radius > 0 ? pooled_.id() : tracer_.sums());
    const GLuint groups = GLuint((resolution_ + 7) / 8);
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    if (vct_direction) resolve_direction(tsg, vct_direction, change);
    // Both counts after both passes: one wait for the GPU.
    glGetNamedBufferSubData(changed_.id(), 0, sizeof(changed), &changed);
    if (vct_direction) glGetNamedBufferSubData(direction_changed_.id(), 0, sizeof(direction_changed), &direction_changed);
    }
    if (changed) dilation_.run(tsg, replace_.id(), output_.id(), options_.dilate, timer);
    if (direction_changed) dilation_.run(tsg, replace_.id(), direction_output_.id(), options_.dilate, timer);
    return changed + direction_changed;
}

void LightmapRefiner::resolve_direction(const TexelGBuffer& tsg, GLuint vct_direction, const ChangeThreshold& change) {
    if (!direction_output_) {
        direction_output_ = Texture::create(GL_TEXTURE_2D);
        glTextureStorage2D(direction_output_.id(), 1, GL_RGBA16F, resolution_, resolution_);
        glTextureParameteri(direction_output_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(direction_output_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glCopyImageSubData(vct_direction, GL_TEXTURE_2D, 0, 0, 0, 0, direction_output_.id(), GL_TEXTURE_2D, 0, 0, 0, 0,
                           resolution_, resolution_, 1);   // padding included: the first run then changes only texels
    }
    const GLuint zero = 0;
    glNamedBufferSubData(direction_changed_.id(), 0, sizeof(zero), &zero);
    direction_program_.use();
    direction_program_.set("u_resolution", resolution_);
    direction_program_.set("u_change_codes", change.codes);
    direction_program_.set("u_vct_paths", float(vct_direction_paths_));
    direction_program_.set("u_blend", options_.blend ? 1 : 0);
    set_state_uniforms(direction_program_);
    tsg.bind();
    glBindImageTexture(0, tracer_.texel_map(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32I);
    glBindImageTexture(1, vct_direction, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
    glBindImageTexture(2, direction_output_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, tracer_.texel_data());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, tracer_.sums());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, tracer_.moments());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 19, direction_changed_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, tracer_.directions());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, pooled_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, pooled_directions_.id());
    direction_program_.set("u_pooled", options_.filter_radius > 0 ? 1 : 0);
    const GLuint groups = GLuint((resolution_ + 7) / 8);
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

void LightmapRefiner::pool(const TexelGBuffer& tsg, StageTimer* timer) {
    sums_changed_ = false;
    if (options_.filter_radius <= 0) return;
    StageScope stage(timer, "refine_pool");
    pool_program_.use();
    pool_program_.set("u_resolution", resolution_);
    pool_program_.set("u_filter_radius", options_.filter_radius);
    pool_program_.set("u_filter_sigmas", float(options_.filter_sigmas));
    set_state_uniforms(pool_program_);
    tsg.bind();
    glBindImageTexture(0, tracer_.texel_map(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32I);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, tracer_.sums());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, tracer_.moments());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, pooled_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, tracer_.directions());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 22, pooled_directions_.id());
    const GLuint groups = GLuint((resolution_ + 7) / 8);
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

RefineSummary LightmapRefiner::summarize() const {
    RefineSummary r;
    const std::vector<TexelEstimate> est = tracer_.read_estimates();
    r.texels = est.size();
    double rel = 0.0, err2 = 0.0, sum_y = 0.0;
    std::size_t with_se = 0;
    const double rho = vct_rel_error_ > 0.0 ? vct_rel_error_ : 0.3;
    const CpuRefineRule rule = stop_rule();
    // Texels without paths yet: their scale is the mean of the others.
    double ybar = 0.0;
    std::size_t traced = 0;
    for (const TexelEstimate& e : est)
        if (e.paths > 0.0f) {
            ybar += e.luminance();
            ++traced;
        }
    ybar = traced ? ybar / double(traced) : 0.0;
    for (const TexelEstimate& e : est) {
        r.mean_paths += e.paths;
        if (e.paths >= 2.0f && e.buried()) {
            ++r.buried;
            continue;
        }
        const double y = e.paths > 0.0f ? e.luminance() : ybar, se = e.std_error(), n = e.paths;
        TexelPathSampler::Sums sums;
        sums.rgb = e.sum;
        sums.paths = e.paths;
        sums.sum_y = e.sum_y;
        sums.sum_y2 = e.sum_y2;
        sums.back = e.back;
        sums.dropped = e.dropped;
        const bool closed = refine_texel_closed(sums, rule);
        r.open += !closed;
        if (n >= 2.0) {
            rel += se / std::max(y, std::max(floor_, 1e-30));
            ++with_se;
        }
        const double w = closed ? 1.0 : n / (n + vct_paths_);
        err2 += (1.0 - w) * (1.0 - w) * rho * rho * y * y + w * w * se * se;
        sum_y += y;
    }
    if (r.texels) r.mean_paths /= double(r.texels);
    if (with_se) r.mean_relative_se = rel / double(with_se);
    const std::size_t counted = r.texels - r.buried;
    if (counted && sum_y > 0.0) r.expected_relative_error = std::sqrt(err2 / double(counted)) / (sum_y / double(counted));
    return r;
}

}  // namespace lc
