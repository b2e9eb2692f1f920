#include "apps/common/render_server.h"

#include "engine/gltf_writer.h"
#include "engine/log.h"

#include <algorithm>
#include <cmath>

namespace lc {
namespace {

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
      scheduler_({options_.bake.lightmap, options_.fill_rows_per_frame}) {
    std::filesystem::create_directories(options_.network.scene_root);
    write_gltf(scene, options_.network.scene_root / "scene.gltf");
    lights_.update(gpu_, current_lights_);
    baker_ = std::make_unique<LightmapBaker>(gpu_, lights_, options_.bake);
    last_ = baker_->run_frame(scheduler_.plan({true, false, false}), {});
    encoder_ = std::make_unique<LightmapEncoder>(options_.bake.lightmap, options_.codec, options_.curve);
    StreamServerHooks hooks;
    hooks.on_open = [this](int c) { return on_open(c); };
    hooks.on_text = [this](int c, std::string_view t) { on_text(c, t); };
    hooks.on_binary = [this](int c, std::string_view) { net_->close_client(c, proto::kCloseUnsupportedData, "v1 clients send no binary messages"); };
    hooks.on_close = [this](int c) {
        clients_.erase(c);
        if (specular_client_ == c) specular_client_ = 0;
    };
    hooks.status_json = [this] { return status_json(); };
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
    clients_[client] = ClientState{};
    proto::Hello h = proto::make_hello(static_cast<std::uint32_t>(options_.bake.lightmap));
    h.client_id = static_cast<std::uint64_t>(client);
    h.scene_url = "/scene/scene.gltf";
    h.codec = encoder_->codec_string();
    h.tone_curve = nlohmann::json::parse(encoder_->curve().json());
    h.frame_rate = options_.fps;
    h.max_message_bytes = options_.network.max_message_bytes;
    h.light_edits_need_token = true;
    return proto::to_json(h);
}

void RenderServer::reply_error(int client, const std::string& code, const std::string& message) {
    net_->send_text(client, proto::to_json(proto::ErrorMsg{code, message}));
    auto it = clients_.find(client);
    if (it != clients_.end() && ++it->second.errors > options_.max_errors)
        net_->close_client(client, proto::kClosePolicy, "too many bad messages");
}

void RenderServer::on_text(int client, std::string_view text) {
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
            c.has_pose = true;
            c.last_seen = now();
            camera_moved_ = true;
            specular_client_ = client;
            specular_pose_time_ = cam->time;
        }
    } else if (const auto* edit = std::get_if<proto::LightEdit>(&m)) {
        handle(client, *edit);
    } else if (const auto* ping = std::get_if<proto::Ping>(&m)) {
        net_->send_text(client, proto::to_json(proto::Pong{ping->id, ping->time, now()}));
    }
    // ClientStats and Pong need no answer.
}

void RenderServer::handle(int client, const proto::LightEdit& edit) {
    if (options_.token.empty() || edit.token != options_.token) {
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
    lights_changed_ = true;
}

std::vector<CameraPose> RenderServer::marking_cameras() const {
    // The client whose view the specular part follows comes first; then every
    // client's current pose, then the predicted ones while there is room.
    std::vector<int> order;
    if (specular_client_ && clients_.count(specular_client_) && clients_.at(specular_client_).has_pose)
        order.push_back(specular_client_);
    for (const auto& [id, c] : clients_)
        if (c.has_pose && id != specular_client_) order.push_back(id);
    std::vector<CameraPose> cameras;
    for (int id : order) cameras.push_back(clients_.at(id).reckoning.latest());
    for (int id : order)
        for (const CameraPose& p : clients_.at(id).reckoning.predict())
            if (cameras.size() < kMaxMarkCameras) cameras.push_back(p);
    return cameras;
}

void RenderServer::frame() {
    if (lights_changed_) lights_.update(gpu_, current_lights_);
    const std::vector<CameraPose> cameras = marking_cameras();
    FrameEvents events;
    events.camera_moved = camera_moved_ && !cameras.empty();
    events.lights_changed = lights_changed_;
    camera_moved_ = lights_changed_ = false;
    const FramePlan plan = scheduler_.plan(events);
    last_ = baker_->run_frame(plan, cameras);
    if (last_.strategy != Strategy::Idle)
        log_debug("server frame: ", to_string(last_.strategy), ", ", last_.marked, " texels marked");
    const bool need_key = net_->any_client_needs_key();
    if (last_.marked == 0 && !need_key) return;   // nothing changed: nothing to send
    if (net_->client_count() == 0) return;
    bool is_key = false;
    const std::vector<std::uint8_t> au = encoder_->encode(baker_->read_lightmap(), need_key, &is_key);
    proto::FrameHeader header;
    header.key_frame = is_key;
    header.frame_number = frame_number_++;
    header.server_time_us = static_cast<std::uint64_t>(now() * 1e6);
    header.has_pose_time = specular_client_ != 0;
    header.pose_time = header.has_pose_time ? specular_pose_time_ : 0.0;
    header.marked_texels = static_cast<std::uint32_t>(last_.marked);
    net_->broadcast_frame(proto::encode_frame(header, au), is_key);
    ++frames_encoded_;
}

void RenderServer::step(int timeout_ms) {
    net_->service(timeout_ms);
    const auto t = std::chrono::steady_clock::now();
    if (t < next_frame_) return;
    next_frame_ = t + std::chrono::microseconds(static_cast<long long>(1e6 / options_.fps));
    frame();
}

std::string RenderServer::status_json() const {
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, s] : last_.stages) stages[name] = {{"cpu_ms", s.cpu_ms}, {"gpu_ms", s.gpu_ms}};
    const double seconds = std::max(now(), 1e-3);
    return nlohmann::json{{"clients", net_->client_count()},
                          {"frames_encoded", frames_encoded_},
                          {"frames_sent", net_->frames_sent()},
                          {"frames_dropped", net_->frames_dropped()},
                          {"bytes_sent", net_->bytes_sent()},
                          {"bitrate_kbps", net_->bytes_sent() * 8.0 / 1000.0 / seconds},
                          {"lightmap", options_.bake.lightmap},
                          {"codec", encoder_->codec_string()},
                          {"strategy", to_string(last_.strategy)},
                          {"marked_texels", last_.marked},
                          {"stages", stages},
                          {"uptime_s", seconds}}
        .dump();
}

}  // namespace lc
