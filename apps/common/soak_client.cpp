#include "apps/common/soak_client.h"

#include "streaming/protocol.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <glm/gtc/quaternion.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace lc {

const char* to_string(SoakBehaviour b) {
    switch (b) {
    case SoakBehaviour::Reader: return "reader";
    case SoakBehaviour::Editor: return "editor";
    case SoakBehaviour::SlowReader: return "slow_reader";
    case SoakBehaviour::Stalled: return "stalled";
    case SoakBehaviour::Garbage: return "garbage";
    case SoakBehaviour::Oversized: return "oversized";
    case SoakBehaviour::Binary: return "binary";
    case SoakBehaviour::WrongToken: return "wrong_token";
    case SoakBehaviour::Vanisher: return "vanisher";
    }
    return "?";
}

int expected_close_code(SoakBehaviour b) {
    switch (b) {
    case SoakBehaviour::Garbage:
    case SoakBehaviour::WrongToken: return proto::kClosePolicy;
    case SoakBehaviour::Oversized: return proto::kCloseTooBig;
    case SoakBehaviour::Binary: return proto::kCloseUnsupportedData;
    default: return 0;
    }
}

SoakClient::SoakClient(int port, SoakBehaviour behaviour, const SoakScene& scene, double now, double lifetime_s,
                       std::uint32_t seed)
    : behaviour_(behaviour), scene_(scene), rng_(seed), born_(now), leave_at_(now + lifetime_s), next_action_(now) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    // Loopback connects complete at once (the kernel's backlog), even while
    // the server is busy with a frame.
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
        if (fd_ >= 0) ::close(fd_);
        throw std::runtime_error("soak: cannot connect to 127.0.0.1:" + std::to_string(port));
    }
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
    orbit_ = std::uniform_real_distribution<float>(0.0f, 6.2831853f)(rng_);
    const std::string request = "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                                "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                                "Sec-WebSocket-Protocol: lightcast.v1\r\n\r\n";
    tx_.assign(request.begin(), request.end());
    flush();
}

SoakClient::~SoakClient() { close_socket(); }

void SoakClient::close_socket() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

void SoakClient::flush() {
    while (fd_ >= 0 && !tx_.empty()) {
        const ssize_t n = ::send(fd_, tx_.data(), tx_.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n <= 0) {
            if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
            tx_.clear();   // the server closed: what it said is still to be read
            return;
        }
        tx_.erase(tx_.begin(), tx_.begin() + n);
    }
}

void SoakClient::send_message(int opcode, const void* data, std::size_t size, bool fin) {
    std::vector<std::uint8_t> f;
    f.push_back(static_cast<std::uint8_t>((fin ? 0x80 : 0) | opcode));
    if (size < 126) {
        f.push_back(static_cast<std::uint8_t>(0x80 | size));
    } else if (size < 65536) {
        f.push_back(0x80 | 126);
        f.push_back(static_cast<std::uint8_t>(size >> 8));
        f.push_back(static_cast<std::uint8_t>(size & 0xff));
    } else {
        f.push_back(0x80 | 127);
        for (int i = 7; i >= 0; --i) f.push_back(static_cast<std::uint8_t>((std::uint64_t(size) >> (8 * i)) & 0xff));
    }
    std::uint8_t mask[4];
    for (auto& m : mask) m = static_cast<std::uint8_t>(rng_());
    f.insert(f.end(), mask, mask + 4);
    const auto* p = static_cast<const std::uint8_t*>(data);
    for (std::size_t i = 0; i < size; ++i) f.push_back(p[i] ^ mask[i % 4]);
    tx_.insert(tx_.end(), f.begin(), f.end());
    flush();
}

void SoakClient::read_available(std::size_t budget) {
    std::uint8_t buf[16384];
    while (fd_ >= 0 && budget > 0) {
        const ssize_t n = ::recv(fd_, buf, std::min(sizeof(buf), budget), MSG_DONTWAIT);
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
        if (n <= 0) {   // the server closed the TCP connection
            end_ = n == 0 ? "EOF" : std::strerror(errno);
            closed_by_server_ = true;
            close_socket();
            return;
        }
        rx_.insert(rx_.end(), buf, buf + n);
        budget -= static_cast<std::size_t>(n);
    }
}

