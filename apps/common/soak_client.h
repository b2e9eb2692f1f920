// One virtual client of `lightcast bench soak`: a non-blocking RFC 6455 client
// over a real 127.0.0.1 socket with a behaviour, well-behaved (it reads and
// moves its camera, maybe edits lights) or not (it reads slowly or never,
// sends garbage, oversized or binary messages, edits without the token, or
// vanishes mid-message). It records what it saw so the soak can check the
// server's answers: frames and their gaps after a change, the close code.
#pragma once

#include "gi/dead_reckoning.h"

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace lc {

enum class SoakBehaviour { Reader, Editor, SlowReader, Stalled, Garbage, Oversized, Binary, WrongToken, Vanisher };
const char* to_string(SoakBehaviour b);
// The close code the server owes this behaviour (0: it stays open until it leaves).
int expected_close_code(SoakBehaviour b);
// Reads every frame promptly: the clients the delivery targets apply to.
inline bool reads_promptly(SoakBehaviour b) { return b == SoakBehaviour::Reader || b == SoakBehaviour::Editor; }

struct SoakScene {
    glm::vec3 center{0.0f};
    float radius = 1.0f;
    std::string token;                // the server's light-edit token
    std::size_t max_message_bytes = 65536;
};

class SoakClient {
public:
    SoakClient(int port, SoakBehaviour behaviour, const SoakScene& scene, double now, double lifetime_s,
               std::uint32_t seed);
    ~SoakClient();
    SoakClient(const SoakClient&) = delete;
    SoakClient& operator=(const SoakClient&) = delete;

    // Reads what the behaviour reads, handles messages, sends what is due.
    void pump(double now);
    // Its lifetime is over: a close frame (1000) or an abrupt disconnect.
    void leave(double now);
    bool open() const { return fd_ >= 0; }
    bool due_to_leave(double now) const { return now >= leave_at_; }
    int fd() const { return fd_; }

    SoakBehaviour behaviour() const { return behaviour_; }
    std::uint64_t client_id() const { return client_id_; }   // from hello; 0 before it
    std::uint64_t frames() const { return frames_; }
    int close_code() const { return close_code_; }            // received from the server, 0 if none
    bool closed_by_server() const { return closed_by_server_; }
    bool left() const { return left_; }
    // How the connection ended when no close frame came: "EOF", the recv error, or "" (it left).
    const std::string& end() const { return end_; }
    double max_change_gap_s() const { return max_change_gap_s_; }   // a change (lights list) to the next frame
    int changes() const { return changes_; }
    int late_changes() const { return late_changes_; }        // gaps over 2 s
    double first_frame_s() const { return first_frame_s_; }   // hello to the first frame; -1: none yet
    int errors_received() const { return errors_received_; }
    int corrupt_frames() const { return corrupt_frames_; }    // unparsable or out of order
    int stats_violations() const { return stats_violations_; }   // frames the server counted as sent but we lack
    std::uint64_t server_frames_sent() const { return server_frames_sent_; }   // last stats.frames_sent
    std::uint64_t frames_at_last_stats() const { return frames_at_last_stats_; }
    // A change it saw has waited over 2 s for a frame (and it left meanwhile).
    bool change_overdue(double now) const { return change_time_ >= 0.0 && now - change_time_ > 2.0; }
    // It had hello over 2 s ago and still no frame.
    bool first_frame_overdue(double now) const { return hello_ && frames_ == 0 && now - hello_time_ > 2.0; }

private:
    void on_message(int opcode, const std::vector<std::uint8_t>& data, double now);
    void on_text(const std::string& text, double now);
    void act(double now);
    void send_message(int opcode, const void* data, std::size_t size, bool fin = true);
    void send_text(const std::string& text) { send_message(1, text.data(), text.size()); }
    void flush();
    void read_available(std::size_t budget);
    void parse_frames(double now);
    void close_socket();
    std::string camera_message(double now);

    SoakBehaviour behaviour_;
    SoakScene scene_;
    std::mt19937 rng_;
    int fd_ = -1;
    bool upgraded_ = false, hello_ = false, left_ = false, closed_by_server_ = false, vanished_ = false;
    double born_ = 0.0, leave_at_ = 0.0, next_action_ = 0.0, next_read_ = 0.0, hello_time_ = 0.0;
    std::vector<std::uint8_t> rx_, tx_, partial_;
    int partial_opcode_ = 0;
    std::uint64_t client_id_ = 0, frames_ = 0;
    int close_code_ = 0;
    std::string end_;
    int lights_messages_ = 0;
    float base_intensity_ = 1.0f;
    double change_time_ = -1.0, max_change_gap_s_ = 0.0, first_frame_s_ = -1.0;
    int changes_ = 0, late_changes_ = 0, errors_received_ = 0, corrupt_frames_ = 0, stats_violations_ = 0;
    std::int64_t last_frame_number_ = -1;
    std::uint64_t server_frames_sent_ = 0, frames_at_last_stats_ = 0;
    float orbit_ = 0.0f;
};

}  // namespace lc
