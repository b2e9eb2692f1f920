#include "streaming/stream_server.h"

#include <libwebsockets.h>

#include "engine/log.h"
#include "streaming/prometheus_text.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace lc {
namespace {

// What lws keeps per connection: our client id (0 = not a WebSocket client).
struct SessionData {
    int client;
    bool status_pending;
};

StreamServer* server_of(lws* wsi) {
    return static_cast<StreamServer*>(lws_context_user(lws_get_context(wsi)));
}

int ws_callback(lws* wsi, lws_callback_reasons reason, void* user, void* in, std::size_t len) {
    StreamServer* s = server_of(wsi);
    return s ? s->on_ws_event(wsi, reason, user, in, len) : 0;
}

int http_callback(lws* wsi, lws_callback_reasons reason, void* user, void* in, std::size_t len) {
    StreamServer* s = server_of(wsi);
    if (s && s->on_http_event(wsi, reason, user, in, len) != 0) return -1;
    return lws_callback_http_dummy(wsi, reason, user, in, len);
}

}  // namespace

struct StreamServer::Impl {
    lws_sorted_usec_list_t wake = {};   // bounds how long one service() may sleep
    lws_protocols protocols[3] = {};
    lws_http_mount status_mount = {}, metrics_mount = {}, health_mount = {}, scene_mount = {}, shader_mount = {}, web_mount = {};
    lws_protocol_vhost_options mimetypes[10] = {};
};

StreamServer::StreamServer(StreamServerOptions options, StreamServerHooks hooks)
    : options_(std::move(options)), hooks_(std::move(hooks)), impl_(std::make_unique<Impl>()) {
    lws_set_log_level(LLL_ERR, nullptr);
    web_root_ = std::filesystem::absolute(options_.web_root).string();
    scene_root_ = std::filesystem::absolute(options_.scene_root).string();
    shader_root_ = options_.shader_root.empty() ? std::string() : std::filesystem::absolute(options_.shader_root).string();
    Impl& m = *impl_;
    m.protocols[0] = {"http", http_callback, sizeof(SessionData), 0, 0, nullptr, 0};
    m.protocols[1] = {"lightcast.v1", ws_callback, sizeof(SessionData), 4096, 0, nullptr, 0};
    static const char* const kTypes[][2] = {{".gltf", "model/gltf+json"}, {".glb", "model/gltf-binary"},
                                            {".bin", "application/octet-stream"}, {".json", "application/json"},
                                            {".mjs", "text/javascript"}, {".wasm", "application/wasm"},
                                            {".exr", "image/x-exr"}, {".glsl", "text/plain"},
                                            {".vert", "text/plain"}, {".frag", "text/plain"}};
    constexpr int kCount = sizeof(kTypes) / sizeof(kTypes[0]);
    static_assert(kCount <= sizeof(Impl::mimetypes) / sizeof(Impl::mimetypes[0]));
    for (int i = 0; i < kCount; ++i) {
        m.mimetypes[i].name = kTypes[i][0];
        m.mimetypes[i].value = kTypes[i][1];
        m.mimetypes[i].next = i + 1 < kCount ? &m.mimetypes[i + 1] : nullptr;
    }
    m.web_mount.mountpoint = "/";
    m.web_mount.mountpoint_len = 1;
    m.web_mount.origin = web_root_.c_str();
    m.web_mount.def = "index.html";
    m.web_mount.origin_protocol = LWSMPRO_FILE;
    m.web_mount.extra_mimetypes = &m.mimetypes[0];
    m.web_mount.protocol = "http";   // files get their headers from our callback too (CORS)
    m.scene_mount = m.web_mount;
    m.scene_mount.mountpoint = "/scene";
    m.scene_mount.mountpoint_len = 6;
    m.scene_mount.origin = scene_root_.c_str();
    m.scene_mount.def = "scene.gltf";
    m.scene_mount.mount_next = &m.web_mount;
    if (!shader_root_.empty()) {
        // The page compiles the same shaders/common/ sources as the native renderer.
        m.shader_mount = m.web_mount;
        m.shader_mount.mountpoint = "/shaders";
        m.shader_mount.mountpoint_len = 8;
        m.shader_mount.origin = shader_root_.c_str();
        m.shader_mount.def = nullptr;
        m.shader_mount.mount_next = &m.web_mount;
        m.scene_mount.mount_next = &m.shader_mount;
    }
    m.status_mount.mountpoint = "/status";
    m.status_mount.mountpoint_len = 7;
    m.status_mount.origin = "http";
    m.status_mount.origin_protocol = LWSMPRO_CALLBACK;
    m.status_mount.mount_next = &m.metrics_mount;
    m.metrics_mount = m.status_mount;
    m.metrics_mount.mountpoint = "/metrics";
    m.metrics_mount.mountpoint_len = 8;
    m.metrics_mount.mount_next = &m.health_mount;
    m.health_mount = m.status_mount;
    m.health_mount.mountpoint = "/healthz";
    m.health_mount.mountpoint_len = 8;
    m.health_mount.mount_next = &m.scene_mount;

    lws_context_creation_info info = {};
    info.port = options_.port;   // 0: the kernel picks a free port
    info.iface = options_.bind.c_str();
    info.protocols = m.protocols;
    info.mounts = &m.status_mount;
    info.user = this;
    info.options = LWS_SERVER_OPTION_VALIDATE_UTF8;
    const std::string cert = options_.tls_cert.string(), key = options_.tls_key.string();
    if (options_.tls_cert.empty() != options_.tls_key.empty())
        throw std::runtime_error("TLS needs both a certificate and its private key");
    if (tls()) {
        for (const auto& file : {options_.tls_cert, options_.tls_key})
            if (!std::ifstream(file)) throw std::runtime_error(file.string() + ": cannot read (TLS certificate or key)");
        info.options |= LWS_SERVER_OPTION_DO_SSL_GLOBAL_INIT;
        info.ssl_cert_filepath = cert.c_str();
        info.ssl_private_key_filepath = key.c_str();
    }
    context_ = lws_create_context(&info);
    if (!context_) {
        std::string why = "cannot listen on " + options_.bind + ":" + std::to_string(options_.port) +
                          " (port in use or address not local?";
        if (tls()) why += " or " + cert + " / " + key + " not a PEM certificate and its key?";
        throw std::runtime_error(why + ")");
    }
    lws_vhost* vh = lws_get_vhost_by_name(context_, "default");
    port_ = vh ? lws_get_vhost_listen_port(vh) : options_.port;
}

