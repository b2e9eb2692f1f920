#include "apps/common/render_server.h"

#include "engine/fault_injection.h"
#include "engine/gltf_writer.h"
#include "engine/log.h"
#include "engine/shader.h"

#include <algorithm>
#include <cmath>

namespace lc {
namespace {

// Whether two marking camera sets see the same: a client that sends its
// pose again without moving (or whose predictions settle to it, up to float
// rounding) moves nothing. Within 1e-5 of the scene radius and about 0.2
// degrees: far below what marking's depth test or a specular cone resolves.
bool same_views(const std::vector<CameraPose>& a, const std::vector<CameraPose>& b, float scene_radius) {
    if (a.size() != b.size()) return false;
    const float position_tolerance = 1e-5f * std::max(scene_radius, 1e-6f);
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double turn = 1.0 - std::abs(glm::dot(glm::dquat(a[i].orientation), glm::dquat(b[i].orientation)));
        if (glm::distance(a[i].position, b[i].position) > position_tolerance || turn > 1e-6 ||
            std::abs(a[i].yfov - b[i].yfov) > 1e-6f || std::abs(a[i].aspect - b[i].aspect) > 1e-6f * a[i].aspect)
            return false;
    }
    return true;
}

Light light_from(const proto::LightAdd& add) {
    Light l;
    l.type = add.kind == proto::LightKind::Directional ? LightType::Directional
             : add.kind == proto::LightKind::Spot     ? LightType::Spot
                                                      : LightType::Point;
    l.name = "client-light";
    l.intensity = l.type == LightType::Directional ? 3.0f : 10.0f;
    return l;
}

void apply_props(Light& l, const proto::LightProps& p) {
    if (p.position) l.position = glm::vec3(*p.position);
    if (p.direction) l.direction = glm::normalize(glm::vec3(*p.direction));
    if (p.color) l.color = glm::vec3(*p.color);
    if (p.intensity) l.intensity = static_cast<float>(*p.intensity);
    if (p.range) l.range = static_cast<float>(*p.range);
    if (p.outer_cone_deg) l.outer_cone = glm::radians(static_cast<float>(*p.outer_cone_deg));
    if (p.inner_cone_deg) l.inner_cone = glm::radians(static_cast<float>(*p.inner_cone_deg));
    l.inner_cone = std::min(l.inner_cone, l.outer_cone);
}

proto::LightState state_of(const Light& l) {
    proto::LightState s;
    s.kind = l.type == LightType::Directional ? proto::LightKind::Directional
             : l.type == LightType::Spot      ? proto::LightKind::Spot
                                              : proto::LightKind::Point;
    s.name = l.name;
    s.position = glm::dvec3(l.position);
    s.direction = glm::dvec3(l.direction);
    s.color = glm::dvec3(l.color);
    s.intensity = l.intensity;
    s.range = l.range;
    s.inner_cone_deg = glm::degrees(static_cast<double>(l.inner_cone));
    s.outer_cone_deg = glm::degrees(static_cast<double>(l.outer_cone));
    return s;
}

// Shared RGB with a client's own A.
FloatImage with_alpha_of(const FloatImage& rgb, const FloatImage& alpha) {
    FloatImage out = rgb;
    for (std::size_t i = 3; i < out.rgba.size(); i += 4) out.rgba[i] = alpha.rgba[i];
    return out;
}

CameraPose pose_of(const proto::CameraMsg& m) {
    CameraPose p;
    p.time = m.time;
    p.position = glm::vec3(m.position);
    p.orientation = glm::normalize(glm::quat(m.orientation));
    p.yfov = glm::radians(static_cast<float>(m.fov_y_deg));
    p.aspect = static_cast<float>(m.aspect);
    return p;
}

}  // namespace

