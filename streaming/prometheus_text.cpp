#include "streaming/prometheus_text.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <stdexcept>

namespace lc {
namespace {

bool valid_name(std::string_view name) {
    if (name.empty()) return false;
    for (std::size_t i = 0; i < name.size(); ++i) {
        const char c = name[i];
        const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':';
        if (!alpha && !(i > 0 && c >= '0' && c <= '9')) return false;
    }
    return true;
}

// Label values escape \, " and newlines; HELP text escapes \ and newlines.
std::string escaped(std::string_view s, bool quote) {
    std::string out;
    for (char c : s) {
        if (c == '\\') out += "\\\\";
        else if (c == '\n') out += "\\n";
        else if (c == '"' && quote) out += "\\\"";
        else out += c;
    }
    return out;
}

std::string number(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
    std::ostringstream s;
    s << std::setprecision(std::numeric_limits<double>::max_digits10) << v;
    return s.str();
}

}  // namespace

Histogram::Histogram(std::vector<double> upper_bounds) : bounds_(std::move(upper_bounds)) {
    if (!std::is_sorted(bounds_.begin(), bounds_.end()) ||
        std::adjacent_find(bounds_.begin(), bounds_.end()) != bounds_.end())
        throw std::invalid_argument("histogram bounds must be strictly ascending");
    per_bucket_.assign(bounds_.size(), 0);
}

void Histogram::observe(double value) {
    if (!std::isfinite(value)) return;
    const auto it = std::lower_bound(bounds_.begin(), bounds_.end(), value);
    if (it != bounds_.end()) ++per_bucket_[static_cast<std::size_t>(it - bounds_.begin())];
    ++count_;
    sum_ += value;
}

std::uint64_t Histogram::cumulative(std::size_t i) const {
    std::uint64_t n = 0;
    for (std::size_t k = 0; k <= i && k < per_bucket_.size(); ++k) n += per_bucket_[k];
    return n;
}

void PrometheusText::family(std::string_view name, std::string_view help, std::string_view type) {
    if (!valid_name(name)) throw std::invalid_argument("not a Prometheus metric name: " + std::string(name));
    out_ << "# HELP " << name << ' ' << escaped(help, false) << '\n' << "# TYPE " << name << ' ' << type << '\n';
}

void PrometheusText::sample(std::string_view name, const Labels& labels, double value) {
    out_ << name;
    if (!labels.empty()) {
        out_ << '{';
        for (std::size_t i = 0; i < labels.size(); ++i) {
            if (!valid_name(labels[i].first) || labels[i].first.find(':') != std::string::npos)
                throw std::invalid_argument("not a Prometheus label name: " + labels[i].first);
            out_ << (i ? "," : "") << labels[i].first << "=\"" << escaped(labels[i].second, true) << '"';
        }
        out_ << '}';
    }
    out_ << ' ' << number(value) << '\n';
}

void PrometheusText::counter(std::string_view name, std::string_view help, double value, const Labels& labels) {
    family(name, help, "counter");
    sample(name, labels, value);
}

void PrometheusText::gauge(std::string_view name, std::string_view help, double value, const Labels& labels) {
    family(name, help, "gauge");
    sample(name, labels, value);
}

void PrometheusText::gauges(std::string_view name, std::string_view help,
                            const std::vector<std::pair<Labels, double>>& samples) {
    family(name, help, "gauge");
    for (const auto& [labels, value] : samples) sample(name, labels, value);
}

void PrometheusText::histogram(std::string_view name, std::string_view help, const Histogram& h) {
    family(name, help, "histogram");
    const std::string bucket = std::string(name) + "_bucket";
    for (std::size_t i = 0; i < h.upper_bounds().size(); ++i)
        sample(bucket, {{"le", number(h.upper_bounds()[i])}}, double(h.cumulative(i)));
    sample(bucket, {{"le", "+Inf"}}, double(h.count()));
    sample(std::string(name) + "_sum", {}, h.sum());
    sample(std::string(name) + "_count", {}, double(h.count()));
}

}  // namespace lc