StreamServer::~StreamServer() {
    if (context_) lws_context_destroy(context_);
}

void StreamServer::service(int timeout_ms) {
    // lws_service ignores its timeout and sleeps until an event: schedule a
    // wake-up so the owner gets control back for its next frame.
    // (At least 1 ms: shorter delays can fire before the wait is computed,
    // which then falls back to lws's 30 s default.)
    lws_sul_schedule(context_, 0, &impl_->wake, [](lws_sorted_usec_list_t*) {},
                     static_cast<lws_usec_t>(std::max(timeout_ms, 1)) * 1000);
    lws_service(context_, 0);
}

void StreamServer::enqueue(Client& c, const void* data, std::size_t size, bool binary, bool frame) {
    Outgoing out;
    out.bytes.resize(LWS_PRE + size);
    std::memcpy(out.bytes.data() + LWS_PRE, data, size);
    out.binary = binary;
    out.frame = frame;
    c.queue.push_back(std::move(out));
    lws_callback_on_writable(c.wsi);
}

void StreamServer::send_text(int client, std::string text) {
    auto it = clients_.find(client);
    if (it != clients_.end()) enqueue(it->second, text.data(), text.size(), false, false);
}

void StreamServer::broadcast_frame(const std::vector<std::uint8_t>& frame, bool key) {
    for (auto& [id, c] : clients_) queue_frame(c, frame, key);
}

bool StreamServer::send_frame(int client, const std::vector<std::uint8_t>& frame, bool key) {
    auto it = clients_.find(client);
    return it != clients_.end() && queue_frame(it->second, frame, key);
}

