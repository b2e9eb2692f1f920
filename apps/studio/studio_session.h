// One loaded scene in the studio: the atlased scene, the render server that
// owns its GI state (in process; listening when --serve), and the native
// reference client that draws it with the shared lightmap as GI. Rebuilt as a
// whole when another scene is opened or the GI settings change.
#pragma once

#include "apps/common/render_server.h"
#include "engine/atlas.h"
#include "engine/direct_renderer.h"
#include "gi/gi_sources.h"

#include <memory>

namespace lc {

struct SessionSettings {
    BakeOptions bake;
    bool listen = false;            // --serve: HTTP + WebSocket
    StreamServerOptions network;    // port, bind, web_root, scene_root
    std::string token;
    bool refine = false;            // progressive path-traced refinement (gi/lightmap_refiner.h)
    double refine_ms = 20.0;
    RefineOptions refine_options;
};

class StudioSession {
public:
    // `scene` must already be atlased at settings.bake.lightmap (see atlas_for_studio).
    // Needs a current GL context; computes the first lightmap.
    StudioSession(Scene scene, const AtlasStats& atlas, const SessionSettings& settings);
    ~StudioSession();
    StudioSession(const StudioSession&) = delete;
    StudioSession& operator=(const StudioSession&) = delete;

    const Scene& scene() const { return scene_; }
    const AtlasStats& atlas() const { return atlas_; }
    const SessionSettings& settings() const { return settings_; }
    RenderServer& server() { return *server_; }
    const RenderServer& server() const { return *server_; }
    DirectRenderer& renderer() { return *renderer_; }

    // The lights as edited in the studio: to the server (re-injection, clients
    // get the list) and to the native view's shadow maps.
    const std::vector<Light>& lights() const { return server_->lights(); }
    void set_lights(std::vector<Light> lights);

    // Valid TSG texels (read back once).
    std::size_t valid_texels() const { return valid_texels_; }

private:
    Scene scene_;   // the server and the renderer refer to it: declared first, destroyed last
    AtlasStats atlas_;
    SessionSettings settings_;
    std::unique_ptr<RenderServer> server_;
    std::unique_ptr<DirectRenderer> renderer_;
    std::unique_ptr<LightmapGi> gi_;
    std::size_t valid_texels_ = 0;
};

// Copies `source` and atlases the copy at `lightmap` texels (throws on failure,
// so the caller can keep its current session).
Scene atlas_for_studio(const Scene& source, int lightmap, AtlasStats* stats);

}  // namespace lc