void SoakClient::parse_frames(double now) {
    if (!upgraded_) {
        const std::string head(rx_.begin(), rx_.end());
        const auto end = head.find("\r\n\r\n");
        if (end == std::string::npos) return;
        if (head.compare(0, 12, "HTTP/1.1 101") != 0) {   // refused (e.g. over --max-clients at the HTTP level)
            closed_by_server_ = true;
            close_socket();
            return;
        }
        upgraded_ = true;
        rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(end + 4));
    }
    std::size_t at = 0;
    while (true) {
        const std::size_t avail = rx_.size() - at;
        if (avail < 2) break;
        const std::uint8_t* h = rx_.data() + at;
        std::size_t header = 2;
        std::uint64_t len = h[1] & 0x7f;
        if (len == 126) {
            if (avail < 4) break;
            len = (std::uint64_t(h[2]) << 8) | h[3];
            header = 4;
        } else if (len == 127) {
            if (avail < 10) break;
            len = 0;
            for (int i = 0; i < 8; ++i) len = (len << 8) | h[2 + i];
            header = 10;
        }
        if (avail < header + len) break;
        const int opcode = h[0] & 0x0f;
        const bool fin = h[0] & 0x80;
        partial_.insert(partial_.end(), h + header, h + header + len);
        if (opcode != 0) partial_opcode_ = opcode;
        at += header + static_cast<std::size_t>(len);
        if (fin) {
            std::vector<std::uint8_t> message;
            message.swap(partial_);
            on_message(partial_opcode_, message, now);
            if (close_code_) break;   // nothing follows a close frame
        }
    }
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(std::min(at, rx_.size())));
}

void SoakClient::on_message(int opcode, const std::vector<std::uint8_t>& data, double now) {
    if (opcode == 8) {   // close: remember the code (1005: none given), hang up
        close_code_ = data.size() >= 2 ? (data[0] << 8) | data[1] : 1005;
        closed_by_server_ = true;
        close_socket();
        return;
    }
    if (opcode == 1) return on_text(std::string(data.begin(), data.end()), now);
    if (opcode != 2) return;
    auto parsed = proto::parse_frame(data);
    const auto* frame = std::get_if<proto::ParsedFrame>(&parsed);
    if (!frame || static_cast<std::int64_t>(frame->header.frame_number) <= last_frame_number_ ||
        (frames_ == 0 && !frame->header.key_frame)) {
        ++corrupt_frames_;
    } else {
        last_frame_number_ = frame->header.frame_number;
    }
    ++frames_;
    if (first_frame_s_ < 0.0 && hello_) first_frame_s_ = now - hello_time_;
    if (change_time_ >= 0.0) {
        const double gap = now - change_time_;
        max_change_gap_s_ = std::max(max_change_gap_s_, gap);
        late_changes_ += gap > 2.0;
        change_time_ = -1.0;
    }
}

void SoakClient::on_text(const std::string& text, double now) {
    auto parsed = proto::parse_server_message(text);
    const auto* message = std::get_if<proto::ServerMessage>(&parsed);
    if (!message) return;
    if (const auto* hello = std::get_if<proto::Hello>(message)) {
        hello_ = true;
        hello_time_ = now;
        client_id_ = hello->client_id;
    } else if (const auto* lights = std::get_if<proto::LightsMsg>(message)) {
        if (lights_messages_++ == 0) {
            if (!lights->lights.empty()) base_intensity_ = static_cast<float>(lights->lights[0].intensity);
        } else {
            ++changes_;
            if (change_time_ < 0.0) change_time_ = now;   // the lightmap changes: a frame must follow
        }
    } else if (const auto* stats = std::get_if<proto::ServerStats>(message)) {
        // Frames written before this message was queued came before it.
        if (frames_ < stats->frames_sent) ++stats_violations_;
        server_frames_sent_ = stats->frames_sent;
        frames_at_last_stats_ = frames_;
    } else if (std::holds_alternative<proto::ErrorMsg>(*message)) {
        ++errors_received_;
    }
}

