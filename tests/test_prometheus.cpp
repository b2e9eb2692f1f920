// The Prometheus text format writer behind /metrics (streaming/prometheus_text.h).
#include "streaming/prometheus_text.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace lc;

TEST_CASE("Prometheus text: families, labels and escaping", "[metrics]") {
    PrometheusText m;
    m.counter("lc_bytes_total", "bytes\nsent", 1234);
    m.gauge("lc_info", "info", 1, {{"scene", "a \"b\"\\c\nd"}});
    m.gauges("lc_stage_ms", "per stage", {{{{"stage", "mark"}}, 1.5}, {{{"stage", "trace"}}, 2.0}});
    const std::string t = m.str();
    CHECK(t.find("# HELP lc_bytes_total bytes\\nsent\n# TYPE lc_bytes_total counter\nlc_bytes_total 1234\n") == 0);
    CHECK(t.find("lc_info{scene=\"a \\\"b\\\"\\\\c\\nd\"} 1\n") != std::string::npos);
    CHECK(t.find("# TYPE lc_stage_ms gauge\nlc_stage_ms{stage=\"mark\"} 1.5\nlc_stage_ms{stage=\"trace\"} 2\n") !=
          std::string::npos);
    CHECK_THROWS_AS(m.gauge("0bad", "x", 1), std::invalid_argument);
    CHECK_THROWS_AS(m.gauge("bad-name", "x", 1), std::invalid_argument);
    CHECK_THROWS_AS(m.gauge("ok", "x", 1, {{"bad:label", "v"}}), std::invalid_argument);
    PrometheusText special;
    special.gauge("lc_nan", "x", std::numeric_limits<double>::quiet_NaN());
    special.gauge("lc_inf", "x", -std::numeric_limits<double>::infinity());
    CHECK(special.str().find("lc_nan NaN\n") != std::string::npos);
    CHECK(special.str().find("lc_inf -Inf\n") != std::string::npos);
}

TEST_CASE("Prometheus histogram: cumulative buckets, +Inf equals the count", "[metrics]") {
    Histogram h({1, 10, 100});
    for (double v : {0.5, 1.0, 5.0, 50.0, 500.0, std::nan("")}) h.observe(v);
    CHECK(h.count() == 5);   // NaN dropped
    CHECK(h.sum() == Approx(556.5));
    CHECK(h.cumulative(0) == 2);   // 0.5 and 1 (le is inclusive)
    CHECK(h.cumulative(1) == 3);
    CHECK(h.cumulative(2) == 4);
    PrometheusText m;
    m.histogram("lc_frame_ms", "frame time", h);
    const std::string t = m.str();
    CHECK(t.find("lc_frame_ms_bucket{le=\"1\"} 2\nlc_frame_ms_bucket{le=\"10\"} 3\nlc_frame_ms_bucket{le=\"100\"} 4\n"
                 "lc_frame_ms_bucket{le=\"+Inf\"} 5\nlc_frame_ms_sum 556.5\nlc_frame_ms_count 5\n") != std::string::npos);
    CHECK_THROWS_AS(Histogram({2, 1}), std::invalid_argument);
    CHECK_THROWS_AS(Histogram({1, 1}), std::invalid_argument);
}
