// The render server: one GI state for the scene, driven by the cameras and
// light edits of every connected client, streamed as H.264 lightmap frames
// (streaming/). Single-threaded: step() services the network and, when a
// frame is due, runs the update scheduler and encodes what changed.
//
// Diffuse light (RGB) is shared: marking is the union over every client's
// current and predicted views. The specular part (A) depends on the eye, so
// each client has its own A texture and its own encoder: the stream a client
// receives was computed for its own view (per_client_specular; off, one stream
// is broadcast with A for the newest camera). With directional specular
// (bake.specular = Directional) nothing depends on the eye: one stream for
// every client (layout directional_l1), marking the union of their views, and
// a frame where only cameras moved computes only newly visible stale texels.
// While a light change settles (its fill and fed-back bounces), clients get
// the texels in view as they are computed and the rest once, settled
// (hold_out_of_view, gi/streamed_lightmap.h).
//
// The studio runs the same loop in process with listen = false (no network)
// or true (--serve), feeding its own view through set_local_camera().
#pragma once

#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "gi/dead_reckoning.h"
#include "gi/lightmap_baker.h"
#include "gi/lightmap_refiner.h"
#include "gi/streamed_lightmap.h"
#include "gi/update_scheduler.h"
#include "streaming/gpu_frame_packer.h"
#include "streaming/lightmap_codec.h"
#include "streaming/prometheus_text.h"
#include "streaming/protocol.h"
#include "streaming/rate_limiter.h"
#include "streaming/stream_server.h"

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

namespace lc {

struct RenderServerOptions {
    StreamServerOptions network;
    bool listen = true;             // false: no network at all (the studio without --serve)
    BakeOptions bake;
    int fill_rows_per_frame = 64;
    double fps = 30.0;              // server frame rate: scheduler steps per second
    CodecOptions codec;
    ToneCurve curve;
    bool fit_curve = true;          // fit `curve` to the first lightmap (fit_tone_curve)
    bool per_client_specular = true;   // each client's stream has A for its own view (View specular only)
    // While a light change settles, send texels no camera sees once, when it
    // is done, instead of once per bounce (gi/streamed_lightmap.h).
    bool hold_out_of_view = true;
    // With the hold: texels in view follow only the light change's own frame
    // (its first bounce) and camera moves; the fed-back bounces reach them in
    // the settled frame, once, instead of row by row as each bounce's fill
    // sweeps the lightmap. No effect without the hold.
    bool hold_bounces = true;
    std::string token;              // light edits need it; empty: edits refused
    int max_errors = 10;            // bad messages tolerated per client before a 1008 close
    // Per client: messages of any kind, and light edits, per second (bursts of
    // one second's worth); over it a message is dropped with `rate_limited`,
    // which counts as a bad message. 0: no limit.
    double max_message_rate = 200.0;
    double max_edit_rate = 10.0;
    double stats_interval_s = 1.0;  // how often each client gets a `stats` message
    // How often the served scene files and the source scene file are checked
    // (a vanished served file is written again; a changed source is logged).
    double file_check_interval_s = 2.0;
    int max_encoder_failures = 3;   // shared stream: failed encodes in a row before the server gives up
    // Progressive refinement (gi/lightmap_refiner.h): each frame spends at
    // most refine_ms, and only what the frame period leaves, on GPU path
    // tracing; clients get the blend of cone-traced and path-traced light.
    bool refine = false;
    double refine_ms = 20.0;
    RefineOptions refine_options;
    float refine_change_codes = 0.5f;   // a refined texel is re-sent when a channel moves by this many 8-bit codes
};

// The server cannot go on (its GPU context was lost, its encoder keeps
// failing): every client was closed with 1011; restart it.
class ServerFault : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class RenderServer {
public:
    // `scene` must be atlased; it is written as glTF to network.scene_root
    // (when listening). Needs a current GL context; bakes the first lightmap.
    RenderServer(const Scene& scene, RenderServerOptions options);
    ~RenderServer();