RenderServer::RenderServer(const Scene& scene, RenderServerOptions options)
    : scene_(scene),
      options_(std::move(options)),
      gpu_(scene),
      current_lights_(scene.lights),
      scene_radius_(scene.bounds().radius()),
      scheduler_({options_.bake.lightmap, options_.fill_rows_per_frame, options_.bake.bounces - 1,
                  options_.bake.specular == SpecularMode::View}) {
    // Directional specular needs no eye: one stream serves every viewer.
    if (directional()) options_.per_client_specular = false;
    // The video frame must fit an H.264 level: say so before the (long) first bake.
    const int n = options_.bake.lightmap;
    try {
        h264_level_for(2 * n, n, options_.codec.fps);
    } catch (const std::exception& e) {
        throw std::runtime_error(cat("--lightmap ", n, " streams ", 2 * n, "x", n, " frames: ", e.what(),
                                     "; use a smaller --lightmap (at most 2048)"));
    }
    lights_.update(gpu_, current_lights_);
    baker_ = std::make_unique<LightmapBaker>(gpu_, lights_, options_.bake);
    last_ = baker_->run_frame(scheduler_.plan({true, false, false}), {});
    ++frames_computed_;
    if (options_.fit_curve) options_.curve = fit_tone_curve(baker_->read_lightmap());
    if (options_.refine) {
        refiner_ = std::make_unique<LightmapRefiner>(scene, options_.bake.lightmap, options_.refine_options);
        refiner_->resolve(baker_->tsg(), baker_->lightmap(), baker_->buried(), {}, nullptr,
                          directional() ? baker_->direction() : 0);
    }
    log_info("tone curve: ", options_.curve.json());
    // The codec string comes from the SPS x264 writes for these settings.
    auto encoder = std::make_unique<LightmapEncoder>(options_.bake.lightmap, options_.codec, options_.curve, frame_layout());
    codec_string_ = encoder->codec_string();
    if (!options_.per_client_specular) shared_encoder_ = std::move(encoder);
    packer_ = std::make_unique<GpuFramePacker>(options_.bake.lightmap);
    if (options_.hold_out_of_view) streamed_ = std::make_unique<StreamedLightmap>(options_.bake.lightmap, directional());
    if (!options_.listen) return;

    if (options_.network.shader_root.empty()) options_.network.shader_root = shader_dir();
    std::filesystem::create_directories(options_.network.scene_root);
    write_gltf(scene, options_.network.scene_root / "scene.gltf");
    const auto watch = [](const std::filesystem::path& path) {
        std::error_code ec;
        WatchedFile w{path, std::filesystem::file_size(path, ec), std::filesystem::last_write_time(path, ec), false};
        return w;
    };
    for (const auto& entry : std::filesystem::directory_iterator(options_.network.scene_root))
        if (entry.is_regular_file()) served_files_.push_back(watch(entry.path()));
    if (std::error_code ec; std::filesystem::is_regular_file(scene.source, ec)) source_file_ = watch(scene.source);
    StreamServerHooks hooks;
    hooks.on_open = [this](int c) { return on_open(c); };
    hooks.on_ready = [this](int c) { on_ready(c); };
    hooks.on_text = [this](int c, std::string_view t) { on_text(c, t); };
    hooks.on_binary = [this](int c, std::string_view) { net_->close_client(c, proto::kCloseUnsupportedData, "v1 clients send no binary messages"); };
    hooks.on_close = [this](int c) {
        clients_.erase(c);
        if (newest_client_ == c) newest_client_ = 0;
    };
    hooks.status_json = [this] { return status_json(); };
    hooks.metrics_text = [this] { return metrics_text(); };
    hooks.health = [] { return std::string(); };   // a lost GPU or failing encoder ends the process (exit 3)
    net_ = std::make_unique<StreamServer>(options_.network, hooks);
    next_frame_ = std::chrono::steady_clock::now();
}

RenderServer::~RenderServer() {
    // Closing the network calls back into this object (on_close): do it while
    // every member is still alive.
    net_.reset();
}

double RenderServer::now() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string RenderServer::on_open(int client) {
    ClientState& c = clients_[client];
    c.stats_time = now();
    c.messages = RateLimiter(options_.max_message_rate, std::max(options_.max_message_rate, 1.0));
    c.edits = RateLimiter(options_.max_edit_rate, std::max(options_.max_edit_rate, 1.0));
    if (options_.per_client_specular) {
        // Starts from the shared lightmap; its own view's A replaces the
        // shared one as soon as it sends a camera.
        const int n = options_.bake.lightmap;
        c.specular = Texture::create(GL_TEXTURE_2D);
        glTextureStorage2D(c.specular.id(), 1, GL_RGBA16F, n, n);
        glCopyImageSubData(published_lightmap(), GL_TEXTURE_2D, 0, 0, 0, 0, c.specular.id(), GL_TEXTURE_2D, 0, 0, 0, 0,
                           n, n, 1);
        c.encoder = std::make_unique<LightmapEncoder>(n, options_.codec, options_.curve);
    }
    proto::Hello h = proto::make_hello(static_cast<std::uint32_t>(options_.bake.lightmap), directional());
    h.client_id = static_cast<std::uint64_t>(client);
    h.scene_url = "/scene/scene.gltf";
    h.codec = codec_string_;
    h.tone_curve = nlohmann::json::parse(options_.curve.json());
    h.frame_rate = options_.fps;
    h.max_message_bytes = options_.network.max_message_bytes;
    h.light_edits_need_token = true;
    return proto::to_json(h);
}

