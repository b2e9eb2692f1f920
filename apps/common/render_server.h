// The render server: one GI state for the scene, driven by the cameras and
// light edits of every connected client, streamed as H.264 lightmap frames
// (streaming/). Single-threaded: step() services the network and, when a
// frame is due, runs the update scheduler and encodes what changed.
#pragma once

#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "gi/dead_reckoning.h"
#include "gi/lightmap_baker.h"
#include "gi/update_scheduler.h"
#include "streaming/lightmap_codec.h"
#include "streaming/protocol.h"
#include "streaming/stream_server.h"

#include <chrono>
#include <map>
#include <memory>

namespace lc {

struct RenderServerOptions {
    StreamServerOptions network;
    BakeOptions bake;
    int fill_rows_per_frame = 64;
    double fps = 30.0;              // server frame rate: scheduler steps per second
    CodecOptions codec;
    ToneCurve curve;
    std::string token;              // light edits need it; empty: edits refused
    int max_errors = 10;            // bad messages tolerated per client before a 1008 close
};

class RenderServer {
public:
    // `scene` must be atlased; it is written as glTF to network.scene_root.
    // Needs a current GL context; bakes the first lightmap.
    RenderServer(const Scene& scene, RenderServerOptions options);
    ~RenderServer();

    int port() const { return net_->port(); }
    // Services the network for up to `timeout_ms`, then runs a frame if one is due.
    void step(int timeout_ms = 5);
    // Runs a frame now (tests and benchmarks).
    void frame();
    // Services the network only (benchmarks that run frames themselves).
    void service(int timeout_ms) { net_->service(timeout_ms); }
    void shutdown() { net_->shutdown(); }

    std::size_t clients() const { return net_->client_count(); }
    std::uint64_t frames_encoded() const { return frames_encoded_; }
    std::uint64_t bytes_sent() const { return net_->bytes_sent(); }
    const FrameStats& last_frame() const { return last_; }
    std::string status_json() const;
    FloatImage lightmap() const { return baker_->read_lightmap(); }   // what the last frame encoded
    const LightmapEncoder& encoder() const { return *encoder_; }

private:
    struct ClientState {
        DeadReckoning reckoning;
        bool has_pose = false;
        double last_seen = 0.0;   // server time of the last camera
        int errors = 0;
    };
    std::string on_open(int client);
    void on_text(int client, std::string_view text);
    void handle(int client, const proto::LightEdit& edit);
    void reply_error(int client, const std::string& code, const std::string& message);
    std::vector<CameraPose> marking_cameras() const;
    double now() const;

    const Scene& scene_;
    RenderServerOptions options_;
    GpuScene gpu_;
    LightSet lights_;
    std::vector<Light> current_lights_;
    std::unique_ptr<LightmapBaker> baker_;
    UpdateScheduler scheduler_;
    std::unique_ptr<LightmapEncoder> encoder_;
    std::unique_ptr<StreamServer> net_;
    std::map<int, ClientState> clients_;
    bool camera_moved_ = false, lights_changed_ = false;
    int specular_client_ = 0;          // whose view the specular part follows (the latest camera)
    double specular_pose_time_ = 0.0;
    std::uint32_t frame_number_ = 0;
    std::uint64_t frames_encoded_ = 0;
    FrameStats last_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), next_frame_;
};

}  // namespace lc