    int port() const { return net_ ? net_->port() : 0; }
    // Services the network for up to `timeout_ms`, then runs a frame if one is due.
    void step(int timeout_ms = 5);
    // Runs a frame now (tests, benchmarks, the studio's own loop).
    void frame();
    // Services the network only (benchmarks that run frames themselves).
    void service(int timeout_ms) { if (net_) net_->service(timeout_ms); }
    void shutdown() { if (net_) net_->shutdown(); }
    // Closes every client with `code` (e.g. 1011 before exiting on a fault).
    void close_all(int code, const std::string& reason);

    // A viewer in this process (the studio): it marks like a client, and the
    // shared lightmap's A (lightmap()) follows it.
    void set_local_camera(const CameraPose& pose);
    // Light edits from this process; clients get the new `lights` list.
    const std::vector<Light>& lights() const { return current_lights_; }
    void set_lights(std::vector<Light> lights);

    std::size_t clients() const { return net_ ? net_->client_count() : 0; }
    std::uint64_t frames_encoded() const { return frames_encoded_; }
    std::uint64_t frames_computed() const { return frames_computed_; }
    std::uint64_t bytes_sent() const { return net_ ? net_->bytes_sent() : 0; }
    double bitrate_kbps() const;    // average over the server's lifetime
    const FrameStats& last_frame() const { return last_; }
    std::string status_json() const;
    std::string metrics_text() const;   // GET /metrics: Prometheus text (docs/deploy.md)
    nlohmann::json refine_status() const;   // the /status "refine" object
    FloatImage lightmap() const { return baker_->read_texture(published_lightmap()); }   // the shared lightmap
    // Directional specular's gradient texture (what the stream's lower half carries); empty in View mode.
    FloatImage direction() const { return directional() ? baker_->read_texture(published_direction()) : FloatImage{}; }
    bool directional() const { return options_.bake.specular == SpecularMode::Directional; }
    FrameLayout frame_layout() const { return directional() ? FrameLayout::DirectionalL1 : FrameLayout::RgbLeftAlphaRight; }
    // What clients get: the refiner's output with refinement on, else the cone tracer's lightmap.
    GLuint published_lightmap() const { return refiner_ ? refiner_->output() : baker_->lightmap(); }
    // Directional mode's gradient texture as streamed: the refined one with refinement on.
    GLuint published_direction() const {
        return refiner_ && refiner_->direction_output() ? refiner_->direction_output() : baker_->direction();
    }
    // What the encoders take: the published textures, or while a light change
    // settles, the texels in view of them and what clients had elsewhere.
    GLuint streamed_lightmap() const { return holding_out_of_view() ? streamed_->lightmap() : published_lightmap(); }
    GLuint streamed_direction() const { return holding_out_of_view() ? streamed_->direction() : published_direction(); }
    // Whether a light change is still settling (its fill and fed-back bounces).
    bool light_settling() const { return scheduler_.filling(); }
    // Whether the stream holds out-of-view texels back now (a light change is settling).
    bool holding_out_of_view() const { return streamed_ && streamed_->holding(); }
    const LightmapRefiner* refiner() const { return refiner_.get(); }
    LightmapRefiner* refiner() { return refiner_.get(); }
    const RefineStats& last_refine() const { return last_refine_; }
    std::size_t last_resolved() const { return last_resolved_; }   // texels the last frame re-published
    // Whether the last frame changed what clients get (a frame would be sent).
    bool last_frame_changed() const { return last_.marked > 0 || last_resolved_ > 0; }
    // What the last frame sent to `client` encoded (shared RGB, the client's A).
    FloatImage client_lightmap(int client) const;
    std::vector<int> client_ids() const;
    const LightmapBaker& baker() const { return *baker_; }
    const GpuScene& gpu_scene() const { return gpu_; }
    const LightSet& light_set() const { return lights_; }
    const RenderServerOptions& options() const { return options_; }
    const std::string& codec_string() const { return codec_string_; }

private:
    struct ClientState {
        DeadReckoning reckoning;  // empty until its first camera; latest().time is the pose its A follows
        double traced_pose_time = -1.0;   // the pose its A was last traced for
        double last_frame_time = 0.0;   // server time its last frame was computed
        int errors = 0;
        RateLimiter messages, edits;
        Texture specular;         // RGBA16F; A = the specular part for its view
        std::unique_ptr<LightmapEncoder> encoder;
        std::uint32_t frame_number = 0;
        double stats_time = 0.0;
        std::uint64_t stats_bytes = 0, stats_frames = 0;
    };
    std::string on_open(int client);
    void on_ready(int client);
    void on_text(int client, std::string_view text);
    void handle(int client, const proto::LightEdit& edit);
    void reply_error(int client, const std::string& code, const std::string& message);
    std::vector<CameraPose> marking_cameras() const;
    std::string lights_text() const;   // the `lights` message for the current list
    void lights_edited();
    void send_per_client_frames(bool changed);
    void send_shared_frame(bool changed);
    void send_stats();
    void check_files();
    void check_gpu();
    // The CPU engine's: > 0 when this frame publishes its sums.
    double background_publish_budget(double spare_ms, bool viewer_moved);
    [[noreturn]] void fail(const std::string& why);
    double now() const;

