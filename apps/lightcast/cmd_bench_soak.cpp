// lightcast bench soak: a real `lightcast serve` process under churn. Virtual
// clients (apps/common/soak_client.h) join and leave at random; some read
// slowly or stop reading, some send garbage, oversized or binary messages,
// some edit lights with and without the token, all move cameras. Samples the
// server's RSS and frame time, checks every answer the server owes (frames
// after each change, the right close code and one log line per misbehaving
// client), then stops it with SIGTERM and checks every client got 1001 and
// the exit status is 0 (docs/reliability.md).
#include "apps/common/cli_args.h"
#include "apps/common/scene_setup.h"
#include "apps/common/soak_client.h"
#include "apps/common/svg_plot.h"
#include "engine/log.h"
#include "engine/scene_loader.h"
#include "streaming/ws_client.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <regex>

namespace lc {
namespace {

// The server as a child process; its stdout and stderr arrive through one pipe.
class ServerProcess {
public:
    explicit ServerProcess(const std::vector<std::string>& args) {
        int fds[2];
        if (::pipe(fds) != 0) throw std::runtime_error("soak: pipe failed");
        pid_ = ::fork();
        if (pid_ < 0) throw std::runtime_error("soak: fork failed");
        if (pid_ == 0) {
            ::dup2(fds[1], 1);
            ::dup2(fds[1], 2);
            ::close(fds[0]);
            ::close(fds[1]);
            std::vector<char*> argv;
            for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
            argv.push_back(nullptr);
            ::execv("/proc/self/exe", argv.data());
            std::perror("soak: exec");
            ::_exit(127);
        }
        ::close(fds[1]);
        out_ = fds[0];
        ::fcntl(out_, F_SETFL, ::fcntl(out_, F_GETFL) | O_NONBLOCK);
    }
    ~ServerProcess() {
        if (running()) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
        if (out_ >= 0) ::close(out_);
    }
    // Reads what the server printed; returns the new complete lines.
    std::vector<std::string> read_lines() {
        char buf[8192];
        ssize_t n;
        while (out_ >= 0 && (n = ::read(out_, buf, sizeof(buf))) > 0) pending_.append(buf, static_cast<std::size_t>(n));
        std::vector<std::string> lines;
        for (std::size_t nl; (nl = pending_.find('\n')) != std::string::npos;) {
            lines.push_back(pending_.substr(0, nl));
            pending_.erase(0, nl + 1);
        }
        return lines;
    }
    bool running() {
        if (exited_) return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            exited_ = true;
            status_ = status;
        }
        return !exited_;
    }
    // Waits for the exit; returns the exit code, or 128 + signal.
    int wait(double timeout_s) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
        while (running() && std::chrono::steady_clock::now() < until) ::usleep(10000);
        if (running()) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, &status_, 0);
            exited_ = true;
        }
        return exit_code();
    }
    int exit_code() const { return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_); }
    pid_t pid() const { return pid_; }
    double rss_mib() const {
        std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
        std::string line;
        while (std::getline(in, line))
            if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
        return 0.0;
    }

private:
    pid_t pid_ = -1;
    int out_ = -1;
    std::string pending_;
    bool exited_ = false;
    int status_ = 0;
};

SoakBehaviour pick_behaviour(std::mt19937& rng) {
    // Most clients behave; every kind of misbehaviour shows up every few seconds.
    static const std::pair<SoakBehaviour, int> kWeights[] = {
        {SoakBehaviour::Reader, 40},    {SoakBehaviour::Editor, 8},  {SoakBehaviour::SlowReader, 10},
        {SoakBehaviour::Stalled, 8},    {SoakBehaviour::Garbage, 8}, {SoakBehaviour::Oversized, 6},
        {SoakBehaviour::Binary, 6},     {SoakBehaviour::WrongToken, 7}, {SoakBehaviour::Vanisher, 7}};
    int total = 0;
    for (const auto& [b, w] : kWeights) total += w;
    int r = static_cast<int>(rng() % static_cast<unsigned>(total));
    for (const auto& [b, w] : kWeights)
        if ((r -= w) < 0) return b;
    return SoakBehaviour::Reader;
}