std::string RenderServer::lights_text() const {
    proto::LightsMsg m;
    for (const Light& l : current_lights_) m.lights.push_back(state_of(l));
    return proto::to_json(m);
}

void RenderServer::on_ready(int client) { net_->send_text(client, lights_text()); }

void RenderServer::reply_error(int client, const std::string& code, const std::string& message) {
    net_->send_text(client, proto::to_json(proto::ErrorMsg{code, message}));
    auto it = clients_.find(client);
    if (it != clients_.end() && ++it->second.errors > options_.max_errors)
        net_->close_client(client, proto::kClosePolicy, "too many bad messages");
}

void RenderServer::on_text(int client, std::string_view text) {
    ClientState& state = clients_[client];
    if (!state.messages.allow(now()))
        return reply_error(client, proto::kRateLimited,
                           cat("over ", options_.max_message_rate, " messages per second: message dropped"));
    auto parsed = proto::parse_client_message(text, options_.network.max_message_bytes);
    if (auto* err = std::get_if<proto::ParseError>(&parsed)) {
        if (const int close = proto::close_code_for(err->code)) net_->close_client(client, close, err->message);
        else reply_error(client, err->code, err->message);
        return;
    }
    const proto::ClientMessage& m = std::get<proto::ClientMessage>(parsed);
    if (const auto* cam = std::get_if<proto::CameraMsg>(&m)) {
        ClientState& c = clients_[client];
        if (c.reckoning.add(pose_of(*cam))) {
            camera_moved_ = true;
            newest_client_ = client;
        }
    } else if (const auto* edit = std::get_if<proto::LightEdit>(&m)) {
        handle(client, *edit);
    } else if (const auto* ping = std::get_if<proto::Ping>(&m)) {
        net_->send_text(client, proto::to_json(proto::Pong{ping->id, ping->time, now()}));
    }
    // ClientStats and Pong need no answer.
}

void RenderServer::handle(int client, const proto::LightEdit& edit) {
    if (!clients_[client].edits.allow(now()))
        return reply_error(client, proto::kRateLimited,
                           cat("over ", options_.max_edit_rate, " light edits per second: edit dropped"));
    if (!proto::tokens_match(edit.token, options_.token)) {
        reply_error(client, proto::kUnauthorized, options_.token.empty() ? "this server takes no light edits (no --token)"
                                                                         : "light edit: wrong token");
        return;
    }
    const std::size_t n = current_lights_.size();
    if (const auto* change = std::get_if<proto::LightChange>(&edit.op)) {
        if (change->index >= n) return reply_error(client, proto::kBadLight, cat("light ", change->index, " does not exist (", n, " lights)"));
        apply_props(current_lights_[change->index], change->props);
    } else if (const auto* add = std::get_if<proto::LightAdd>(&edit.op)) {
        if (n >= static_cast<std::size_t>(kMaxLights)) return reply_error(client, proto::kBadLight, "too many lights");
        Light l = light_from(*add);
        apply_props(l, add->props);
        current_lights_.push_back(l);
    } else if (const auto* remove = std::get_if<proto::LightRemove>(&edit.op)) {
        if (remove->index >= n) return reply_error(client, proto::kBadLight, cat("light ", remove->index, " does not exist (", n, " lights)"));
        current_lights_.erase(current_lights_.begin() + remove->index);
    }
    ++light_edits_;
    lights_edited();
}

void RenderServer::set_lights(std::vector<Light> lights) {
    if (lights.size() > static_cast<std::size_t>(kMaxLights)) lights.resize(kMaxLights);
    current_lights_ = std::move(lights);
    lights_edited();
}

void RenderServer::lights_edited() {
    lights_changed_ = true;
    if (!net_) return;
    // Every client draws direct light itself: it needs the new list.
    const std::string text = lights_text();
    for (const auto& [id, c] : clients_) net_->send_text(id, text);
}

void RenderServer::set_local_camera(const CameraPose& pose) {
    if (local_.add(pose)) camera_moved_ = true;
}