    const Scene& scene_;
    RenderServerOptions options_;
    GpuScene gpu_;
    LightSet lights_;
    std::vector<Light> current_lights_;
    float scene_radius_ = 1.0f;   // what "the same view" is measured against
    std::unique_ptr<LightmapBaker> baker_;
    std::unique_ptr<LightmapRefiner> refiner_;
    RefineStats last_refine_;
    std::size_t last_resolved_ = 0;    // texels the last frame's resolve re-published
    double publish_ms_ = 0.0;          // resolve + encode of a refined frame, measured (the budget leaves room for it)
    std::chrono::steady_clock::time_point last_background_publish_{};
    static constexpr double kPublishPause = 9.0;
    UpdateScheduler scheduler_;
    std::unique_ptr<LightmapEncoder> shared_encoder_;   // broadcast mode only
    std::unique_ptr<GpuFramePacker> packer_;            // every encoder's frames
    std::unique_ptr<StreamedLightmap> streamed_;        // hold_out_of_view
    std::string codec_string_;
    std::unique_ptr<StreamServer> net_;
    std::map<int, ClientState> clients_;
    DeadReckoning local_;
    bool camera_moved_ = false, lights_changed_ = false;
    std::vector<CameraPose> last_marked_cameras_;   // what the last marking with cameras used
    int newest_client_ = 0;            // whose view the shared A follows (the latest camera)
    std::uint32_t frame_number_ = 0;
    std::uint64_t frames_encoded_ = 0, frames_computed_ = 0;
    FrameStats last_;
    std::deque<double> recent_frame_ms_;   // wall time of the last frames, for /status
    Histogram frame_ms_histogram_{{1, 2, 5, 10, 20, 33, 50, 100, 200, 500, 1000, 2000, 5000}};
    std::uint64_t marked_texels_total_ = 0, light_edits_ = 0;
    int encoder_failures_ = 0;             // shared encoder, in a row
    std::set<GLenum> reported_gl_errors_;
    struct WatchedFile {
        std::filesystem::path path;
        std::uintmax_t size = 0;
        std::filesystem::file_time_type mtime{};
        bool reported = false;
    };
    std::vector<WatchedFile> served_files_;   // what the page loads from /scene/
    std::optional<WatchedFile> source_file_;  // the glTF the scene was loaded from
    double next_file_check_ = 0.0;
    double next_stats_ = 0.0;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), next_frame_;
};

}  // namespace lc