bool StreamServer::queue_frame(Client& c, const std::vector<std::uint8_t>& frame, bool key) {
    if (c.close_code) return false;
    std::size_t queued = 0;
    for (const Outgoing& o : c.queue) queued += o.frame;
    if (queued >= static_cast<std::size_t>(options_.max_queued_frames)) {
        // It stopped reading: drop what it has not taken, resync on a key frame.
        std::deque<Outgoing> kept;
        for (Outgoing& o : c.queue)
            if (!o.frame) kept.push_back(std::move(o));
        frames_dropped_ += queued;
        c.queue = std::move(kept);
        c.needs_key = true;
    }
    if (c.needs_key && !key) return false;
    c.needs_key = false;
    enqueue(c, frame.data(), frame.size(), true, true);
    return true;
}

bool StreamServer::client_needs_key(int client) const {
    auto it = clients_.find(client);
    return it != clients_.end() && it->second.needs_key && !it->second.close_code;
}

StreamServer::ClientTraffic StreamServer::traffic(int client) const {
    auto it = clients_.find(client);
    return it == clients_.end() ? ClientTraffic{} : it->second.traffic;
}

void StreamServer::resync_all() {
    for (auto& [id, c] : clients_) c.needs_key = true;
}

bool StreamServer::any_client_needs_key() const {
    for (const auto& [id, c] : clients_)
        if (c.needs_key && !c.close_code) return true;
    return false;
}

void StreamServer::close_client(int client, int code, std::string reason) {
    auto it = clients_.find(client);
    if (it == clients_.end() || it->second.close_code) return;
    // One line per misbehaving client (a shutdown's 1001 is not news).
    if (code != LWS_CLOSE_STATUS_GOINGAWAY && code != LWS_CLOSE_STATUS_NORMAL)
        log_warn("client ", client, " (", it->second.peer, "): closing with ", code, " (", reason, ")");
    it->second.close_code = code;
    it->second.close_reason = std::move(reason);
    lws_callback_on_writable(it->second.wsi);
}

void StreamServer::shutdown(int timeout_ms) {
    shutting_down_ = true;   // a handshake that completes meanwhile gets 1001 at once
    for (auto& [id, c] : clients_) close_client(id, LWS_CLOSE_STATUS_GOINGAWAY, "server shutting down");
    for (int waited = 0; !clients_.empty() && waited < timeout_ms; waited += 10) service(10);
}

int StreamServer::write_next(Client& c) {
    // As many queued messages as the socket takes now: the owner services the
    // network only between frames, so one message per callback would let a
    // slow frame rate starve a client of its replies (and of its close frame).
    for (int written_now = 0; !c.queue.empty(); ++written_now) {
        if (written_now > 0 && lws_send_pipe_choked(c.wsi)) break;
        Outgoing& o = c.queue.front();
        const std::size_t size = o.bytes.size() - LWS_PRE;
        const int written = lws_write(c.wsi, o.bytes.data() + LWS_PRE, size, o.binary ? LWS_WRITE_BINARY : LWS_WRITE_TEXT);
        if (written < static_cast<int>(size)) return -1;
        bytes_sent_ += size;
        frames_sent_ += o.frame;
        c.traffic.bytes_sent += size;
        c.traffic.frames_sent += o.frame;
        c.queue.pop_front();
    }
    if (c.close_code && c.queue.empty() && !lws_send_pipe_choked(c.wsi)) {
        lws_close_reason(c.wsi, static_cast<lws_close_status>(c.close_code),
                         reinterpret_cast<unsigned char*>(c.close_reason.data()), c.close_reason.size());
        return -1;
    }
    if (!c.queue.empty() || c.close_code) lws_callback_on_writable(c.wsi);
    return 0;
}

