// lightcast serve: the headless render server.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/render_server.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>

namespace lc {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

int run_serve(int argc, char** argv) {
    ArgParser args("lightcast serve [options]",
                   "Runs the headless render server: loads and atlases the scene, computes the first\n"
                   "lightmap, then serves until SIGINT/SIGTERM on one port: HTTP for the web page (web/),\n"
                   "the atlased scene (/scene/scene.gltf), /status (JSON), /metrics (Prometheus text) and\n"
                   "/healthz, the three.js example (/examples/three/), and the lightcast.v1 WebSocket (/ws)\n"
                   "with H.264 lightmap frames. Clients' cameras drive VRLM; light edits need --token. The\n"
                   "protocol is in docs/protocol.md, deployment behind nginx in docs/deploy.md. Exit status:\n"
                   "0 after SIGINT/SIGTERM (every client gets a 1001 close frame), 1 on a start-up error,\n"
                   "3 when serving cannot go on (a lost GPU context, a failing encoder: clients get 1011; restart it). Limits and faults:\n"
                   "docs/server.md, docs/reliability.md.");
    add_scene_options(args);
    add_gl_option(args);
    add_gi_options(args);
    add_server_refine_options(args);
    add_stream_options(args);
    args.option("--bind", "ADDR", "address to listen on", "127.0.0.1")
        .option("--port", "P", "port (0: any free port)", "8080")
        .option("--fps", "F", "server frames per second", "30")
        .option("--bitrate", "KBPS", "target bitrate in kbit/s (default: constant quality --crf)")
        .option("--crf", "Q", "x264 constant quality (lower is better)", "18")
        .flag("--shared-stream", "--specular view: one broadcast stream whose specular part follows the newest\n"
                "camera (default: each client gets its own stream with the specular part of its own view;\n"
                "--specular directional always has one stream for everyone)")
        .option("--tone", "EXPOSURE,WHITE", "fixed log1p tone curve (default: fitted to the first lightmap)")
        .option("--token", "T", "secret that light edits must carry (default: edits refused)")
        .option("--fill-rows", "N", "fill budget: lightmap rows swept for stale texels per frame", "64")
        .option("--max-clients", "N", "more WebSocket clients are refused (close 1013)", "64")
        .option("--max-message-bytes", "B", "larger client messages close the socket (1009)", "65536")
        .option("--max-message-rate", "N", "per client: messages per second (more are dropped with rate_limited;\n"
                "the 11th bad message closes with 1008); 0: no limit", "200")
        .option("--max-edit-rate", "N", "per client: light edits per second (likewise); 0: no limit", "10")
        .option("--allow-origin", "LIST", "comma-separated origins (https://app.example.com) whose pages may open\n"
                "the WebSocket besides the server's own; others get 403 (default: any origin)")
        .option("--tls-cert", "PEM", "certificate (chain) file: serve https and wss on the port (needs --tls-key)")
        .option("--tls-key", "PEM", "the certificate's private key file")
        .option("--web-root", "DIR", "folder served at /", LIGHTCAST_WEB_DIR)
        .option("--scene-dir", "DIR", "where the atlased scene is written and served from /scene/",
                "(a fresh temporary folder)");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    RenderServerOptions o;
    o.bake = bake_options_from_args(args);
    if (o.bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    o.fps = parse_float("--fps", args.require("--fps"));
    if (!(o.fps > 0.0 && o.fps <= 240.0)) throw UsageError("--fps must be in (0, 240]");
    o.codec.fps = static_cast<int>(std::lround(o.fps));
    if (auto b = args.get("--bitrate")) o.codec.bitrate_kbps = parse_int("--bitrate", *b, 10, 1000000);
    o.codec.crf = parse_float("--crf", args.require("--crf"));
    const StreamChoices stream = stream_choices_from_args(args);
    stream.apply_to(o);
    o.token = args.get_or("--token", "");
    o.per_client_specular = !args.has("--shared-stream");
    if (auto tone = args.get("--tone")) {
        const auto comma = tone->find(',');
        if (comma == std::string::npos) throw UsageError("--tone " + *tone + ": expected EXPOSURE,WHITE");
        o.curve.exposure = parse_float("--tone", tone->substr(0, comma));
        o.curve.white = parse_float("--tone", tone->substr(comma + 1));
        if (!(o.curve.exposure > 0.0f && o.curve.white > 0.0f)) throw UsageError("--tone: both numbers must be > 0");
        o.fit_curve = false;
    }
    const ServerRefine refine = server_refine_from_args(args);
    o.refine = refine.on;
    o.refine_ms = refine.budget_ms;
    o.refine_options = refine.options;
    o.fill_rows_per_frame = parse_int("--fill-rows", args.require("--fill-rows"), 1, 16384);
    o.network.bind = args.require("--bind");
    o.network.port = parse_int("--port", args.require("--port"), 0, 65535);
    o.network.max_clients = parse_int("--max-clients", args.require("--max-clients"), 1, 10000);
    o.network.max_message_bytes =
        static_cast<std::size_t>(parse_int("--max-message-bytes", args.require("--max-message-bytes"), 256, 1 << 26));
    o.max_message_rate = parse_float("--max-message-rate", args.require("--max-message-rate"));
    o.max_edit_rate = parse_float("--max-edit-rate", args.require("--max-edit-rate"));
    if (!(o.max_message_rate >= 0.0) || !(o.max_edit_rate >= 0.0))
        throw UsageError("--max-message-rate and --max-edit-rate must be >= 0");
    if (auto origins = args.get("--allow-origin")) {
        for (std::size_t start = 0; start <= origins->size();) {
            std::size_t end = origins->find(',', start);
            if (end == std::string::npos) end = origins->size();
            std::string origin = origins->substr(start, end - start);
            while (!origin.empty() && origin.back() == '/') origin.pop_back();   // "https://a.b/" is "https://a.b"
            if (origin.find("://") == std::string::npos)
                throw UsageError("--allow-origin " + origin + ": expected scheme://host[:port]");
            o.network.allowed_origins.push_back(origin);
            start = end + 1;
        }
    }
    if (args.has("--tls-cert") != args.has("--tls-key")) throw UsageError("--tls-cert and --tls-key go together");
    o.network.tls_cert = args.get_or("--tls-cert", "");
    o.network.tls_key = args.get_or("--tls-key", "");
    o.network.web_root = args.require("--web-root");
    std::string scene_dir = args.require("--scene-dir");
    std::optional<ScopedSceneDir> temporary_scene_dir;   // removed when serve returns (not after a crash)
    if (scene_dir == "(a fresh temporary folder)") scene_dir = temporary_scene_dir.emplace("serve").path.string();
    o.network.scene_root = scene_dir;

    Scene scene = load_scene_from_args(args);
    atlas_for_lightmap(scene, o.bake.lightmap);
    auto context = create_context_from_args(args);
    // From here a SIGTERM waits for the first lightmap, then exits 0.
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    log_info("computing the first lightmap (", o.bake.lightmap, "x", o.bake.lightmap, ", ", o.bake.voxels, "^3 voxels)...");
    RenderServer server(scene, o);
    log_info("the atlased scene is in ", scene_dir, temporary_scene_dir ? " (removed on exit)" : "");

    std::printf("lightcast serving %s on %s://%s:%d/ (WebSocket /ws, status /status, metrics /metrics); Ctrl-C stops\n",
                scene.source.c_str(), o.network.tls_cert.empty() ? "http" : "https", o.network.bind.c_str(),
                server.port());
    std::fflush(stdout);
    try {
        while (!g_stop) server.step(5);
    } catch (const ServerFault& e) {
        // The clients already got 1011; a supervisor should restart us.
        std::fprintf(stderr, "lightcast serve: %s\n", e.what());
        return 3;
    }
    log_info("shutting down: closing ", server.clients(), " client(s)");
    server.shutdown();
    return 0;
}

}  // namespace lc