std::vector<CameraPose> RenderServer::marking_cameras() const {
    // The view the shared A follows comes first (the local viewer, else the
    // newest client camera); then every other current pose, then predicted
    // ones while there is room.
    std::vector<const DeadReckoning*> order;
    if (!local_.empty()) order.push_back(&local_);
    if (newest_client_ && clients_.count(newest_client_) && !clients_.at(newest_client_).reckoning.empty())
        order.push_back(&clients_.at(newest_client_).reckoning);
    for (const auto& [id, c] : clients_)
        if (!c.reckoning.empty() && id != newest_client_) order.push_back(&c.reckoning);
    std::vector<CameraPose> cameras;
    for (const DeadReckoning* r : order)
        if (cameras.size() < kMaxMarkCameras) cameras.push_back(r->latest());
    for (const DeadReckoning* r : order)
        for (const CameraPose& p : r->predict())
            if (cameras.size() < kMaxMarkCameras) cameras.push_back(p);
    return cameras;
}

void RenderServer::frame() {
    if (lights_changed_) lights_.update(gpu_, current_lights_);
    const std::vector<CameraPose> cameras = marking_cameras();
    FrameEvents events;
    // A camera message moves something only if the views to mark differ from the last marked.
    events.camera_moved = camera_moved_ && !cameras.empty() && !same_views(cameras, last_marked_cameras_, scene_radius_);
    events.lights_changed = lights_changed_;
    camera_moved_ = lights_changed_ = false;
    const FramePlan plan = scheduler_.plan(events);
    if (plan.mark_visible) last_marked_cameras_ = cameras;
    // Per-client streams trace A per client; the shared lightmap's A is then
    // only needed by a local viewer (the studio).
    const bool shared_specular = !options_.per_client_specular || !local_.empty();
    const auto frame_start = std::chrono::steady_clock::now();
    // What the clients have now stays what they get out of view until the light settles.
    if (streamed_ && plan.strategy == Strategy::LightChange)
        streamed_->hold(published_lightmap(), directional() ? published_direction() : 0);
    if (streamed_ && plan.strategy == Strategy::Full) streamed_->release();
    // Before the cone tracing: the CPU engine starts on the new lights while
    // the frame runs (a light change's frame is the longest).
    const bool relit = plan.strategy == Strategy::LightChange || plan.strategy == Strategy::Full;
    if (refiner_ && relit) refiner_->reset(lights_);
    last_ = baker_->run_frame(plan, cameras, shared_specular);
    ++frames_computed_;
    marked_texels_total_ += last_.marked;
    if (last_.strategy != Strategy::Idle)
        log_debug("server frame: ", to_string(last_.strategy), ", ", last_.marked, " texels marked");
    bool refined = false, published_background = false;
    double resolve_ms = 0.0;
    if (refiner_) {
        StageTimer timer;
        // Only the frame's spare time: what the period leaves after this
        // frame's cone tracing and the publishing of a refined frame.
        const double period_ms = 1000.0 / options_.fps;
        const double used_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frame_start).count();
        double budget = std::min(options_.refine_ms, period_ms - used_ms - publish_ms_);
        const bool background = refiner_->engine() == RefineEngine::Cpu;
        if (background) budget = background_publish_budget(budget, events.camera_moved);
        const auto refine_start = std::chrono::steady_clock::now();
        last_refine_ = refiner_->refine(lights_, budget, baker_->marker().markmap(), plan.mark_visible, &timer);
        last_resolved_ = 0;
        if (last_refine_.paths > 0 || last_.marked > 0) {
            const ChangeThreshold change{options_.curve.exposure, options_.curve.white, options_.refine_change_codes};
            last_resolved_ = refiner_->resolve(baker_->tsg(), baker_->lightmap(), baker_->buried(), change, &timer,
                                               directional() ? baker_->direction() : 0);
        }
        refined = last_resolved_ > 0;
        for (const auto& [name, t] : timer.totals()) {
            last_.stages[name == "dilate" ? "refine_dilate" : name] += t;
            if (name == "refine_pool" || name == "refine_resolve" || name == "dilate") resolve_ms += t.cpu_ms;
        }
        if (background && budget > 0.0) {
            // The CPU engine's whole publish: the copy of its sums, pooling,
            // resolve and dilation, finished (a software GL runs it on the
            // cores the paths want).
            glFinish();
            resolve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - refine_start).count();
            published_background = true;
            log_debug("refinement: published the cpu engine's sums in ", resolve_ms, " ms");
        }
    }
    // What the clients get changed: with the hold on, only if a texel in view
    // changed, or the hold ends (the settled lightmap goes out).
    bool changed = last_.marked > 0 || refined;
    if (holding_out_of_view()) {
        if (light_settling()) {
            StageTimer timer;
            // A camera move follows too: what it brings into view must not show the old light.
            const bool follow =
                !options_.hold_bounces || plan.strategy == Strategy::LightChange || events.camera_moved;
            const std::size_t in_view_changed =
                follow ? streamed_->follow_in_view(baker_->tsg(), baker_->buried(), baker_->marker().in_view(),
                                                   published_lightmap(), directional() ? published_direction() : 0,
                                                   options_.bake.dilate, &timer)
                       : 0;
            // Per-client streams' own A follows their cameras, held or not.
            changed = in_view_changed > 0 || (options_.per_client_specular && last_.marked_specular > 0);
            for (const auto& [name, t] : timer.totals()) last_.stages[name] += t;
        } else {
            streamed_->release();   // settled: this frame sends all of it
            changed = true;
        }
    }
    const bool measure_publish = (refined && last_.marked == 0) || published_background;
    const auto note_publish = [&](double ms) { publish_ms_ = publish_ms_ <= 0.0 ? ms : 0.8 * publish_ms_ + 0.2 * ms; };
    if (!net_ || net_->client_count() == 0) {
        // Without clients only the CPU engine's publishing is measured: the gpu
        // engine's budget leaves room for encoding and sending, which do not happen.
        if (published_background) note_publish(resolve_ms);
        return;
    }
    const auto publish_start = std::chrono::steady_clock::now();
    if (options_.per_client_specular) send_per_client_frames(changed);
    else send_shared_frame(changed);
    if (measure_publish)
        note_publish(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - publish_start).count() + resolve_ms);
}

