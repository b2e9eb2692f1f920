// A small blocking WebSocket client (RFC 6455) over a real TCP socket, for
// the server's end-to-end tests and benchmarks: it can also send what a
// well-behaved client never would (garbage, truncated frames, oversized
// messages). The caller's `pump` runs the (single-threaded) server meanwhile.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace lc {

struct WsMessage {
    int opcode = 0;                 // 1 text, 2 binary, 8 close
    std::vector<std::uint8_t> data;
    std::string text() const { return std::string(data.begin(), data.end()); }
    int close_code() const { return data.size() >= 2 ? (data[0] << 8) | data[1] : 0; }
};

inline int connect_tcp(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
        ::close(fd);
        throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
    }
    return fd;
}

// One HTTP GET; returns the status code and the body. `pump` runs the server
// meanwhile (tests drive a single-threaded server).
template <class Pump>
std::pair<int, std::string> http_get(int port, const std::string& path, Pump pump, int timeout_ms = 5000,
                                     const std::string& extra_headers = "", std::string* headers = nullptr) {
    const int fd = connect_tcp(port);
    const std::string req =
        "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra_headers + "\r\n";
    ::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    std::string response;
    char buf[65536];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
        pump();
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 5) <= 0) continue;
        const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
        if (n <= 0) break;
        response.append(buf, n);
        const auto header_end = response.find("\r\n\r\n");
        if (header_end != std::string::npos) {
            const auto cl = response.find("content-length:");
            const auto cl2 = response.find("Content-Length:");
            const auto at = cl != std::string::npos ? cl : cl2;
            if (at != std::string::npos && at < header_end) {
                const std::size_t length = std::stoul(response.substr(at + 15));
                if (response.size() >= header_end + 4 + length) break;
            }
        }
    }
    ::close(fd);
    if (response.size() < 12) return {0, ""};
    const int status = std::stoi(response.substr(9, 3));
    const auto body = response.find("\r\n\r\n");
    if (headers) *headers = response.substr(0, body);   // the status line and headers, as sent
    return {status, body == std::string::npos ? "" : response.substr(body + 4)};
}

class WsClient {
public:
    // Connects and upgrades; `pump` is called while waiting (the test drives
    // the server loop). `extra_headers`: whole lines, e.g. "Origin: https://a.b\r\n".
    template <class Pump>
    WsClient(int port, Pump pump, const std::string& protocol = "lightcast.v1", const std::string& extra_headers = "")
        : fd_(connect_tcp(port)) {
        const std::string req = "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                                "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                                "Sec-WebSocket-Protocol: " + protocol + "\r\n" + extra_headers + "\r\n";
        send_raw(req.data(), req.size());
        std::string head;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (head.find("\r\n\r\n") == std::string::npos) {
            if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("no WebSocket upgrade response");
            pump();
            fill(20);
            head.assign(rx_.begin(), rx_.end());
        }
        const auto end = head.find("\r\n\r\n") + 4;
        if (head.compare(0, 12, "HTTP/1.1 101") != 0) throw std::runtime_error("upgrade refused: " + head.substr(0, 40));
        rx_.erase(rx_.begin(), rx_.begin() + end);
    }
    ~WsClient() { if (fd_ >= 0) ::close(fd_); }
    WsClient(const WsClient&) = delete;
    WsClient& operator=(const WsClient&) = delete;

    void send_text(const std::string& text) { send_frame(1, text.data(), text.size()); }
    void send_frame(int opcode, const void* data, std::size_t size, bool fin = true) {
        std::vector<std::uint8_t> f;
        f.push_back(static_cast<std::uint8_t>((fin ? 0x80 : 0) | opcode));
        if (size < 126) f.push_back(static_cast<std::uint8_t>(0x80 | size));
        else if (size < 65536) { f.push_back(0x80 | 126); f.push_back(size >> 8); f.push_back(size & 0xff); }
        else { f.push_back(0x80 | 127); for (int i = 7; i >= 0; --i) f.push_back((std::uint64_t(size) >> (8 * i)) & 0xff); }
        const std::uint8_t mask[4] = {0x12, 0x34, 0x56, 0x78};
        f.insert(f.end(), mask, mask + 4);
        const auto* p = static_cast<const std::uint8_t*>(data);
        for (std::size_t i = 0; i < size; ++i) f.push_back(p[i] ^ mask[i % 4]);
        send_raw(f.data(), f.size());
    }
    void send_raw(const void* data, std::size_t size) {
        const auto* p = static_cast<const char*>(data);
        while (size > 0) {
            const ssize_t n = ::send(fd_, p, size, MSG_NOSIGNAL);
            if (n <= 0) return;   // the server may already have closed: that is what some tests want
            p += n;
            size -= static_cast<std::size_t>(n);
        }
    }

    // Waits for the next whole message, pumping the server meanwhile.
    template <class Pump>
    std::optional<WsMessage> receive(Pump pump, int timeout_ms = 5000) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
        while (true) {
            if (auto m = parse()) return m;
            if (closed_ || std::chrono::steady_clock::now() > deadline) return std::nullopt;
            pump();
            fill(5);
        }
    }
    bool closed() const { return closed_; }
    void close_socket() { ::close(fd_); fd_ = -1; closed_ = true; }

private:
    void fill(int timeout_ms) {
        if (fd_ < 0) return;
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, timeout_ms) <= 0) return;
        std::uint8_t buf[65536];
        const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
        if (n <= 0) { closed_ = true; return; }
        rx_.insert(rx_.end(), buf, buf + n);
    }
    std::optional<WsMessage> parse() {
        if (rx_.size() < 2) return std::nullopt;
        std::size_t at = 2;
        std::uint64_t len = rx_[1] & 0x7f;
        if (len == 126) { if (rx_.size() < 4) return std::nullopt; len = (rx_[2] << 8) | rx_[3]; at = 4; }
        else if (len == 127) {
            if (rx_.size() < 10) return std::nullopt;
            len = 0;
            for (int i = 0; i < 8; ++i) len = (len << 8) | rx_[2 + i];
            at = 10;
        }
        if (rx_.size() < at + len) return std::nullopt;
        const int opcode = rx_[0] & 0x0f;
        const bool fin = rx_[0] & 0x80;
        partial_.insert(partial_.end(), rx_.begin() + at, rx_.begin() + at + len);
        if (opcode != 0) partial_opcode_ = opcode;
        rx_.erase(rx_.begin(), rx_.begin() + at + len);
        if (!fin) return parse();
        WsMessage m{partial_opcode_, std::move(partial_)};
        partial_.clear();
        return m;
    }

    int fd_ = -1;
    bool closed_ = false;
    std::vector<std::uint8_t> rx_, partial_;
    int partial_opcode_ = 0;
};

}  // namespace lc