int StreamServer::on_ws_event(lws* wsi, int reason, void* user, void* in, std::size_t len) {
    auto* session = static_cast<SessionData*>(user);
    switch (reason) {
        case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION:
            // Before the upgrade: a page from a foreign origin gets 403.
            if (origin_allowed(wsi)) return 0;
            ++refused_handshakes_;
            lws_return_http_status(wsi, HTTP_STATUS_FORBIDDEN, "origin not allowed");
            return 1;
        case LWS_CALLBACK_ESTABLISHED: {
            char peer[64] = {};
            lws_get_peer_simple(wsi, peer, sizeof(peer));
            if (shutting_down_) {
                const char why[] = "server shutting down";
                lws_close_reason(wsi, LWS_CLOSE_STATUS_GOINGAWAY, (unsigned char*)why, sizeof(why) - 1);
                session->client = 0;
                return -1;
            }
            if (static_cast<int>(clients_.size()) >= options_.max_clients) {
                log_warn("refusing a WebSocket client from ", peer, ": ", clients_.size(), " clients already (close 1013)");
                ++refused_handshakes_;
                const char why[] = "too many clients";
                lws_close_reason(wsi, static_cast<lws_close_status>(1013), (unsigned char*)why, sizeof(why) - 1);
                session->client = 0;
                return -1;
            }
            const int id = next_id_++;
            session->client = id;
            Client& c = clients_[id];
            c.wsi = wsi;
            c.id = id;
            c.peer = peer;
            if (hooks_.on_open) {
                const std::string hello = hooks_.on_open(id);
                enqueue(c, hello.data(), hello.size(), false, false);
            }
            if (hooks_.on_ready) hooks_.on_ready(id);
            return 0;
        }
        case LWS_CALLBACK_RECEIVE: {
            auto it = clients_.find(session->client);
            if (it == clients_.end()) return -1;
            Client& c = it->second;
            if (c.close_code) return 0;
            if (lws_is_first_fragment(wsi)) {
                c.rx.clear();
                c.rx_binary = lws_frame_is_binary(wsi);
            }
            if (c.rx.size() + len > options_.max_message_bytes) {
                c.rx.clear();
                close_client(c.id, LWS_CLOSE_STATUS_MESSAGE_TOO_LARGE, "message too large");
                return 0;
            }
            c.rx.append(static_cast<const char*>(in), len);
            if (lws_is_final_fragment(wsi) && !lws_remaining_packet_payload(wsi)) {
                const std::string message = std::move(c.rx);
                c.rx.clear();
                if (c.rx_binary) {
                    if (hooks_.on_binary) hooks_.on_binary(c.id, message);
                } else if (hooks_.on_text) {
                    hooks_.on_text(c.id, message);
                }
            }
            return 0;
        }
        case LWS_CALLBACK_SERVER_WRITEABLE: {
            auto it = clients_.find(session->client);
            if (it == clients_.end()) return -1;
            return write_next(it->second);
        }
        case LWS_CALLBACK_CLOSED: {
            auto it = clients_.find(session->client);
            if (it != clients_.end()) {
                const int id = it->first;
                clients_.erase(it);
                if (hooks_.on_close) hooks_.on_close(id);
            }
            return 0;
        }
        default:
            return 0;
    }
}

bool StreamServer::origin_allowed(lws* wsi) const {
    if (options_.allowed_origins.empty()) return true;
    char origin[256] = {}, host[256] = {}, peer[64] = {};
    const bool has_origin = lws_hdr_copy(wsi, origin, sizeof(origin), WSI_TOKEN_ORIGIN) > 0;
    if (has_origin) {
        if (std::find(options_.allowed_origins.begin(), options_.allowed_origins.end(), origin) !=
            options_.allowed_origins.end())
            return true;
        // The server's own page: the origin's host[:port] is the Host header.
        const std::string_view o = origin;
        const auto scheme_end = o.find("://");
        if (lws_hdr_copy(wsi, host, sizeof(host), WSI_TOKEN_HOST) > 0 && scheme_end != std::string_view::npos &&
            o.substr(scheme_end + 3) == host)
            return true;
    }
    lws_get_peer_simple(wsi, peer, sizeof(peer));
    log_warn("refusing a WebSocket handshake from ", peer, ": origin ", has_origin ? origin : "(none)",
             " is not allowed (--allow-origin)");
    return false;
}