double RenderServer::background_publish_budget(double spare_ms, bool viewer_moved) {
    // The CPU engine traces whatever the frame does; what costs the frame is
    // copying its sums and publishing them (pooling, resolve, dilation,
    // encoding). So a frame publishes only after a pause of kPublishPause
    // times that cost (publishing takes at most 1 / (1 + kPublishPause) of the
    // machine, the rest is left to the paths). While a viewer moves, its
    // cadence comes first: only a frame with that much spare time publishes.
    // Otherwise spare time or not (a light change's long fill on a slow GL,
    // whose frames never have any, shows the paths as they come).
    if (viewer_moved && spare_ms <= 0.0) return 0.0;
    const auto now = std::chrono::steady_clock::now();
    const double pause_s = kPublishPause * publish_ms_ / 1000.0;
    if (now - last_background_publish_ < std::chrono::duration<double>(pause_s)) return 0.0;
    last_background_publish_ = now;
    return std::max(spare_ms, 1.0);   // any positive budget: the CPU engine's refine call only publishes
}

void RenderServer::close_all(int code, const std::string& reason) {
    if (!net_) return;
    for (const int id : client_ids()) net_->close_client(id, code, reason);
    for (int i = 0; i < 50 && net_->client_count() > 0; ++i) net_->service(10);
}

void RenderServer::fail(const std::string& why) {
    log_error(why, "; closing every client with 1011");
    close_all(proto::kCloseInternal, why.substr(0, 120));
    throw ServerFault(why);
}

void RenderServer::check_gpu() {
    // With EGL's lose-context-on-reset strategy a GPU reset shows here; the
    // context's objects are gone, so the server cannot carry on.
    const GLenum reset = fault_due("gl-context-lost") ? GL_UNKNOWN_CONTEXT_RESET : glGetGraphicsResetStatus();
    if (reset == GL_NO_ERROR) {
        // A GL error inside a frame: out of memory cannot be served through;
        // anything else is a bug to report once (the lightmap of the last good
        // frames is still what clients have).
        for (GLenum error; (error = fault_due("gl-out-of-memory") ? GL_OUT_OF_MEMORY : glGetError()) != GL_NO_ERROR;) {
            if (error == GL_OUT_OF_MEMORY) fail("the GPU ran out of memory (GL_OUT_OF_MEMORY); restart the server with a smaller --lightmap or --voxels");
            if (reported_gl_errors_.insert(error).second)
                log_error("GL error 0x", std::hex, error, std::dec, " in a server frame (reported once per code; serving goes on)");
        }
        return;
    }
    const char* what = reset == GL_GUILTY_CONTEXT_RESET     ? "caused by this server"
                       : reset == GL_INNOCENT_CONTEXT_RESET ? "caused by another process"
                                                            : "cause unknown";
    fail(cat("the GPU context was lost (reset ", what, "); restart the server"));
}

