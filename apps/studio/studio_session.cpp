#include "apps/studio/studio_session.h"

#include "apps/common/gi_setup.h"
#include "engine/log.h"

namespace lc {

Scene atlas_for_studio(const Scene& source, int lightmap, AtlasStats* stats) {
    Scene scene = source;
    const AtlasStats s = atlas_for_lightmap(scene, lightmap);
    if (stats) *stats = s;
    return scene;
}

StudioSession::StudioSession(Scene scene, const AtlasStats& atlas, const SessionSettings& settings)
    : scene_(std::move(scene)), atlas_(atlas), settings_(settings) {
    RenderServerOptions o;
    o.listen = settings.listen;
    o.network = settings.network;
    o.bake = settings.bake;
    o.token = settings.token;
    o.refine = settings.refine;
    o.refine_ms = settings.refine_ms;
    o.refine_options = settings.refine_options;
    log_info("computing the lightmap (", o.bake.lightmap, "x", o.bake.lightmap, ", ", o.bake.voxels,
             "^3 voxels)...");
    server_ = std::make_unique<RenderServer>(scene_, o);
    renderer_ = std::make_unique<DirectRenderer>(server_->gpu_scene());
    renderer_->set_lights(server_->lights());
    // Directional specular: the view evaluates it for the studio's own eye.
    gi_ = std::make_unique<LightmapGi>(server_->published_lightmap(),
                                       server_->directional() ? server_->published_direction() : 0);
    renderer_->set_gi(gi_.get());
    valid_texels_ = server_->baker().tsg().count_valid();
}

StudioSession::~StudioSession() {
    // The renderer and the GI source refer to the server's GL objects.
    renderer_.reset();
    gi_.reset();
    server_.reset();
}

void StudioSession::set_lights(std::vector<Light> lights) {
    server_->set_lights(std::move(lights));
    renderer_->set_lights(server_->lights());
}

}  // namespace lc
