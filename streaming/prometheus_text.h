// The Prometheus text exposition format (version 0.0.4), what a server's
// /metrics answers: counters, gauges and cumulative histograms, each with its
// # HELP and # TYPE lines. Pure code (no sockets), so it is tested directly.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lc {

// Counts of observations at or below each upper bound (ascending), plus the
// sum and count; +Inf is implicit. Non-finite observations are dropped.
class Histogram {
public:
    explicit Histogram(std::vector<double> upper_bounds);
    void observe(double value);
    const std::vector<double>& upper_bounds() const { return bounds_; }
    // Observations <= upper_bounds()[i] (cumulative, as Prometheus wants).
    std::uint64_t cumulative(std::size_t i) const;
    std::uint64_t count() const { return count_; }
    double sum() const { return sum_; }

private:
    std::vector<double> bounds_;
    std::vector<std::uint64_t> per_bucket_;   // not cumulative
    std::uint64_t count_ = 0;
    double sum_ = 0.0;
};

using Labels = std::vector<std::pair<std::string, std::string>>;

class PrometheusText {
public:
    // `name` must match [a-zA-Z_:][a-zA-Z0-9_:]* (std::invalid_argument otherwise).
    void counter(std::string_view name, std::string_view help, double value, const Labels& labels = {});
    void gauge(std::string_view name, std::string_view help, double value, const Labels& labels = {});
    // Several samples of one gauge family (one # HELP / # TYPE).
    void gauges(std::string_view name, std::string_view help, const std::vector<std::pair<Labels, double>>& samples);
    void histogram(std::string_view name, std::string_view help, const Histogram& h);
    std::string str() const { return out_.str(); }

    static constexpr const char* kContentType = "text/plain; version=0.0.4; charset=utf-8";

private:
    void family(std::string_view name, std::string_view help, std::string_view type);
    void sample(std::string_view name, const Labels& labels, double value);
    std::ostringstream out_;
};

}  // namespace lc