void RenderServer::check_files() {
    // The page loads /scene/ from files on disk: one that vanished (a cleaner
    // of /tmp) or changed is written again from the scene in memory.
    bool rewrite = false;
    for (const WatchedFile& w : served_files_) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(w.path, ec);
        if (ec || size != w.size) {
            log_warn("served scene file ", w.path.string(), ec ? " vanished" : " changed", "; writing it again");
            rewrite = true;
        }
    }
    if (rewrite) {
        try {
            std::filesystem::create_directories(options_.network.scene_root);
            write_gltf(scene_, options_.network.scene_root / "scene.gltf");
            for (WatchedFile& w : served_files_) {
                std::error_code ec;
                w.size = std::filesystem::file_size(w.path, ec);
            }
        } catch (const std::exception& e) {
            log_error("cannot write the served scene again: ", e.what(), " (the page cannot load it until this is fixed)");
        }
    }
    // The source glTF is read once: tell the operator an edit needs a restart.
    if (source_file_) {
        std::error_code ec, ec2;
        const auto size = std::filesystem::file_size(source_file_->path, ec);
        const auto mtime = std::filesystem::last_write_time(source_file_->path, ec2);
        const bool changed = ec || ec2 || size != source_file_->size || mtime != source_file_->mtime;
        if (changed && !source_file_->reported)
            log_warn("the scene file ", source_file_->path.string(), ec ? " vanished" : " changed on disk",
                     "; still serving the scene loaded at start (restart the server to load it)");
        source_file_->reported = changed;
    }
}

void RenderServer::send_per_client_frames(bool changed) {
    StageTimer timer;
    for (auto& [id, c] : clients_) {
        if (!c.encoder) continue;   // its encoder failed: it is being closed
        const bool need_key = net_->client_needs_key(id);
        if (!changed && !need_key) continue;
        // Its own view's specular part over the texels this frame marked, when
        // its A can have changed: it moved, or the light did (another client's
        // move alone changes none of this client's A).
        const bool has_pose = !c.reckoning.empty();
        const double pose_time = has_pose ? c.reckoning.latest().time : 0.0;
        const bool lighting_changed = last_.strategy == Strategy::LightChange || last_.strategy == Strategy::Full;
        if (changed && has_pose && last_.marked_specular > 0 && (pose_time != c.traced_pose_time || lighting_changed)) {
            baker_->trace_specular(c.specular.id(), c.reckoning.latest().position, &timer);
            c.traced_pose_time = pose_time;
        }
        bool is_key = false;
        std::vector<std::uint8_t> au;
        try {
            StageScope scope(&timer, "encode");
            // The shared RGB and its own A, packed on the GPU.
            au = c.encoder->encode_packed(packer_->pack(streamed_lightmap(), c.specular.id(), 0, c.encoder->curve(),
                                                        FrameLayout::RgbLeftAlphaRight),
                                          need_key, &is_key);
        } catch (const std::exception& e) {
            // One client's stream is lost, not the others'.
            log_error("client ", id, ": ", e.what(), "; closing it with 1011");
            c.encoder.reset();
            net_->close_client(id, proto::kCloseInternal, "encoder error");
            continue;
        }
        proto::FrameHeader header;
        header.key_frame = is_key;
        header.frame_number = c.frame_number++;
        header.server_time_us = static_cast<std::uint64_t>(now() * 1e6);
        header.has_pose_time = has_pose;
        header.pose_time = pose_time;
        header.marked_texels = static_cast<std::uint32_t>(last_.marked);
        if (net_->send_frame(id, proto::encode_frame(header, au), is_key)) {
            c.last_frame_time = now();
            ++frames_encoded_;
        } else {
            --c.frame_number;   // not sent: the next one keeps the numbering gap-free
        }
    }
    for (const auto& [name, t] : timer.totals()) last_.stages[name == "specular" ? "specular_clients" : name] += t;
}

