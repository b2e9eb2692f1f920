// The network layer alone: a client that stops reading must not stall the
// others or make the server's memory grow; it is resynced on a key frame.
#include "streaming/stream_server.h"
#include "tests/temp_dir.h"
#include "streaming/ws_client.h"

#include <catch2/catch.hpp>

#include <sys/socket.h>

#include <iostream>

using namespace lc;

TEST_CASE("a client that stops reading drops stale frames and resyncs on a key frame", "[server][slow-client]") {
    test::TempDir dir;
    StreamServerOptions o;
    o.port = 0;
    o.web_root = dir.path();
    o.scene_root = dir.path();
    o.max_queued_frames = 3;
    StreamServerHooks hooks;
    hooks.on_open = [](int) { return std::string(R"({"type":"hello"})"); };
    StreamServer server(o, hooks);
    auto pump = [&] { server.service(1); };

    WsClient reader(server.port(), pump);
    WsClient stalled(server.port(), pump);   // never reads after the handshake
    REQUIRE(reader.receive(pump));                      // hello
    REQUIRE(server.client_count() == 2);

    const std::vector<std::uint8_t> frame(256 * 1024, 0x5a);   // large enough to fill socket buffers fast
    int received = 0;
    const int total = 120;
    for (int i = 0; i < total; ++i) {
        server.broadcast_frame(frame, i % 40 == 0);
        // The reader keeps up: it takes every frame before the next one is made.
        while (auto m = reader.receive(pump, 3000)) {
            if (m->opcode == 2) { ++received; break; }
        }
    }
    std::cout << "reader got " << received << " of " << total << " frames; " << server.frames_dropped()
              << " frames dropped for the stalled client\n";
    CHECK(received == total);               // never stalled by the other client
    CHECK(server.frames_dropped() > 0);     // the stalled client's backlog was dropped, not kept
    CHECK(server.client_count() == 2);      // and it is still connected, waiting for a key frame
    CHECK(server.any_client_needs_key());
    // A key frame is queued for it again: it is resynced, not cut off.
    server.broadcast_frame(frame, true);
    CHECK_FALSE(server.any_client_needs_key());
}