struct KindTotals {
    int sessions = 0, right_close = 0, wrong_close = 0, frames_sessions = 0;
    std::uint64_t frames = 0;
    std::map<int, int> close_codes;
};

}  // namespace

int run_bench_soak(int argc, char** argv) {
    ArgParser args("lightcast bench soak [options] --out DIR",
                   "Soaks a real `lightcast serve` (a child process on 127.0.0.1) with churning clients: they\n"
                   "join and leave at random; some read slowly or stop reading, send garbage, oversized or\n"
                   "binary messages, edit lights with or without the token, or vanish mid-message; all move\n"
                   "cameras. Samples the server's RSS and frame time each second, checks that every\n"
                   "promptly reading client gets a frame within 2 s of each light change, that each\n"
                   "misbehaving client is closed with its code and logged once, then sends SIGTERM and checks\n"
                   "the close frames (1001) and exit status 0. Writes DIR/results.json, DIR/server.log and\n"
                   "the plots DIR/soak_rss.svg and DIR/soak_frame_ms.svg. Exits 1 when a check fails.");
    add_scene_options(args);
    args.option("--clients", "N", "concurrent clients", "64")
        .option("--minutes", "M", "how long to soak (fractions allowed)", "20")
        .option("--lightmap", "N", "the server's lightmap size", "128")
        .option("--voxels", "V", "the server's voxel grid", "64")
        .option("--fps", "F", "the server's frame rate", "30")
        .option("--lifetime", "MIN,MAX", "seconds a client stays", "2,30")
        .option("--warmup", "S", "seconds before the RSS baseline is taken (default: a tenth of the run, 5-120 s)")
        .flag("--per-client-streams", "each client its own stream (default: --shared-stream; per-client\n"
              "streams cost one encode per client and frame, docs/server.md)")
        .option("--seed", "N", "random seed", "1")
        .option("--out", "DIR", "output folder");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::filesystem::path out = args.require("--out");
    const int clients = parse_int("--clients", args.require("--clients"), 1, 1000);
    const double minutes = parse_float("--minutes", args.require("--minutes"));
    if (!(minutes > 0.0 && minutes <= 24 * 60)) throw UsageError("--minutes must be in (0, 1440]");
    const double duration = minutes * 60.0;
    const std::string lifetime = args.require("--lifetime");
    const auto comma = lifetime.find(',');
    if (comma == std::string::npos) throw UsageError("--lifetime " + lifetime + ": expected MIN,MAX");
    const double life_min = parse_float("--lifetime", lifetime.substr(0, comma));
    const double life_max = parse_float("--lifetime", lifetime.substr(comma + 1));
    if (!(life_min > 0.0 && life_max >= life_min)) throw UsageError("--lifetime: expected 0 < MIN <= MAX");
    const double warmup = args.get("--warmup") ? parse_float("--warmup", *args.get("--warmup"))
                                               : std::clamp(duration * 0.1, 5.0, 120.0);
    const auto seed = static_cast<std::uint32_t>(parse_int("--seed", args.require("--seed"), 0, 1 << 30));
    std::filesystem::create_directories(out);

    // Where the cameras look: the scene's bounds (loaded here without GL).
    const std::string scene_spec = args.require("--scene");
    const Scene scene = load_scene(scene_spec);
    SoakScene soak_scene;
    soak_scene.center = scene.bounds().center();
    soak_scene.radius = std::max(scene.bounds().radius(), 1e-3f);
    soak_scene.token = "soak-token";
    soak_scene.max_message_bytes = 16384;

    std::vector<std::string> server_args = {"lightcast", "serve", "--scene", scene_spec, "--port", "0",
                                            "--lightmap", args.require("--lightmap"), "--voxels", args.require("--voxels"),
                                            "--fps", args.require("--fps"), "--token", soak_scene.token,
                                            "--max-clients", std::to_string(clients + 8), "--max-message-bytes",
                                            std::to_string(soak_scene.max_message_bytes)};
    if (!args.has("--per-client-streams")) server_args.push_back("--shared-stream");
    for (const std::string& light : args.all("--light")) server_args.insert(server_args.end(), {"--light", light});
    if (args.has("--no-default-light")) server_args.push_back("--no-default-light");
    std::printf("soak: starting `%s` ...\n", [&] {
        std::string s;
        for (const auto& a : server_args) s += (s.empty() ? "" : " ") + a;
        return s;
    }().c_str());
    std::fflush(stdout);

    ServerProcess server(server_args);
    std::ofstream log(out / "server.log");
    std::map<std::uint64_t, std::vector<int>> logged_closes;   // client id -> close codes in the server's log
    const std::regex close_line(R"(client (\d+) \(.*\): closing with (\d+))");
    const auto read_log = [&] {
        for (const std::string& line : server.read_lines()) {
            log << line << '\n';
            std::smatch m;
            if (std::regex_search(line, m, close_line))
                logged_closes[std::stoull(m[1])].push_back(std::stoi(m[2]));
        }
    };
    int port = 0;
    {
        const std::regex serving(R"(serving .* on http://[0-9.]+:(\d+)/)");
        const auto until = std::chrono::steady_clock::now() + std::chrono::minutes(10);
        std::string seen;
        while (!port) {
            if (!server.running()) throw std::runtime_error("soak: the server exited with " +
                                                            std::to_string(server.exit_code()) + " before serving (see " +
                                                            (out / "server.log").string() + ")");
            if (std::chrono::steady_clock::now() > until) throw std::runtime_error("soak: the server did not start in 10 min");
            for (const std::string& line : server.read_lines()) {
                log << line << '\n';
                std::smatch m;
                if (std::regex_search(line, m, serving)) port = std::stoi(m[1]);
            }
            ::usleep(20000);
        }
    }
    std::printf("soak: server pid %d on port %d; %d clients for %.1f min\n", server.pid(), port, clients, minutes);
    std::fflush(stdout);

    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> life(life_min, life_max);
    const auto start = std::chrono::steady_clock::now();
    const auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    std::vector<std::unique_ptr<SoakClient>> live;
    std::map<SoakBehaviour, KindTotals> kinds;
    int wrong_logs = 0, missing_logs = 0, stats_violations = 0, corrupt_frames = 0, good_client_errors = 0;
    int late_changes = 0, changes = 0, unanswered_changes = 0, connect_failures = 0, no_first_frame = 0;
    double max_change_gap = 0.0, max_first_frame = 0.0;
    std::uint64_t prompt_frames = 0, prompt_server_frames = 0;
    std::vector<std::string> wrong_close_details;
    const auto retire = [&](SoakClient& c, double t) {
        KindTotals& k = kinds[c.behaviour()];
        ++k.sessions;
        k.frames += c.frames();
        ++k.close_codes[c.close_code()];
        const int expected = expected_close_code(c.behaviour());
        // Misbehaving clients must have been closed with their code before they left.
        if (expected) {
            if (c.close_code() == expected) ++k.right_close;
            else {
                ++k.wrong_close;
                if (wrong_close_details.size() < 20)
                    wrong_close_details.push_back(cat(to_string(c.behaviour()), " client ", c.client_id(), ": close ",
                                                      c.close_code(), ", expected ", expected,
                                                      c.end().empty() ? " (still open when it left)" : " (" + c.end() + ")"));
            }
        } else if (c.closed_by_server() && !c.left()) {
            ++k.wrong_close;   // the server closed a client that did nothing wrong
            if (wrong_close_details.size() < 20)
                wrong_close_details.push_back(cat(to_string(c.behaviour()), " client ", c.client_id(), ": closed by the server with ",
                                                  c.close_code()));
        }
        stats_violations += c.stats_violations();
        corrupt_frames += c.corrupt_frames();
        if (reads_promptly(c.behaviour())) {
            good_client_errors += c.errors_received();
            changes += c.changes();
            late_changes += c.late_changes();
            unanswered_changes += c.change_overdue(t);
            max_change_gap = std::max(max_change_gap, c.max_change_gap_s());
            prompt_frames += c.frames_at_last_stats();
            prompt_server_frames += c.server_frames_sent();
            if (c.first_frame_s() >= 0.0) max_first_frame = std::max(max_first_frame, c.first_frame_s());
            no_first_frame += c.first_frame_overdue(t);
        }
    };
    std::vector<std::pair<std::uint64_t, SoakBehaviour>> retired_ids;   // checked against the log at the end

    struct Sample {
        double t, rss_mib, frame_ms, frame_ms_max;
        int clients;
    };
    std::vector<Sample> samples;
    double next_sample = 0.0, next_report = 30.0;
    int crashed = 0;
    while (now_s() < duration) {
        const double t = now_s();
        if (!server.running()) {
            crashed = 1;
            break;
        }
        // Churn: clients whose time is up leave; new ones take their place.
        for (auto& c : live)
            if (c->open() && c->due_to_leave(t)) c->leave(t);
        for (auto it = live.begin(); it != live.end();) {
            if (!(*it)->open()) {
                retired_ids.emplace_back((*it)->client_id(), (*it)->behaviour());
                retire(**it, t);
                it = live.erase(it);
            } else {
                ++it;
            }
        }
        while (static_cast<int>(live.size()) < clients) {
            const SoakBehaviour b = pick_behaviour(rng);
            // A misbehaving client waits up to 15 s for the server's answer.
            const double lifetime = expected_close_code(b) ? 15.0 : life(rng);
            try {
                live.push_back(std::make_unique<SoakClient>(port, b, soak_scene, t, lifetime, rng()));
            } catch (const std::exception&) {
                ++connect_failures;
                break;
            }
        }
        std::vector<pollfd> fds;
        for (auto& c : live)
            if (c->open()) fds.push_back({c->fd(), POLLIN, 0});
        ::poll(fds.data(), fds.size(), 5);
        for (auto& c : live) c->pump(now_s());
        read_log();
        if (t >= next_sample) {
            next_sample = t + 1.0;
            Sample s{t, server.rss_mib(), 0.0, 0.0, 0};
            const auto [code, body] = http_get(port, "/status", [] {}, 3000);
            if (code == 200) {
                const auto status = nlohmann::json::parse(body, nullptr, false);
                if (!status.is_discarded()) {
                    s.frame_ms = status.value("frame_ms", 0.0);
                    s.frame_ms_max = status.value("frame_ms_max64", 0.0);
                    s.clients = status.value("clients", 0);
                }
            }
            samples.push_back(s);
        }
        if (t >= next_report) {
            next_report += 30.0;
            std::printf("soak: %.0f s, %d clients, RSS %.1f MiB, frame %.1f ms (max of the last 64: %.1f)\n", t,
                        samples.back().clients, samples.back().rss_mib, samples.back().frame_ms, samples.back().frame_ms_max);
            std::fflush(stdout);
        }
    }

    // SIGTERM: every open client must get a close frame (1001), the server exit 0.
    int open_at_stop = 0, got_1001 = 0, sigterm_exit = -1;
    if (!crashed) {
        std::vector<SoakClient*> waiting;
        // Only clients past hello have a WebSocket to close: one still in its
        // handshake is just refused when the server exits.
        for (auto& c : live)
            if (c->open() && reads_promptly(c->behaviour()) && c->client_id()) waiting.push_back(c.get());
        open_at_stop = static_cast<int>(waiting.size());
        ::kill(server.pid(), SIGTERM);
        const double until = now_s() + 10.0;
        while (now_s() < until) {
            for (auto& c : live) c->pump(now_s());
            read_log();
            if (std::none_of(waiting.begin(), waiting.end(), [](SoakClient* c) { return c->open(); })) break;
            ::usleep(5000);
        }
        for (SoakClient* c : waiting) got_1001 += c->close_code() == 1001;
        sigterm_exit = server.wait(10.0);
        read_log();
    }
    for (auto& c : live) {
        // Whoever is left was cut by the shutdown: only the delivery counts.
        if (reads_promptly(c->behaviour())) {
            prompt_frames += c->frames_at_last_stats();
            prompt_server_frames += c->server_frames_sent();
            changes += c->changes();
            late_changes += c->late_changes();
            max_change_gap = std::max(max_change_gap, c->max_change_gap_s());
        }
        stats_violations += c->stats_violations();
        corrupt_frames += c->corrupt_frames();
    }
    // One log line per misbehaving client, with its code; none for the others.
    for (const auto& [id, behaviour] : retired_ids) {
        if (!id) continue;
        const auto it = logged_closes.find(id);
        const int expected = expected_close_code(behaviour);
        if (expected) {
            if (it == logged_closes.end()) ++missing_logs;
            else if (it->second.size() != 1 || it->second[0] != expected) ++wrong_logs;
        } else if (it != logged_closes.end()) {
            ++wrong_logs;
        }
    }

    // RSS after the warm-up: the spread of the samples relative to the first.
    double rss_base = 0.0, rss_min = 1e30, rss_max = 0.0, frame_max = 0.0;
    for (const Sample& s : samples) {
        frame_max = std::max(frame_max, s.frame_ms_max);
        if (s.t < warmup) continue;
        if (rss_base == 0.0) rss_base = s.rss_mib;
        rss_min = std::min(rss_min, s.rss_mib);
        rss_max = std::max(rss_max, s.rss_mib);
    }
    const double rss_growth = rss_base > 0.0 ? rss_max / rss_base - 1.0 : 0.0;
    int wrong_closes = 0, sessions = 0;
    nlohmann::json by_kind = nlohmann::json::object();
    for (const auto& [b, k] : kinds) {
        wrong_closes += k.wrong_close;
        sessions += k.sessions;
        nlohmann::json codes = nlohmann::json::object();
        for (const auto& [code, n] : k.close_codes) codes[std::to_string(code)] = n;
        by_kind[to_string(b)] = {{"sessions", k.sessions}, {"frames", k.frames}, {"expected_close", expected_close_code(b)},
                                 {"right_close", k.right_close}, {"wrong_close", k.wrong_close}, {"close_codes", codes}};
    }
    nlohmann::json jsamples = nlohmann::json::array();
    for (const Sample& s : samples)
        jsamples.push_back({{"t_s", s.t}, {"rss_mib", s.rss_mib}, {"frame_ms", s.frame_ms},
                            {"frame_ms_max64", s.frame_ms_max}, {"clients", s.clients}});
    const bool rss_ok = rss_growth <= 0.10;
    const bool delivery_ok = late_changes == 0 && unanswered_changes == 0 && no_first_frame == 0;
    const bool hard_ok = !crashed && wrong_closes == 0 && wrong_logs == 0 && missing_logs == 0 && corrupt_frames == 0 &&
                         stats_violations == 0 && good_client_errors == 0 && sigterm_exit == 0 && got_1001 == open_at_stop &&
                         connect_failures == 0;
    nlohmann::json results = {
        {"command", "lightcast bench soak"},
        {"scene", scene_spec},
        {"clients", clients},
        {"minutes", minutes},
        {"lightmap", std::stoi(args.require("--lightmap"))},
        {"stream", args.has("--per-client-streams") ? "per-client" : "shared"},
        {"sessions", sessions},
        {"by_behaviour", by_kind},
        {"crashes", crashed},
        {"connect_failures", connect_failures},
        {"wrong_close_codes", wrong_closes},
        {"wrong_close_details", wrong_close_details},
        {"log_lines_wrong", wrong_logs},
        {"log_lines_missing", missing_logs},
        {"corrupt_frames", corrupt_frames},
        {"stats_violations", stats_violations},
        {"errors_to_good_clients", good_client_errors},
        {"light_changes_seen", changes},
        {"changes_over_2s", late_changes},
        {"changes_unanswered_over_2s", unanswered_changes},
        {"max_change_to_frame_s", max_change_gap},
        {"max_join_to_first_frame_s", max_first_frame},
        {"joins_without_a_frame_in_2s", no_first_frame},
        {"prompt_clients_frames_received", prompt_frames},
        {"prompt_clients_frames_sent", prompt_server_frames},
        {"warmup_s", warmup},
        {"rss_after_warmup_mib", {{"first", rss_base}, {"min", rss_min < 1e29 ? rss_min : 0.0}, {"max", rss_max}}},
        {"rss_growth", rss_growth},
        {"max_frame_ms", frame_max},
        {"sigterm", {{"exit_code", sigterm_exit}, {"open_clients", open_at_stop}, {"got_1001", got_1001}}},
        {"targets", {{"rss_flat_within_10_percent", rss_ok}, {"frame_within_2s_of_each_change", delivery_ok},
                     {"checks", hard_ok}}},
        {"samples", jsamples}};
    std::ofstream(out / "results.json") << results.dump(2) << '\n';

    LinePlot rss{"Server RSS during the soak", "time (s)", "RSS (MiB)", {}};
    LinePlot frames{"Server frame time during the soak", "time (s)", "frame time (ms)", {}};
    Series rss_series{"RSS", {}, {}, "#1f77b4"}, frame_series{"frame (max of the last 64)", {}, {}, "#d62728"},
        last_series{"frame (last)", {}, {}, "#7f7f7f", true};
    for (const Sample& s : samples) {
        rss_series.x.push_back(s.t);
        rss_series.y.push_back(s.rss_mib);
        frame_series.x.push_back(s.t);
        frame_series.y.push_back(s.frame_ms_max);
        last_series.x.push_back(s.t);
        last_series.y.push_back(s.frame_ms);
    }
    rss.series.push_back(rss_series);
    frames.series = {frame_series, last_series};
    write_line_plot(rss, out / "soak_rss.svg");
    write_line_plot(frames, out / "soak_frame_ms.svg");

    std::printf("soak: %d client sessions in %.1f min (%d concurrent), %d crashes\n", sessions, minutes, clients, crashed);
    for (const auto& [b, k] : kinds)
        std::printf("  %-12s %4d sessions, %7llu frames, closed right %d, wrong %d\n", to_string(b), k.sessions,
                    static_cast<unsigned long long>(k.frames), k.right_close, k.wrong_close);
    for (const std::string& d : wrong_close_details) std::printf("  wrong close: %s\n", d.c_str());
    std::printf("  RSS after %.0f s warm-up: %.1f -> max %.1f MiB (growth %.1f %%)%s\n", warmup, rss_base, rss_max,
                100.0 * rss_growth, rss_ok ? "" : "  [target <= 10 %]");
    std::printf("  light changes seen by prompt readers: %d, max change-to-frame %.2f s, %d over 2 s, %d left unanswered "
                "over 2 s; max join-to-frame %.2f s, %d joins without a frame in 2 s%s\n",
                changes, max_change_gap, late_changes, unanswered_changes, max_first_frame, no_first_frame,
                delivery_ok ? "" : "  [target: none over 2 s]");
    std::printf("  prompt readers: %llu frames received of %llu the server reported sent; %d stats violations, %d corrupt frames, "
                "%d errors to good clients\n",
                static_cast<unsigned long long>(prompt_frames), static_cast<unsigned long long>(prompt_server_frames),
                stats_violations, corrupt_frames, good_client_errors);
    std::printf("  %d wrong close codes, %d wrong and %d missing log lines, %d connect failures, max frame %.1f ms\n",
                wrong_closes, wrong_logs, missing_logs, connect_failures, frame_max);
    std::printf("  SIGTERM: exit %d, %d of %d open clients got 1001\n", sigterm_exit, got_1001, open_at_stop);
    std::printf("soak: %s; wrote %s\n", hard_ok ? "all checks passed" : "CHECKS FAILED", (out / "results.json").c_str());
    return hard_ok ? 0 : 1;
}

}  // namespace lc