std::string SoakClient::camera_message(double now) {
    orbit_ += std::uniform_real_distribution<float>(-0.08f, 0.08f)(rng_);
    const glm::vec3 eye = scene_.center + scene_.radius * glm::vec3(0.9f * std::sin(orbit_), 0.15f, 0.9f * std::cos(orbit_));
    const CameraPose pose = pose_looking_at(now, eye, scene_.center, 0.87f, 16.0f / 9.0f);
    proto::CameraMsg m;
    m.position = glm::dvec3(pose.position);
    m.orientation = glm::dquat(pose.orientation);
    m.fov_y_deg = 50.0;
    m.aspect = 16.0 / 9.0;
    m.time = now - born_ + 1.0;
    m.frame_interval = 0.25;
    return proto::to_json(m);
}

void SoakClient::act(double now) {
    if (now < next_action_ || !hello_) return;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    switch (behaviour_) {
    case SoakBehaviour::Reader:
    case SoakBehaviour::SlowReader:
        send_text(camera_message(now));
        if (u(rng_) < 0.1) send_text(R"({"type":"ping","v":1,"id":1,"time":)" + std::to_string(now) + "}");
        next_action_ = now + 0.2 + 0.8 * u(rng_);
        break;
    case SoakBehaviour::Editor: {
        const double intensity = base_intensity_ * (0.7 + 0.6 * u(rng_));
        send_text(R"({"type":"light","token":")" + scene_.token + R"(","op":"change","index":0,"intensity":)" +
                  std::to_string(intensity) + "}");
        send_text(camera_message(now));
        next_action_ = now + 2.0 + 2.0 * u(rng_);
        break;
    }
    case SoakBehaviour::Stalled:
        next_action_ = 1e30;   // sends and reads nothing
        break;
    case SoakBehaviour::Garbage: {
        static const char* const kGarbage[] = {
            "this is not json", R"({"type":"camera","position":[1,2]})", R"({"type":"teleport"})",
            R"({"type":"camera","v":7})", "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
            R"({"type":"light","token":"x"})", R"({"type":"camera","position":[1e999,0,0]})"};
        send_text(kGarbage[rng_() % (sizeof(kGarbage) / sizeof(kGarbage[0]))]);
        next_action_ = now + 0.05;
        break;
    }
    case SoakBehaviour::WrongToken:
        send_text(R"({"type":"light","token":"not-the-token","op":"change","index":0,"intensity":1})");
        next_action_ = now + 0.05;
        break;
    case SoakBehaviour::Oversized: {
        const std::string big(scene_.max_message_bytes + 1 + rng_() % 4096, 'x');
        send_text(R"({"type":"ping","pad":")" + big + "\"}");
        next_action_ = 1e30;
        break;
    }
    case SoakBehaviour::Binary: {
        const std::uint8_t bytes[] = {0x4c, 0x43, 0x46, 0x31, 1, 2, 3};
        send_message(2, bytes, sizeof(bytes));
        next_action_ = 1e30;
        break;
    }
    case SoakBehaviour::Vanisher: {
        // Half a text frame (16-bit length promised, 3 bytes sent), then gone.
        const std::uint8_t partial[] = {0x81, 0xfe, 0x10, 0x00, 0x12, 0x34};
        tx_.insert(tx_.end(), partial, partial + sizeof(partial));
        flush();
        vanished_ = left_ = true;
        close_socket();
        break;
    }
    }
}

void SoakClient::pump(double now) {
    if (fd_ < 0) return;
    flush();
    switch (behaviour_) {
    case SoakBehaviour::Stalled:
        if (!hello_) read_available(1 << 20);   // the upgrade and hello, then nothing more
        else return;
        break;
    case SoakBehaviour::SlowReader:
        // About 40 KB/s: it falls behind whenever the lightmap changes much.
        if (now < next_read_) break;
        next_read_ = now + 0.1;
        read_available(4096);
        break;
    default:
        read_available(1 << 20);
    }
    parse_frames(now);
    if (fd_ >= 0) act(now);
}

void SoakClient::leave(double) {
    if (fd_ < 0) return;
    left_ = true;
    if (rng_() % 2 == 0) {   // a polite goodbye, else the socket just goes away
        const std::uint8_t code[2] = {0x03, 0xe8};   // 1000
        send_message(8, code, sizeof(code));
    }
    close_socket();
}

}  // namespace lc
