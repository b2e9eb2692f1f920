// Session scripts: parsing, camera interpolation, clear errors.
#include "apps/common/session.h"

#include <catch2/catch.hpp>

using lc::parse_session_script;
using nlohmann::json;

TEST_CASE("session scripts interpolate keyframes and sort events", "[session]") {
    const json doc = json::parse(R"({
        "fps": 10, "fov": 60,
        "camera": [{"t": 0, "eye": [0, 0, 0], "target": [0, 0, -1]}, {"t": 1, "eye": [2, 0, 0], "target": [2, 0, -1]}],
        "events": [{"t": 0.5, "remove": 0}, {"t": 0.2, "light": 0, "intensity": 3}, {"t": 0.3, "add": "point pos=0,1,0"}]
    })");
    const lc::SessionScript s = parse_session_script(doc);
    CHECK(s.frame_count() == 11);
    CHECK(s.pose_at(0.5).position.x == Approx(1.0f));
    CHECK(s.pose_at(5.0).position.x == Approx(2.0f));   // holds the last keyframe
    CHECK(s.pose_at(0.5).forward().z == Approx(-1.0f));
    CHECK(s.pose_at(0.5).yfov == Approx(glm::radians(60.0f)));
    REQUIRE(s.events.size() == 3);
    CHECK(s.events[0].time == Approx(0.2));
    CHECK(s.events[1].kind == lc::LightEvent::Kind::Add);
    CHECK(s.events[2].kind == lc::LightEvent::Kind::Remove);
}

TEST_CASE("malformed session scripts name what is wrong", "[session][bad-input]") {
    auto error_of = [](const char* text) {
        try {
            parse_session_script(json::parse(text));
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK(error_of(R"({"fps": 30})").find("camera") != std::string::npos);
    CHECK(error_of(R"({"camera": [{"t": 0, "eye": [0, 0], "target": [0, 0, 1]}]})").find("camera[0].eye") != std::string::npos);
    CHECK(error_of(R"({"camera": [{"t": 1, "eye": [0,0,0], "target": [0,0,1]}, {"t": 0, "eye": [0,0,0], "target": [0,0,1]}]})")
              .find("increase") != std::string::npos);
    CHECK(error_of(R"({"fps": -1, "camera": [{"t": 0, "eye": [0,0,0], "target": [0,0,1]}]})").find("fps") != std::string::npos);
    CHECK(error_of(R"({"camera": [{"t": 0, "eye": [0,0,0], "target": [0,0,1]}], "events": [{"t": 1, "add": "laser"}]})")
              .find("unknown type") != std::string::npos);
    CHECK(error_of(R"({"camera": [{"t": "soon", "eye": [0,0,0], "target": [0,0,1]}]})").find("session script") != std::string::npos);
}