std::string StreamServer::cors_origin(lws* wsi) const {
    // A page of another origin (a three.js app on its own server) fetches the
    // scene and the shared GLSL from here. Only origins named with
    // --allow-origin may read them: without it, any web page the user visits
    // could read a local server's /status, /metrics and scene.
    char origin[256] = {};
    if (options_.allowed_origins.empty() || lws_hdr_copy(wsi, origin, sizeof(origin), WSI_TOKEN_ORIGIN) <= 0) return {};
    if (std::find(options_.allowed_origins.begin(), options_.allowed_origins.end(), origin) == options_.allowed_origins.end())
        return {};
    return origin;
}

int StreamServer::on_http_event(lws* wsi, int reason, void* user, void* in, std::size_t) {
    auto* session = static_cast<SessionData*>(user);
    if (reason == LWS_CALLBACK_ADD_HEADERS) {   // files from the mounts
        auto* args = static_cast<lws_process_html_args*>(in);
        auto** p = reinterpret_cast<unsigned char**>(&args->p);
        unsigned char* end = reinterpret_cast<unsigned char*>(args->p) + args->max_len;
        // Vary on every file: a cache must not hand one origin's answer to another.
        if (!options_.allowed_origins.empty() &&
            lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("vary:"),
                                        reinterpret_cast<const unsigned char*>("Origin"), 6, p, end))
            return 1;
        const std::string origin = cors_origin(wsi);
        if (!origin.empty() &&
            lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("access-control-allow-origin:"),
                                        reinterpret_cast<const unsigned char*>(origin.data()), int(origin.size()), p, end))
            return 1;
        return 0;
    }
    if (reason == LWS_CALLBACK_HTTP) {
        // Requests no file mount answered land here: the endpoints, or a 404.
        // lws's file mounts already refuse paths that climb out of their folder.
        (void)in;
        char uri[256] = {};
        if (lws_hdr_copy(wsi, uri, sizeof(uri), WSI_TOKEN_GET_URI) < 0) uri[0] = 0;
        int status = HTTP_STATUS_OK;
        const char* type = "application/json";
        std::string body;
        if (std::strcmp(uri, "/status") == 0) {
            body = hooks_.status_json ? hooks_.status_json() : "{}";
        } else if (std::strcmp(uri, "/metrics") == 0) {
            body = hooks_.metrics_text ? hooks_.metrics_text() : "";
            type = PrometheusText::kContentType;
        } else if (std::strcmp(uri, "/healthz") == 0) {
            const std::string problem = hooks_.health ? hooks_.health() : "";
            status = problem.empty() ? HTTP_STATUS_OK : HTTP_STATUS_SERVICE_UNAVAILABLE;
            body = problem.empty() ? "ok\n" : problem + "\n";
            type = "text/plain; charset=utf-8";
        } else {
            if (lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, nullptr)) return 1;
            return lws_http_transaction_completed(wsi) ? 1 : 0;
        }
        session->status_pending = true;
        unsigned char buffer[LWS_PRE + 1024];
        unsigned char *p = buffer + LWS_PRE, *end = buffer + sizeof(buffer);
        const std::string origin = cors_origin(wsi);
        if (lws_add_http_common_headers(wsi, static_cast<unsigned>(status), type, body.size(), &p, end) ||
            lws_add_http_header_by_token(wsi, WSI_TOKEN_HTTP_CACHE_CONTROL,
                                         reinterpret_cast<const unsigned char*>("no-store"), 8, &p, end) ||
            (!origin.empty() &&
             lws_add_http_header_by_name(wsi, reinterpret_cast<const unsigned char*>("access-control-allow-origin:"),
                                         reinterpret_cast<const unsigned char*>(origin.data()), int(origin.size()), &p,
                                         end)) ||
            lws_finalize_write_http_header(wsi, buffer + LWS_PRE, &p, end))
            return 1;
        std::vector<unsigned char> out(LWS_PRE + body.size());
        std::memcpy(out.data() + LWS_PRE, body.data(), body.size());
        if (lws_write(wsi, out.data() + LWS_PRE, body.size(), LWS_WRITE_HTTP_FINAL) < static_cast<int>(body.size()))
            return 1;
        if (lws_http_transaction_completed(wsi)) return 1;
        return 0;
    }
    return 0;
}

}  // namespace lc
