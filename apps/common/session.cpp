#include "apps/common/session.h"

#include "engine/direct_renderer.h"
#include "engine/gl_state.h"
#include "engine/light_set.h"
#include "engine/light_spec.h"
#include "engine/log.h"
#include "gi/gi_sources.h"
#include "gi/vrlm_marker.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <stdexcept>

namespace lc {
namespace {

glm::vec3 vec3_field(const nlohmann::json& j, const char* key, const std::string& where) {
    const auto& v = j.at(key);
    if (!v.is_array() || v.size() != 3) throw std::runtime_error(where + "." + key + " must be [x, y, z]");
    glm::vec3 out(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
    if (!std::isfinite(out.x + out.y + out.z)) throw std::runtime_error(where + "." + key + " is not finite");
    return out;
}

// A JSON number as an int, checked first: converting a double out of int's
// range is undefined behaviour (found by tests/fuzz/fuzz_session with
// "frames": 1e20).
int int_field(const nlohmann::json& j, const std::string& where) {
    if (!j.is_number()) throw std::runtime_error(where + " must be an integer");
    if (j.is_number_integer()) {
        const auto v = j.get<std::int64_t>();
        if (v < INT32_MIN || v > INT32_MAX) throw std::runtime_error(where + " is out of range");
        return static_cast<int>(v);
    }
    const double v = j.get<double>();
    if (!(v >= INT32_MIN && v <= INT32_MAX) || v != std::floor(v)) throw std::runtime_error(where + " must be an integer");
    return static_cast<int>(v);
}

bool same_pose(const CameraPose& a, const CameraPose& b) {
    return glm::length(a.position - b.position) < 1e-6f && std::abs(glm::dot(a.orientation, b.orientation)) > 1.0f - 1e-6f &&
           a.yfov == b.yfov && a.aspect == b.aspect;
}

void apply(const LightEvent& e, std::vector<Light>& lights) {
    if (e.kind == LightEvent::Kind::Add) {
        lights.push_back(e.added);
        return;
    }
    if (e.light < 0 || e.light >= static_cast<int>(lights.size()))
        throw std::runtime_error(cat("session: light event at t=", e.time, " names light ", e.light, " but there are ",
                                     lights.size()));
    if (e.kind == LightEvent::Kind::Remove) {
        lights.erase(lights.begin() + e.light);
        return;
    }
    Light& l = lights[e.light];
    if (e.position) l.position = *e.position;
    if (e.direction) l.direction = glm::normalize(*e.direction);
    if (e.color) l.color = *e.color;
    if (e.intensity) l.intensity = *e.intensity;
}

}  // namespace

CameraPose SessionScript::pose_at(double time) const {
    if (poses.empty()) throw std::logic_error("session: no camera poses");
    if (!interpolate || time <= poses.front().time) {
        const auto it = std::upper_bound(poses.begin(), poses.end(), time,
                                         [](double t, const CameraPose& p) { return t < p.time; });
        CameraPose p = it == poses.begin() ? poses.front() : *(it - 1);
        p.time = time;
        return p;
    }
    if (time >= poses.back().time) {
        CameraPose p = poses.back();
        p.time = time;
        return p;
    }
    const auto next = std::upper_bound(poses.begin(), poses.end(), time,
                                       [](double t, const CameraPose& p) { return t < p.time; });
    const CameraPose& a = *(next - 1);
    const CameraPose& b = *next;
    const float u = static_cast<float>((time - a.time) / (b.time - a.time));
    CameraPose p;
    p.time = time;
    p.position = glm::mix(a.position, b.position, u);
    p.orientation = glm::slerp(a.orientation, b.orientation, u);
    p.yfov = glm::mix(a.yfov, b.yfov, u);
    p.aspect = glm::mix(a.aspect, b.aspect, u);
    return p;
}

int SessionScript::frame_count() const {
    if (frames > 0) return frames;
    const double last = poses.empty() ? 0.0 : poses.back().time;
    return static_cast<int>(std::floor(last * fps)) + 1;
}

SessionScript parse_session_script(const nlohmann::json& doc) {
    SessionScript s;
    try {
        s.fps = doc.value("fps", 30.0);
        s.frames = doc.contains("frames") ? int_field(doc["frames"], "frames") : 0;
        s.aspect = doc.value("aspect", 16.0f / 9.0f);
        const float default_fov = doc.value("fov", 50.0f);
        if (!(s.fps > 0.0 && s.fps <= 1000.0)) throw std::runtime_error("fps must be in (0, 1000]");
        if (s.frames < 0 || s.frames > 1000000) throw std::runtime_error("frames must be in [0, 1000000]");
        if (!(s.aspect > 0.0f && s.aspect < 20.0f)) throw std::runtime_error("aspect must be in (0, 20)");
        if (doc.contains("camera")) {
            for (std::size_t i = 0; i < doc["camera"].size(); ++i) {
                const auto& k = doc["camera"][i];
                const std::string where = cat("camera[", i, "]");
                const float fov = k.value("fov", default_fov);
                if (!(fov > 0.0f && fov < 179.0f)) throw std::runtime_error(where + ".fov must be in (0, 179)");
                s.poses.push_back(pose_looking_at(k.at("t").get<double>(), vec3_field(k, "eye", where),
                                                  vec3_field(k, "target", where), glm::radians(fov), s.aspect));
            }
            s.interpolate = true;
        } else if (doc.contains("poses")) {
            for (std::size_t i = 0; i < doc["poses"].size(); ++i) {
                const auto& k = doc["poses"][i];
                const std::string where = cat("poses[", i, "]");
                CameraPose p;
                p.time = k.at("t").get<double>();
                p.position = vec3_field(k, "position", where);
                const auto& q = k.at("orientation");
                if (!q.is_array() || q.size() != 4) throw std::runtime_error(where + ".orientation must be [x, y, z, w]");
                p.orientation = glm::normalize(glm::quat(q[3].get<float>(), q[0].get<float>(), q[1].get<float>(), q[2].get<float>()));
                p.yfov = glm::radians(k.value("fov", default_fov));
                p.aspect = k.value("aspect", s.aspect);
                s.poses.push_back(p);
            }
            s.interpolate = false;
        } else {
            throw std::runtime_error("needs \"camera\" keyframes or \"poses\"");
        }
        if (s.poses.empty()) throw std::runtime_error("the camera path is empty");
        for (std::size_t i = 1; i < s.poses.size(); ++i)
            if (!(s.poses[i].time > s.poses[i - 1].time)) throw std::runtime_error(cat("camera times must increase (entry ", i, ")"));
        if (doc.contains("events"))
            for (std::size_t i = 0; i < doc["events"].size(); ++i) {
                const auto& e = doc["events"][i];
                const std::string where = cat("events[", i, "]");
                LightEvent ev;
                ev.time = e.at("t").get<double>();
                if (e.contains("add")) {
                    ev.kind = LightEvent::Kind::Add;
                    ev.added = parse_light_spec(e["add"].get<std::string>());
                } else if (e.contains("remove")) {
                    ev.kind = LightEvent::Kind::Remove;
                    ev.light = int_field(e["remove"], where + ".remove");
                } else {
                    ev.kind = LightEvent::Kind::Change;
                    ev.light = int_field(e.at("light"), where + ".light");
                    if (e.contains("position")) ev.position = vec3_field(e, "position", where);
                    if (e.contains("direction")) ev.direction = vec3_field(e, "direction", where);
                    if (e.contains("color")) ev.color = vec3_field(e, "color", where);
                    if (e.contains("intensity")) ev.intensity = e["intensity"].get<float>();
                }
                s.events.push_back(ev);
            }
        std::stable_sort(s.events.begin(), s.events.end(), [](const LightEvent& a, const LightEvent& b) { return a.time < b.time; });
        if (doc.contains("dump")) {
            if (!doc["dump"].is_array()) throw std::runtime_error("dump must be a list of frame numbers");
            for (std::size_t i = 0; i < doc["dump"].size(); ++i)
                s.dump_frames.push_back(int_field(doc["dump"][i], cat("dump[", i, "]")));
        }
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(cat("session script: ", e.what()));
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(cat("session script: ", e.what()));
    }
    return s;
}

SessionScript load_session_script(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path.string() + ": cannot read");
    nlohmann::json doc;
    try {
        in >> doc;
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(cat(path.string(), ": not JSON: ", e.what()));
    }
    try {
        return parse_session_script(doc);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(cat(path.string(), ": ", e.what()));
    }
}

SessionScript move_then_light_change(const Scene& scene, const Camera& start, int move, int still) {
    SessionScript s;
    s.fps = 30.0;
    s.aspect = 16.0f / 9.0f;
    const float r = scene.bounds().radius();
    const glm::vec3 right = glm::normalize(glm::cross(start.forward, start.up));
    const glm::vec3 target = start.position + start.forward * r;
    s.poses.push_back(pose_looking_at(0.0, start.position, target, start.yfov, s.aspect));
    s.poses.push_back(pose_looking_at(move / s.fps, start.position + right * (0.1f * r), target + right * (0.35f * r),
                                      start.yfov, s.aspect));
    LightEvent change;
    change.time = (move + 1) / s.fps;
    change.light = 0;
    const Light& l = scene.lights.front();
    if (l.type == LightType::Directional) change.direction = glm::normalize(l.direction + right * 0.2f);
    else change.position = l.position + right * (0.05f * r);
    change.intensity = l.intensity * 1.2f;
    s.events.push_back(change);
    s.frames = move + 1 + still;
    return s;
}

double FrameRow::gi_cpu_ms() const {
    double sum = 0.0;
    for (const auto& [name, t] : stages) sum += t.cpu_ms;
    return sum;
}

double FrameRow::gi_gpu_ms() const {
    double sum = 0.0;
    for (const auto& [name, t] : stages) sum += t.gpu_ms;
    return sum;
}

SessionResult run_session(const Scene& scene, const SessionScript& script, const SessionOptions& options,
                          const std::function<void(int, int)>& progress) {
    GpuScene gpu(scene);
    LightSet lights;
    std::vector<Light> current = scene.lights;
    lights.update(gpu, current);
    LightmapBaker baker(gpu, lights, options.bake);
    UpdateScheduler scheduler({options.bake.lightmap, options.fill_rows_per_frame, options.bake.bounces - 1,
                               options.bake.specular == SpecularMode::View});
    DeadReckoning reckoning;
    std::set<int> dumps(script.dump_frames.begin(), script.dump_frames.end());

    // The baseline's GI map target at the client resolution.
    DirectRenderer renderer(gpu, {512});
    renderer.set_output(RenderOutput::Indirect);
    if (!options.baseline_depth_prepass) renderer.set_depth_prepass(DepthPrepass::Off);
    std::unique_ptr<ScreenVctGi> screen_gi;
    Framebuffer fbo;
    Texture color, depth;
    if (options.mode == SessionMode::CloudBaking) {
        fbo = Framebuffer::create();
        color = Texture::create(GL_TEXTURE_2D);
        depth = Texture::create(GL_TEXTURE_2D);
        glTextureStorage2D(color.id(), 1, GL_RGBA16F, options.client_width, options.client_height);
        glTextureStorage2D(depth.id(), 1, GL_DEPTH_COMPONENT32F, options.client_width, options.client_height);
        glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
        glNamedFramebufferTexture(fbo.id(), GL_DEPTH_ATTACHMENT, depth.id(), 0);
    }

    SessionResult result;
    result.lightmap = options.bake.lightmap;
    const int frames = script.frame_count();
    std::size_t next_event = 0;
    std::optional<CameraPose> last_pose;
    for (int f = 0; f < frames; ++f) {
        const double t = f / script.fps;
        FrameEvents events;
        events.scene_loaded = f == 0;
        bool lights_changed = false;
        while (next_event < script.events.size() && script.events[next_event].time <= t) {
            apply(script.events[next_event++], current);
            lights_changed = true;
        }
        events.lights_changed = lights_changed && f > 0;
        const CameraPose pose = script.pose_at(t);
        events.camera_moved = !last_pose || !same_pose(*last_pose, pose);
        last_pose = pose;
        reckoning.add(pose);
        const auto predicted = reckoning.predict();

        FrameRow row;
        row.frame = f;
        row.time = t;
        StageTimer timer;
        if (lights_changed) {
            StageScope stage(&timer, "shadow");
            lights.update(gpu, current);
        }
        if (options.mode == SessionMode::Vrlm) {
            const FramePlan plan = scheduler.plan(events);
            const FrameStats stats = baker.run_frame(plan, {pose, predicted[0], predicted[1]});
            row.strategy = to_string(stats.strategy);
            row.marked = stats.marked;
            row.marked_diffuse = stats.marked_diffuse;
            row.marked_specular = stats.marked_specular;
            row.depth_maps = stats.depth_maps;
            row.mark_visited = stats.mark_visited;
            row.stages = stats.stages;
            if (f == 0) result.valid_texels = stats.marked;
        } else {
            // Cloud Baking: the voxels once, re-injection when lights change,
            // and a GI map for the current view every frame.
            if (f == 0) {
                FramePlan full;
                full.strategy = Strategy::Full;
                full.trace_all = true;
                full.reinject = true;
                const FrameStats stats = baker.run_frame(full, {pose});
                row.stages = stats.stages;
                result.valid_texels = stats.marked;
                screen_gi = std::make_unique<ScreenVctGi>(baker.grid(), baker.radiance(), baker.cones(), baker.area_lights());
                renderer.set_gi(screen_gi.get());
            } else if (events.lights_changed) {
                baker.inject(&timer);
            }
            row.strategy = f == 0 ? "full" : (events.lights_changed ? "light" : "gimap");
            StageScope stage(&timer, "gimap");
            ScopedGlState saved;
            glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
            glViewport(0, 0, options.client_width, options.client_height);
            const float zero[4] = {0, 0, 0, 0}, one = 1.0f;
            glClearNamedFramebufferfv(fbo.id(), GL_COLOR, 0, zero);
            glClearNamedFramebufferfv(fbo.id(), GL_DEPTH, 0, &one);
            renderer.draw(camera_of_pose(pose, scene), float(options.client_width) / options.client_height);
        }
        for (const auto& [name, s] : timer.totals()) row.stages[name] += s;
        if (dumps.count(f) && !options.dump_dir.empty())
            write_image(options.dump_dir / cat("lightmap_", f, ".exr"), baker.read_lightmap());
        result.rows.push_back(std::move(row));
        if (progress) progress(f + 1, frames);
    }
    return result;
}

namespace {
// New stages go at the end, so existing columns keep their places.
const char* const kStageColumns[] = {"shadow", "tsg", "voxelize", "inject", "mipmap", "mark",
                                     "diffuse", "bounce", "specular", "dilate", "gimap",
                                     "area_lights", "smooth_direction", "dilate_direction"};
}

void write_session_csv(const SessionResult& r, const std::filesystem::path& path) {
    std::ofstream out(path);
    out << "frame,time_s,strategy,marked,marked_diffuse,marked_specular,depth_maps,mark_visited,gi_cpu_ms,gi_gpu_ms";
    for (const char* s : kStageColumns) out << "," << s << "_cpu_ms," << s << "_gpu_ms";
    out << "\n";
    for (const FrameRow& row : r.rows) {
        out << row.frame << "," << row.time << "," << row.strategy << "," << row.marked << "," << row.marked_diffuse
            << "," << row.marked_specular << "," << row.depth_maps << "," << row.mark_visited << "," << row.gi_cpu_ms() << "," << row.gi_gpu_ms();
        for (const char* s : kStageColumns) {
            auto it = row.stages.find(s);
            out << "," << (it == row.stages.end() ? 0.0 : it->second.cpu_ms) << ","
                << (it == row.stages.end() ? 0.0 : it->second.gpu_ms);
        }
        out << "\n";
    }
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

nlohmann::json session_json(const SessionResult& r) {
    nlohmann::json rows = nlohmann::json::array();
    for (const FrameRow& row : r.rows) {
        nlohmann::json stages = nlohmann::json::object();
        for (const auto& [name, t] : row.stages) stages[name] = {{"cpu_ms", t.cpu_ms}, {"gpu_ms", t.gpu_ms}};
        rows.push_back({{"frame", row.frame}, {"time_s", row.time}, {"strategy", row.strategy},
                        {"marked", row.marked}, {"marked_diffuse", row.marked_diffuse},
                        {"marked_specular", row.marked_specular}, {"depth_maps", row.depth_maps},
                        {"mark_visited", row.mark_visited},
                        {"gi_cpu_ms", row.gi_cpu_ms()}, {"gi_gpu_ms", row.gi_gpu_ms()}, {"stages", stages}});
    }
    return {{"lightmap", r.lightmap}, {"valid_texels", r.valid_texels}, {"frames", rows}};
}

}  // namespace lc