void RenderServer::send_shared_frame(bool changed) {
    const bool need_key = net_->any_client_needs_key();
    if (!changed && !need_key) return;
    bool is_key = false;
    std::vector<std::uint8_t> au;
    try {
        au = shared_encoder_->encode_packed(packer_->pack(streamed_lightmap(), streamed_lightmap(),
                                                          directional() ? streamed_direction() : 0,
                                                          shared_encoder_->curve(), shared_encoder_->layout()),
                                            need_key, &is_key);
        encoder_failures_ = 0;
    } catch (const std::exception& e) {
        // A fresh encoder and a key frame for everyone next frame; give up
        // after max_encoder_failures in a row.
        if (++encoder_failures_ >= options_.max_encoder_failures)
            fail(cat("the encoder failed ", encoder_failures_, " frames in a row (", e.what(), ")"));
        log_error(e.what(), "; starting a new encoder, clients resync on its key frame");
        shared_encoder_ = std::make_unique<LightmapEncoder>(options_.bake.lightmap, options_.codec, options_.curve, frame_layout());
        net_->resync_all();
        return;
    }
    proto::FrameHeader header;
    header.key_frame = is_key;
    header.frame_number = frame_number_++;
    header.server_time_us = static_cast<std::uint64_t>(now() * 1e6);
    const auto newest = clients_.find(newest_client_);
    header.has_pose_time = newest != clients_.end() && !newest->second.reckoning.empty();
    header.pose_time = header.has_pose_time ? newest->second.reckoning.latest().time : 0.0;
    header.marked_texels = static_cast<std::uint32_t>(last_.marked);
    net_->broadcast_frame(proto::encode_frame(header, au), is_key);
    for (auto& [id, c] : clients_) c.last_frame_time = now();
    ++frames_encoded_;
}

void RenderServer::send_stats() {
    const double t = now();
    std::map<std::string, double> stage_ms;
    for (const auto& [name, s] : last_.stages) stage_ms[name] = s.cpu_ms;
    for (auto& [id, c] : clients_) {
        const StreamServer::ClientTraffic traffic = net_->traffic(id);
        const double dt = std::max(t - c.stats_time, 1e-3);
        proto::ServerStats s;
        s.clients = static_cast<std::uint32_t>(clients_.size());
        s.frames_sent = traffic.frames_sent;
        s.bitrate_kbps = (traffic.bytes_sent - c.stats_bytes) * 8.0 / 1000.0 / dt;
        s.fps = (traffic.frames_sent - c.stats_frames) / dt;
        s.marked_texels = last_.marked;
        s.lightmap_age_ms = c.last_frame_time > 0.0 ? (t - c.last_frame_time) * 1000.0 : 0.0;
        s.stage_ms = stage_ms;
        s.extra = {{"strategy", to_string(last_.strategy)}, {"per_client_specular", options_.per_client_specular},
                   {"specular", to_string(options_.bake.specular)}};
        net_->send_text(id, proto::to_json(s));
        c.stats_time = t;
        c.stats_bytes = traffic.bytes_sent;
        c.stats_frames = traffic.frames_sent;
    }
}

void RenderServer::step(int timeout_ms) {
    if (net_) net_->service(timeout_ms);
    const auto t = std::chrono::steady_clock::now();
    if (net_ && now() >= next_stats_) {
        next_stats_ = now() + options_.stats_interval_s;
        send_stats();
    }
    if (net_ && now() >= next_file_check_) {
        next_file_check_ = now() + options_.file_check_interval_s;
        check_files();
    }
    if (t < next_frame_) return;
    next_frame_ = t + std::chrono::microseconds(static_cast<long long>(1e6 / options_.fps));
    frame();
    check_gpu();
    recent_frame_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
    if (recent_frame_ms_.size() > 64) recent_frame_ms_.pop_front();
    frame_ms_histogram_.observe(recent_frame_ms_.back());
}

FloatImage RenderServer::client_lightmap(int client) const {
    const FloatImage streamed = baker_->read_texture(streamed_lightmap());
    auto it = clients_.find(client);
    if (it == clients_.end() || !options_.per_client_specular) return streamed;
    return with_alpha_of(streamed, baker_->read_texture(it->second.specular.id()));
}

std::vector<int> RenderServer::client_ids() const {
    std::vector<int> ids;
    for (const auto& [id, c] : clients_) ids.push_back(id);
    return ids;
}

double RenderServer::bitrate_kbps() const { return bytes_sent() * 8.0 / 1000.0 / std::max(now(), 1e-3); }

nlohmann::json RenderServer::refine_status() const {
    if (!refiner_) return {{"enabled", false}};
    const double texels = double(std::max<std::size_t>(refiner_->tracer().texel_count(), 1));
    nlohmann::json status = {{"enabled", true},
            {"converged", refiner_->converged()},
            {"open_texels", last_refine_.open},
            {"visible_open_texels", last_refine_.visible_open},
            {"paths_per_texel", double(refiner_->paths_since_reset()) / texels},
            {"last_frame_paths", last_refine_.paths},
            {"last_frame_resolved_texels", last_resolved_},
            {"vct_relative_error", refiner_->vct_rel_error()},
            {"budget_ms", options_.refine_ms},
            {"engine", to_string(refiner_->engine())}};
    if (directional()) status["vct_direction_error"] = refiner_->vct_direction_error();   // RMS |u_cones - u_paths|
    return status;
}

