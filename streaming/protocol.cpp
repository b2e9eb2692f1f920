#include "streaming/protocol.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

namespace lc::proto {

using nlohmann::json;

namespace {

// Thrown inside this file only; parse_* turn it into a ParseError.
struct Fail {
    std::string code;
    std::string message;
};

[[noreturn]] void fail(std::string_view where, std::string_view what, const char* code = kBadMessage) {
    std::string m(where);
    m += ": ";
    m += what;
    throw Fail{code, std::move(m)};
}

// Reads the fields of one JSON object; `prefix` ("camera") names them in errors.
class Fields {
public:
    Fields(const json& obj, std::string prefix) : obj_(obj), prefix_(std::move(prefix)) {}

    std::string name(std::string_view key) const { return prefix_ + "." + std::string(key); }
    const json* find(const char* key) const {
        auto it = obj_.find(key);
        return it == obj_.end() ? nullptr : &*it;
    }
    const json& need(const char* key) const {
        const json* v = find(key);
        if (!v) fail(name(key), "missing");
        return *v;
    }

    // Any JSON number, finite, within [lo, hi] (open ends when the flags say so).
    double number(const char* key, double lo = -HUGE_VAL, double hi = HUGE_VAL, bool lo_open = false,
                  bool hi_open = false) const {
        return check_number(need(key), key, lo, hi, lo_open, hi_open);
    }
    std::optional<double> opt_number(const char* key, double lo = -HUGE_VAL, double hi = HUGE_VAL,
                                     bool lo_open = false, bool hi_open = false) const {
        const json* v = find(key);
        if (!v) return std::nullopt;
        return check_number(*v, key, lo, hi, lo_open, hi_open);
    }
    std::uint64_t uinteger(const char* key, std::uint64_t hi = kMaxSafeInteger) const {
        const json& v = need(key);
        std::uint64_t u = 0;
        if (v.is_number_unsigned()) {
            u = v.get<std::uint64_t>();
        } else if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
            u = static_cast<std::uint64_t>(v.get<std::int64_t>());
        } else {
            fail(name(key), "expected an integer >= 0");
        }
        if (u > hi) fail(name(key), "expected an integer <= " + std::to_string(hi));
        return u;
    }
    std::string string(const char* key) const {
        const json& v = need(key);
        if (!v.is_string()) fail(name(key), "expected a string");
        return v.get<std::string>();
    }
    bool boolean(const char* key) const {
        const json& v = need(key);
        if (!v.is_boolean()) fail(name(key), "expected true or false");
        return v.get<bool>();
    }
    json opt_object(const char* key) const {
        const json* v = find(key);
        if (!v) return json::object();
        if (!v->is_object()) fail(name(key), "expected an object");
        return *v;
    }
    // Exactly n finite numbers.
    template <int N>
    std::array<double, N> numbers(const json& v, const char* key) const {
        std::array<double, N> out{};
        bool ok = v.is_array() && v.size() == static_cast<std::size_t>(N);
        for (int i = 0; ok && i < N; ++i) {
            const json& e = v[static_cast<std::size_t>(i)];
            ok = e.is_number() && std::isfinite(out[i] = e.get<double>());
        }
        if (!ok) fail(name(key), "expected " + std::to_string(N) + " finite numbers");
        return out;
    }
    glm::dvec3 vec3(const char* key) const {
        auto a = numbers<3>(need(key), key);
        return {a[0], a[1], a[2]};
    }
    std::optional<glm::dvec3> opt_vec3(const char* key) const {
        if (!find(key)) return std::nullopt;
        return vec3(key);
    }

private:
    double check_number(const json& v, const char* key, double lo, double hi, bool lo_open, bool hi_open) const {
        if (!v.is_number()) fail(name(key), "expected a number");
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail(name(key), "expected a finite number");
        const bool below = lo_open ? !(d > lo) : !(d >= lo);
        const bool above = hi_open ? !(d < hi) : !(d <= hi);
        if (below || above) {
            std::string range;
            if (std::isfinite(lo) && std::isfinite(hi)) {
                range = std::string("in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
            } else if (std::isfinite(lo)) {
                range = std::string(lo_open ? "> " : ">= ") + fmt(lo);
            } else {
                range = std::string(hi_open ? "< " : "<= ") + fmt(hi);
            }
            fail(name(key), "expected a number " + range + ", got " + fmt(d));
        }
        return d;
    }
    static std::string fmt(double d) {
        if (d == std::floor(d) && std::fabs(d) < 1e15) return std::to_string(static_cast<long long>(d));
        return json(d).dump();
    }

    const json& obj_;
    std::string prefix_;
};

// Nesting depth of JSON text ([ and { outside strings), stopping once over `limit`.
// Linear and allocation free, so hostile input cannot exhaust the stack or memory.
bool json_depth_exceeds(std::string_view text, int limit) {
    int depth = 0;
    bool in_string = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > limit) return true;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return false;
}

// Common part of both parsers: size, depth, JSON syntax, object, "v", "type".
json parse_envelope(std::string_view text, std::size_t max_bytes, std::string& type) {
    if (text.size() > max_bytes) {
        fail("message", std::to_string(text.size()) + " bytes, over the limit of " + std::to_string(max_bytes),
             kTooLarge);
    }
    if (json_depth_exceeds(text, kMaxJsonDepth)) {
        fail("message", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    json j;
    try {
        j = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
        // "[json.exception.parse_error.101] parse error at line 1, ..." -> the part after "] ".
        std::string_view why = e.what();
        if (auto at = why.find("] "); at != std::string_view::npos) why.remove_prefix(at + 2);
        if (why.size() > 160) why = why.substr(0, 160);
        fail("message", "not valid JSON (" + std::string(why) + ")");
    }
    if (!j.is_object()) fail("message", "expected a JSON object");
    auto t = j.find("type");
    if (t == j.end()) fail("message.type", "missing");
    if (!t->is_string()) fail("message.type", "expected a string");
    type = t->get<std::string>();
    auto v = j.find("v");
    if (v != j.end()) {
        if (!v->is_number_integer() || v->get<std::int64_t>() != kVersion) {
            fail(type + ".v", "unsupported version " + v->dump() + ", this side speaks 1", kUnsupportedVersion);
        }
    }
    return j;
}

[[noreturn]] void unknown_type(const std::string& type, const char* side) {
    std::string shown = type.size() > 64 ? type.substr(0, 64) + "..." : type;
    fail("message.type", "unknown type '" + shown + "' for a " + side + " message", kUnknownType);
}

// Division by a length that rounds to 1 would still move the last bit, so a
// unit vector sent back and forth would drift: within rounding of 1, keep it
// (found by tests/fuzz/fuzz_client_message: to_json is then a fixed point).
double unit_scale(double len) { return std::abs(len - 1.0) <= 4.0 * std::numeric_limits<double>::epsilon() ? 1.0 : len; }

glm::dvec3 normalized(const glm::dvec3& v, const std::string& where) {
    const double len = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (!(len > 1e-12) || !std::isfinite(len)) fail(where, "expected a non-zero vector");
    return v / unit_scale(len);
}

Ping parse_ping(const Fields& f) { return Ping{f.uinteger("id"), f.number("time")}; }
Pong parse_pong(const Fields& f) { return Pong{f.uinteger("id"), f.number("time"), f.number("peer_time")}; }

CameraMsg parse_camera(const Fields& f) {
    CameraMsg c;
    c.position = f.vec3("position");
    auto q = f.numbers<4>(f.need("orientation"), "orientation");
    const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(len > 1e-12) || !std::isfinite(len)) fail(f.name("orientation"), "expected a non-zero quaternion");
    const double scale = unit_scale(len);
    c.orientation = glm::dquat(q[3] / scale, q[0] / scale, q[1] / scale, q[2] / scale);  // glm: (w, x, y, z)
    c.fov_y_deg = f.number("fov_y_deg", 0.0, 179.0, true, true);
    c.aspect = f.number("aspect", 0.0, 20.0, true, false);
    c.time = f.number("time", 0.0);
    c.frame_interval = f.number("frame_interval", 0.0);
    return c;
}

LightKind parse_light_kind(const Fields& f) {
    const std::string kind = f.string("kind");
    if (kind == "directional") return LightKind::Directional;
    if (kind == "point") return LightKind::Point;
    if (kind == "spot") return LightKind::Spot;
    fail(f.name("kind"), "expected directional, point or spot");
}

LightProps parse_light_props(const Fields& f) {
    LightProps p;
    p.position = f.opt_vec3("position");
    if (auto d = f.opt_vec3("direction")) p.direction = normalized(*d, f.name("direction"));
    if (auto c = f.opt_vec3("color")) {
        if (c->x < 0 || c->y < 0 || c->z < 0) fail(f.name("color"), "expected 3 finite numbers >= 0");
        p.color = c;
    }
    p.intensity = f.opt_number("intensity", 0.0);
    p.range = f.opt_number("range", 0.0);
    p.inner_cone_deg = f.opt_number("inner_cone_deg", 0.0, 90.0);
    p.outer_cone_deg = f.opt_number("outer_cone_deg", 0.0, 90.0, true, false);
    if (p.inner_cone_deg && p.outer_cone_deg && *p.inner_cone_deg > *p.outer_cone_deg) {
        fail(f.name("inner_cone_deg"), "must not exceed outer_cone_deg");
    }
    return p;
}

LightEdit parse_light(const Fields& f) {
    LightEdit e;
    if (f.find("token")) e.token = f.string("token");
    const std::string op = f.string("op");
    if (op == "change") {
        LightChange c;
        c.index = static_cast<std::uint32_t>(f.uinteger("index", std::numeric_limits<std::uint32_t>::max()));
        c.props = parse_light_props(f);
        if (c.props == LightProps{}) {
            fail("light", "change needs at least one of position, direction, color, intensity, range, "
                          "inner_cone_deg, outer_cone_deg");
        }
        e.op = c;
    } else if (op == "add") {
        LightAdd a;
        a.kind = parse_light_kind(f);
        const std::string kind = to_string(a.kind);
        a.props = parse_light_props(f);
        if (a.kind != LightKind::Point && !a.props.direction) fail(f.name("direction"), "missing (needed by " + kind + ")");
        if (a.kind != LightKind::Directional && !a.props.position) fail(f.name("position"), "missing (needed by " + kind + ")");
        e.op = a;
    } else if (op == "remove") {
        e.op = LightRemove{static_cast<std::uint32_t>(f.uinteger("index", std::numeric_limits<std::uint32_t>::max()))};
    } else {
        fail(f.name("op"), "expected change, add or remove");
    }
    return e;
}

ClientStats parse_client_stats(const Fields& f) {
    ClientStats s;
    s.fps = f.number("fps", 0.0);
    s.decoded_frames = f.uinteger("decoded_frames");
    s.dropped_frames = f.uinteger("dropped_frames");
    s.last_frame_age_ms = f.number("last_frame_age_ms", 0.0);
    s.extra = f.opt_object("extra");
    return s;
}

ServerStats parse_server_stats(const Fields& f) {
    ServerStats s;
    s.clients = static_cast<std::uint32_t>(f.uinteger("clients", std::numeric_limits<std::uint32_t>::max()));
    s.frames_sent = f.uinteger("frames_sent");
    s.bitrate_kbps = f.number("bitrate_kbps", 0.0);
    s.fps = f.number("fps", 0.0);
    s.marked_texels = f.uinteger("marked_texels");
    s.lightmap_age_ms = f.number("lightmap_age_ms", 0.0);
    const json stages = f.opt_object("stage_ms");
    for (auto it = stages.begin(); it != stages.end(); ++it) {
        const std::string where = f.name("stage_ms") + "." + it.key();
        if (!it->is_number()) fail(where, "expected a number");
        const double d = it->get<double>();
        if (!std::isfinite(d) || d < 0) fail(where, "expected a finite number >= 0");
        s.stage_ms[it.key()] = d;
    }
    s.extra = f.opt_object("extra");
    return s;
}

Hello parse_hello(const Fields& f) {
    Hello h;
    h.version = static_cast<int>(f.uinteger("version", 1000));
    if (h.version < 1) fail(f.name("version"), "expected an integer >= 1");
    h.client_id = f.uinteger("client_id");
    h.scene_url = f.string("scene_url");
    if (h.scene_url.empty() || h.scene_url[0] != '/') fail(f.name("scene_url"), "expected a path starting with '/'");
    h.lightmap_size = static_cast<std::uint32_t>(f.uinteger("lightmap_size", 16384));
    if (h.lightmap_size == 0) fail(f.name("lightmap_size"), "expected an integer in [1, 16384]");
    h.frame_width = static_cast<std::uint32_t>(f.uinteger("frame_width", 32768));
    h.frame_height = static_cast<std::uint32_t>(f.uinteger("frame_height", 16384));
    h.frame_layout = f.string("frame_layout");
    const bool directional = h.frame_layout == kLayoutDirectional;
    if (h.frame_layout != kLayoutView && !directional)
        fail(f.name("frame_layout"), std::string("expected ") + kLayoutView + " or " + kLayoutDirectional);
    if (h.frame_width != 2 * h.lightmap_size || h.frame_height != h.lightmap_size)
        fail("hello.frame_width", "expected frame 2N x N for lightmap_size N");
    h.codec = f.string("codec");
    if (h.codec.empty()) fail(f.name("codec"), "expected a non-empty string");
    h.tone_curve = f.opt_object("tone_curve");
    if (!f.find("tone_curve")) fail(f.name("tone_curve"), "missing");
    auto t = h.tone_curve.find("type");
    if (t == h.tone_curve.end() || !t->is_string()) fail(f.name("tone_curve.type"), "expected a string");
    h.frame_rate = f.number("frame_rate", 0.0, 1000.0, true, false);
    h.max_message_bytes = f.uinteger("max_message_bytes");
    if (h.max_message_bytes < 1024) fail(f.name("max_message_bytes"), "expected an integer >= 1024");
    h.light_edits_need_token = f.boolean("light_edits_need_token");
    return h;
}

LightsMsg parse_lights(const Fields& f) {
    const json& list = f.need("lights");
    if (!list.is_array()) fail(f.name("lights"), "expected an array");
    if (list.size() > kMaxLightsInMessage) fail(f.name("lights"), "more than " + std::to_string(kMaxLightsInMessage) + " lights");
    LightsMsg m;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = f.name("lights") + "[" + std::to_string(i) + "]";
        if (!list[i].is_object()) fail(where, "expected an object");
        const Fields l(list[i], where);
        LightState s;
        s.kind = parse_light_kind(l);
        if (l.find("name")) s.name = l.string("name");
        const LightProps p = parse_light_props(l);
        s.position = p.position.value_or(s.position);
        s.direction = p.direction.value_or(s.direction);
        s.color = p.color.value_or(s.color);
        s.intensity = p.intensity.value_or(s.intensity);
        s.range = p.range.value_or(s.range);
        s.outer_cone_deg = p.outer_cone_deg.value_or(s.outer_cone_deg);
        s.inner_cone_deg = p.inner_cone_deg.value_or(std::min(s.inner_cone_deg, s.outer_cone_deg));
        if (s.inner_cone_deg > s.outer_cone_deg) fail(where + ".inner_cone_deg", "must not exceed outer_cone_deg");
        m.lights.push_back(s);
    }
    return m;
}

ErrorMsg parse_error_msg(const Fields& f) {
    ErrorMsg e{f.string("code"), f.string("message")};
    if (e.code.empty()) fail(f.name("code"), "expected a non-empty string");
    return e;
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json vec(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

json base(const char* type) { return json{{"type", type}, {"v", kVersion}}; }

void put_props(json& j, const LightProps& p) {
    if (p.position) j["position"] = vec(*p.position);
    if (p.direction) j["direction"] = vec(*p.direction);
    if (p.color) j["color"] = vec(*p.color);
    if (p.intensity) j["intensity"] = *p.intensity;
    if (p.range) j["range"] = *p.range;
    if (p.inner_cone_deg) j["inner_cone_deg"] = *p.inner_cone_deg;
    if (p.outer_cone_deg) j["outer_cone_deg"] = *p.outer_cone_deg;
}

void put_le(std::vector<std::uint8_t>& out, std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get_le(std::span<const std::uint8_t> in, std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in[at + static_cast<std::size_t>(i)]) << (8 * i);
    return v;
}

bool has_start_code(std::span<const std::uint8_t> au) {
    return (au.size() >= 3 && au[0] == 0 && au[1] == 0 && au[2] == 1) ||
           (au.size() >= 4 && au[0] == 0 && au[1] == 0 && au[2] == 0 && au[3] == 1);
}

}  // namespace

int close_code_for(std::string_view error_code) noexcept {
    return error_code == kTooLarge ? kCloseTooBig : 0;
}

bool tokens_match(std::string_view given, std::string_view expected) noexcept {
    // Every byte of the longer string is visited and folded into `diff`; a
    // volatile accumulator keeps the compiler from exiting early.
    volatile unsigned diff = given.size() != expected.size() ? 1u : 0u;
    const std::size_t n = std::max(given.size(), expected.size());
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char a = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
        const unsigned char b = i < expected.size() ? static_cast<unsigned char>(expected[i]) : 0;
        diff = diff | static_cast<unsigned>(a ^ b);
    }
    return diff == 0 && !expected.empty();
}

const char* to_string(LightKind k) noexcept {
    switch (k) {
    case LightKind::Directional: return "directional";
    case LightKind::Point: return "point";
    case LightKind::Spot: return "spot";
    }
    return "point";
}

Hello make_hello(std::uint32_t n, bool directional) {
    Hello h;
    h.lightmap_size = n;
    h.frame_width = 2 * n;
    h.frame_height = n;
    h.frame_layout = directional ? kLayoutDirectional : kLayoutView;
    h.scene_url = "/scene/scene.gltf";
    h.codec = "avc1.640028";
    h.tone_curve = json{{"type", "log2"}, {"exposure", 1.0}, {"white", 64.0}};
    h.frame_rate = 30.0;
    return h;
}

// ---------------------------------------------------------------- to_json

std::string to_json(const Hello& h) {
    json j = base("hello");
    j["version"] = h.version;
    j["client_id"] = h.client_id;
    j["scene_url"] = h.scene_url;
    j["lightmap_size"] = h.lightmap_size;
    j["frame_width"] = h.frame_width;
    j["frame_height"] = h.frame_height;
    j["frame_layout"] = h.frame_layout;
    j["codec"] = h.codec;
    j["tone_curve"] = h.tone_curve;
    j["frame_rate"] = h.frame_rate;
    j["max_message_bytes"] = h.max_message_bytes;
    j["light_edits_need_token"] = h.light_edits_need_token;
    return dump(j);
}

std::string to_json(const ServerStats& s) {
    json j = base("stats");
    j["clients"] = s.clients;
    j["frames_sent"] = s.frames_sent;
    j["bitrate_kbps"] = s.bitrate_kbps;
    j["fps"] = s.fps;
    j["marked_texels"] = s.marked_texels;
    j["lightmap_age_ms"] = s.lightmap_age_ms;
    j["stage_ms"] = json::object();
    for (const auto& [k, v] : s.stage_ms) j["stage_ms"][k] = v;
    if (s.extra.is_object() && !s.extra.empty()) j["extra"] = s.extra;
    return dump(j);
}

std::string to_json(const ErrorMsg& e) {
    json j = base("error");
    j["code"] = e.code;
    j["message"] = e.message;
    return dump(j);
}

std::string to_json(const LightsMsg& m) {
    json j = base("lights");
    j["lights"] = json::array();
    for (const LightState& l : m.lights) {
        json o{{"kind", to_string(l.kind)}, {"name", l.name}, {"position", vec(l.position)},
               {"direction", vec(l.direction)}, {"color", vec(l.color)}, {"intensity", l.intensity},
               {"range", l.range}, {"inner_cone_deg", l.inner_cone_deg}, {"outer_cone_deg", l.outer_cone_deg}};
        j["lights"].push_back(std::move(o));
    }
    return dump(j);
}

std::string to_json(const Ping& p) {
    json j = base("ping");
    j["id"] = p.id;
    j["time"] = p.time;
    return dump(j);
}

std::string to_json(const Pong& p) {
    json j = base("pong");
    j["id"] = p.id;
    j["time"] = p.time;
    j["peer_time"] = p.peer_time;
    return dump(j);
}

std::string to_json(const CameraMsg& c) {
    json j = base("camera");
    j["position"] = vec(c.position);
    j["orientation"] = json::array({c.orientation.x, c.orientation.y, c.orientation.z, c.orientation.w});
    j["fov_y_deg"] = c.fov_y_deg;
    j["aspect"] = c.aspect;
    j["time"] = c.time;
    j["frame_interval"] = c.frame_interval;
    return dump(j);
}

std::string to_json(const LightEdit& e) {
    json j = base("light");
    if (!e.token.empty()) j["token"] = e.token;
    if (const auto* c = std::get_if<LightChange>(&e.op)) {
        j["op"] = "change";
        j["index"] = c->index;
        put_props(j, c->props);
    } else if (const auto* a = std::get_if<LightAdd>(&e.op)) {
        j["op"] = "add";
        j["kind"] = to_string(a->kind);
        put_props(j, a->props);
    } else {
        j["op"] = "remove";
        j["index"] = std::get<LightRemove>(e.op).index;
    }
    return dump(j);
}

std::string to_json(const ClientStats& s) {
    json j = base("stats");
    j["fps"] = s.fps;
    j["decoded_frames"] = s.decoded_frames;
    j["dropped_frames"] = s.dropped_frames;
    j["last_frame_age_ms"] = s.last_frame_age_ms;
    if (s.extra.is_object() && !s.extra.empty()) j["extra"] = s.extra;
    return dump(j);
}

std::string to_json(const ClientMessage& m) {
    return std::visit([](const auto& x) { return to_json(x); }, m);
}
std::string to_json(const ServerMessage& m) {
    return std::visit([](const auto& x) { return to_json(x); }, m);
}

// ---------------------------------------------------------------- parsing

std::variant<ClientMessage, ParseError> parse_client_message(std::string_view text, std::size_t max_bytes) noexcept {
    try {
        std::string type;
        const json j = parse_envelope(text, max_bytes, type);
        const Fields f(j, type);
        if (type == "camera") return ClientMessage{parse_camera(f)};
        if (type == "light") return ClientMessage{parse_light(f)};
        if (type == "stats") return ClientMessage{parse_client_stats(f)};
        if (type == "ping") return ClientMessage{parse_ping(f)};
        if (type == "pong") return ClientMessage{parse_pong(f)};
        unknown_type(type, "client");
    } catch (const Fail& e) {
        return ParseError{e.code, e.message};
    } catch (const std::exception& e) {  // bad_alloc, or a json accessor we did not guard
        return ParseError{kBadMessage, std::string("message: ") + e.what()};
    } catch (...) {
        return ParseError{kBadMessage, "message: unreadable"};
    }
}

std::variant<ServerMessage, ParseError> parse_server_message(std::string_view text, std::size_t max_bytes) noexcept {
    try {
        std::string type;
        const json j = parse_envelope(text, max_bytes, type);
        const Fields f(j, type);
        if (type == "hello") return ServerMessage{parse_hello(f)};
        if (type == "stats") return ServerMessage{parse_server_stats(f)};
        if (type == "error") return ServerMessage{parse_error_msg(f)};
        if (type == "lights") return ServerMessage{parse_lights(f)};
        if (type == "ping") return ServerMessage{parse_ping(f)};
        if (type == "pong") return ServerMessage{parse_pong(f)};
        unknown_type(type, "server");
    } catch (const Fail& e) {
        return ParseError{e.code, e.message};
    } catch (const std::exception& e) {
        return ParseError{kBadMessage, std::string("message: ") + e.what()};
    } catch (...) {
        return ParseError{kBadMessage, "message: unreadable"};
    }
}

// ---------------------------------------------------------------- frames

std::vector<std::uint8_t> encode_frame(const FrameHeader& h, std::span<const std::uint8_t> au) {
    if (au.empty()) throw std::invalid_argument("encode_frame: empty access unit");
    if (au.size() > std::numeric_limits<std::uint32_t>::max() - kFrameHeaderSize) {
        throw std::invalid_argument("encode_frame: access unit over 4 GiB");
    }
    if (!has_start_code(au)) throw std::invalid_argument("encode_frame: access unit lacks an Annex-B start code");
    if (!std::isfinite(h.pose_time)) throw std::invalid_argument("encode_frame: pose_time is not finite");
    if (!h.has_pose_time && h.pose_time != 0.0) {
        throw std::invalid_argument("encode_frame: pose_time set without has_pose_time");
    }
    std::vector<std::uint8_t> out(kFrameHeaderSize + au.size());
    std::memcpy(out.data(), kFrameMagic, 4);
    const std::uint16_t flags =
        static_cast<std::uint16_t>((h.key_frame ? kFlagKeyFrame : 0) | (h.has_pose_time ? kFlagPoseTime : 0));
    put_le(out, 4, kFrameHeaderSize, 2);
    put_le(out, 6, flags, 2);
    put_le(out, 8, h.frame_number, 4);
    put_le(out, 12, h.server_time_us, 8);
    put_le(out, 20, std::bit_cast<std::uint64_t>(h.pose_time), 8);
    put_le(out, 28, h.marked_texels, 4);
    put_le(out, 32, au.size(), 4);
    std::memcpy(out.data() + kFrameHeaderSize, au.data(), au.size());
    return out;
}

std::variant<ParsedFrame, ParseError> parse_frame(std::span<const std::uint8_t> bytes) noexcept {
    auto err = [](std::string m) { return ParseError{kBadMessage, "frame: " + std::move(m)}; };
    if (bytes.size() < kFrameHeaderSize) {
        return err(std::to_string(bytes.size()) + " bytes, shorter than the " + std::to_string(kFrameHeaderSize) +
                   "-byte header");
    }
    if (std::memcmp(bytes.data(), kFrameMagic, 4) != 0) return err("bad magic (expected \"LCF1\")");
    const std::uint64_t header_size = get_le(bytes, 4, 2);
    if (header_size < kFrameHeaderSize) {
        return err("header_size " + std::to_string(header_size) + " < " + std::to_string(kFrameHeaderSize));
    }
    const std::uint64_t payload_size = get_le(bytes, 32, 4);
    if (header_size + payload_size != bytes.size()) {
        return err("size mismatch: header_size " + std::to_string(header_size) + " + payload_size " +
                   std::to_string(payload_size) + " != " + std::to_string(bytes.size()) + " bytes received");
    }
    if (payload_size == 0) return err("empty payload");
    ParsedFrame f;
    const auto flags = static_cast<std::uint16_t>(get_le(bytes, 6, 2));
    f.header.key_frame = (flags & kFlagKeyFrame) != 0;
    f.header.has_pose_time = (flags & kFlagPoseTime) != 0;
    f.header.frame_number = static_cast<std::uint32_t>(get_le(bytes, 8, 4));
    f.header.server_time_us = get_le(bytes, 12, 8);
    if (f.header.has_pose_time) {
        f.header.pose_time = std::bit_cast<double>(get_le(bytes, 20, 8));
        if (!std::isfinite(f.header.pose_time)) return err("pose_time is not finite");
    }
    f.header.marked_texels = static_cast<std::uint32_t>(get_le(bytes, 28, 4));
    f.payload = bytes.subspan(static_cast<std::size_t>(header_size));
    if (!has_start_code(f.payload)) return err("payload is not an Annex-B access unit (no start code)");
    return f;
}

}  // namespace lc::proto
