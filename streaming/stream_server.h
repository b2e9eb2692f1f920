// One port for everything: HTTP serves the web page, the atlased scene and
// the /status, /metrics and /healthz endpoints; a WebSocket (subprotocol lightcast.v1) carries JSON control
// messages and binary lightmap frames. Single-threaded: the owner calls
// service() between frames. No GL and no GI here: the owner decides what to
// send (streaming never includes GL headers).
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

struct lws;
struct lws_context;

namespace lc {

struct StreamServerOptions {
    std::string bind = "127.0.0.1";
    int port = 8080;                      // 0: any free port (see StreamServer::port())
    std::filesystem::path web_root;       // served at /
    std::filesystem::path scene_root;     // served at /scene/
    std::filesystem::path shader_root;    // served at /shaders/ (empty: not served)
    std::size_t max_message_bytes = 64 * 1024;   // larger client messages close the socket (1009)
    int max_clients = 64;                 // more are refused (close 1013, try again later)
    int max_queued_frames = 3;            // a client further behind drops them and resyncs on a key frame
    // Browser origins ("https://app.example.com") whose pages may open the
    // WebSocket, besides the server's own (same host and port); empty: any.
    // Handshakes from other origins, or without one, get 403.
    std::vector<std::string> allowed_origins;
    // PEM files: serve https and wss (TLS only) on the port; empty: plain.
    std::filesystem::path tls_cert, tls_key;
};

struct StreamServerHooks {
    std::function<std::string(int client)> on_open;                 // returns the hello text
    std::function<void(int client)> on_ready;                       // after the hello is queued
    std::function<void(int client, std::string_view text)> on_text; // a complete client text message
    std::function<void(int client, std::string_view bytes)> on_binary;  // clients send none in v1
    std::function<void(int client)> on_close;
    std::function<std::string()> status_json;                       // GET /status
    std::function<std::string()> metrics_text;                      // GET /metrics (Prometheus text)
    // GET /healthz: empty when healthy (200 "ok"), else the reason (503).
    // Answered by the service loop itself, so a hung loop answers nothing.
    std::function<std::string()> health;
};

class StreamServer {
public:
    StreamServer(StreamServerOptions options, StreamServerHooks hooks);
    ~StreamServer();
    StreamServer(const StreamServer&) = delete;
    StreamServer& operator=(const StreamServer&) = delete;

    int port() const { return port_; }
    // Runs the network: handles what is ready, sleeping at most `timeout_ms`
    // (at least 1 ms).
    void service(int timeout_ms);

    void send_text(int client, std::string text);
    // Queues a lightmap frame for every client. A client waiting for a key frame
    // (new, or resyncing) only receives key frames.
    void broadcast_frame(const std::vector<std::uint8_t>& frame, bool key);
    bool any_client_needs_key() const;
    // Every client waits for a key frame again (a new encoder's stream).
    void resync_all();
    // Queues a frame for one client (its own stream); false when it was not
    // queued (unknown or closing client, or a delta frame while it needs a key).
    bool send_frame(int client, const std::vector<std::uint8_t>& frame, bool key);
    bool client_needs_key(int client) const;
    struct ClientTraffic {
        std::uint64_t bytes_sent = 0, frames_sent = 0;   // written to the socket
    };
    ClientTraffic traffic(int client) const;
    void close_client(int client, int code, std::string reason);
    // Sends a close frame (1001 going away) to every client and services the
    // network until they are gone or `timeout_ms` passed.
    void shutdown(int timeout_ms = 1000);

    std::size_t client_count() const { return clients_.size(); }
    std::uint64_t frames_sent() const { return frames_sent_; }
    std::uint64_t bytes_sent() const { return bytes_sent_; }
    std::uint64_t frames_dropped() const { return frames_dropped_; }
    std::uint64_t refused_handshakes() const { return refused_handshakes_; }
    bool tls() const { return !options_.tls_cert.empty(); }

    // lws glue (public for the C callbacks).
    int on_ws_event(lws* wsi, int reason, void* user, void* in, std::size_t len);
    int on_http_event(lws* wsi, int reason, void* user, void* in, std::size_t len);

private:
    struct Outgoing {
        std::vector<unsigned char> bytes;   // LWS_PRE headroom, then the message
        bool binary = false;
        bool frame = false;
    };
    struct Client {
        lws* wsi = nullptr;
        int id = 0;
        std::deque<Outgoing> queue;
        std::string rx;
        bool rx_binary = false;
        bool needs_key = true;
        ClientTraffic traffic;
        int close_code = 0;
        std::string close_reason;
        std::string peer;                 // address, for log lines
    };
    bool origin_allowed(lws* wsi) const;
    std::string cors_origin(lws* wsi) const;   // the Origin to allow in CORS headers, or empty
    void enqueue(Client& c, const void* data, std::size_t size, bool binary, bool frame);
    int write_next(Client& c);
    bool queue_frame(Client& c, const std::vector<std::uint8_t>& frame, bool key);

    StreamServerOptions options_;
    StreamServerHooks hooks_;
    lws_context* context_ = nullptr;
    int port_ = 0;
    int next_id_ = 1;
    std::map<int, Client> clients_;
    std::string web_root_, scene_root_, shader_root_;
    std::uint64_t frames_sent_ = 0, bytes_sent_ = 0, frames_dropped_ = 0, refused_handshakes_ = 0;
    bool shutting_down_ = false;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lc