std::string RenderServer::status_json() const {
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, s] : last_.stages) stages[name] = {{"cpu_ms", s.cpu_ms}, {"gpu_ms", s.gpu_ms}};
    const double seconds = std::max(now(), 1e-3);
    return nlohmann::json{{"clients", clients()},
                          {"frames_computed", frames_computed_},
                          {"frames_encoded", frames_encoded_},
                          {"frames_sent", net_ ? net_->frames_sent() : 0},
                          {"frames_dropped", net_ ? net_->frames_dropped() : 0},
                          {"bytes_sent", bytes_sent()},
                          {"bitrate_kbps", bitrate_kbps()},
                          {"lightmap", options_.bake.lightmap},
                          {"codec", codec_string_},
                          {"per_client_specular", options_.per_client_specular},
                          {"specular", to_string(options_.bake.specular)},
                          {"strategy", to_string(last_.strategy)},
                          {"marked_texels", last_.marked},
                          {"holding_out_of_view", holding_out_of_view()},
                          {"stages", stages},
                          {"frame_ms", recent_frame_ms_.empty() ? 0.0 : recent_frame_ms_.back()},
                          {"frame_ms_max64", recent_frame_ms_.empty() ? 0.0
                                             : *std::max_element(recent_frame_ms_.begin(), recent_frame_ms_.end())},
                          {"refused_handshakes", net_ ? net_->refused_handshakes() : 0},
                          {"tls", net_ && net_->tls()},
                          {"refine", refine_status()},
                          {"uptime_s", seconds}}
        .dump();
}

std::string RenderServer::metrics_text() const {
    PrometheusText m;
    m.gauge("lightcast_info", "the served scene and settings (value 1)", 1,
            {{"scene", scene_.source},
             {"lightmap", std::to_string(options_.bake.lightmap)},
             {"specular", to_string(options_.bake.specular)},
             {"per_client_specular", options_.per_client_specular ? "true" : "false"},
             {"codec", codec_string_}});
    m.gauge("lightcast_uptime_seconds", "seconds since the server started", now());
    m.gauge("lightcast_clients", "connected WebSocket clients", double(clients()));
    m.counter("lightcast_frames_computed_total", "server frames run (the scheduler's steps)", double(frames_computed_));
    m.counter("lightcast_frames_encoded_total", "lightmap video frames encoded", double(frames_encoded_));
    m.counter("lightcast_frames_sent_total", "lightmap frames written to client sockets", net_ ? double(net_->frames_sent()) : 0);
    m.counter("lightcast_frames_dropped_total", "frames dropped for clients that fell behind",
              net_ ? double(net_->frames_dropped()) : 0);
    m.counter("lightcast_bytes_sent_total", "lightmap frame bytes written to client sockets", double(bytes_sent()));
    m.counter("lightcast_refused_handshakes_total", "WebSocket handshakes refused (origin, client limit)",
              net_ ? double(net_->refused_handshakes()) : 0);
    m.counter("lightcast_light_edits_total", "light edits applied", double(light_edits_));
    m.gauge("lightcast_marked_texels", "texels the last frame recomputed", double(last_.marked));
    m.counter("lightcast_marked_texels_total", "texels recomputed, summed over frames", double(marked_texels_total_));
    m.histogram("lightcast_frame_duration_milliseconds", "wall time of a server frame (GI, encode, send)",
                frame_ms_histogram_);
    std::vector<std::pair<Labels, double>> stages;
    for (const auto& [name, st] : last_.stages) stages.push_back({{{"stage", name}}, st.cpu_ms});
    m.gauges("lightcast_stage_milliseconds", "the last frame's time per stage", stages);
    m.gauge("lightcast_refine_enabled", "progressive refinement is on (1) or off (0)", refiner_ ? 1 : 0);
    if (refiner_) {
        const double texels = double(std::max<std::size_t>(refiner_->tracer().texel_count(), 1));
        m.gauge("lightcast_refine_converged", "every texel's path-traced estimate is closed (1)", refiner_->converged() ? 1 : 0);
        m.gauge("lightcast_refine_open_texels", "texels still refining", double(last_refine_.open));
        m.gauge("lightcast_refine_paths_per_texel", "paths traced per texel since the last reset",
                double(refiner_->paths_since_reset()) / texels);
    }
    return m.str();
}

}  // namespace lc
