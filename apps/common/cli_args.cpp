#include "apps/common/cli_args.h"

#include <cmath>
#include <sstream>

namespace lc {

ArgParser& ArgParser::option(std::string name, std::string metavar, std::string help, std::string default_value) {
    specs_.push_back({std::move(name), std::move(metavar), std::move(help), std::move(default_value), true, false});
    return *this;
}

ArgParser& ArgParser::repeated(std::string name, std::string metavar, std::string help) {
    specs_.push_back({std::move(name), std::move(metavar), std::move(help), "", true, true});
    return *this;
}

ArgParser& ArgParser::flag(std::string name, std::string help) {
    specs_.push_back({std::move(name), "", std::move(help), "", false, false});
    return *this;
}

const ArgParser::Spec* ArgParser::find(const std::string& name) const {
    for (const Spec& s : specs_)
        if (s.name == name) return &s;
    return nullptr;
}

bool ArgParser::parse(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") return false;
        std::optional<std::string> inline_value;
        if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
            inline_value = arg.substr(eq + 1);
            arg = arg.substr(0, eq);
        }
        const Spec* spec = find(arg);
        if (!spec) throw UsageError("unknown argument '" + arg + "' (see --help)");
        if (!spec->takes_value) {
            if (inline_value) throw UsageError(arg + " takes no value");
            values_[arg].push_back("1");
            continue;
        }
        std::string value;
        if (inline_value) value = *inline_value;
        else if (i + 1 < argc) value = argv[++i];
        else throw UsageError(arg + " needs a value " + spec->metavar);
        // A flag given again overrides the earlier value (scripts/run relies on it).
        if (!spec->repeatable) values_[arg].clear();
        values_[arg].push_back(value);
    }
    return true;
}

std::optional<std::string> ArgParser::get(const std::string& name) const {
    if (auto it = values_.find(name); it != values_.end()) return it->second.back();
    if (const Spec* s = find(name); s && !s->default_value.empty()) return s->default_value;
    return std::nullopt;
}

std::string ArgParser::get_or(const std::string& name, const std::string& fallback) const {
    return get(name).value_or(fallback);
}

std::string ArgParser::require(const std::string& name) const {
    if (auto v = get(name)) return *v;
    throw UsageError(name + " is required (see --help)");
}

std::vector<std::string> ArgParser::all(const std::string& name) const {
    if (auto it = values_.find(name); it != values_.end()) return it->second;
    return {};
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::help() const {
    std::ostringstream out;
    out << "usage: " << usage_ << "\n\n" << summary_ << "\n\noptions:\n";
    for (const Spec& s : specs_) {
        std::string left = "  " + s.name + (s.metavar.empty() ? "" : " " + s.metavar);
        out << left;
        out << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ');
        // Indent continuation lines of multi-line help under the first.
        std::string text = s.help;
        for (std::size_t p = 0; (p = text.find('\n', p)) != std::string::npos; p += 31) text.insert(p + 1, 30, ' ');
        out << text;
        if (s.repeatable) out << " (repeatable)";
        if (!s.default_value.empty()) out << " [default: " << s.default_value << "]";
        out << "\n";
    }
    out << "  --help                      show this help\n";
    return out.str();
}

int parse_int(const std::string& flag, const std::string& value, int min, int max) {
    std::istringstream in(value);
    long long v = 0;
    if (!(in >> v) || !in.eof() || v < min || v > max)
        throw UsageError(flag + " " + value + ": expected an integer in [" + std::to_string(min) + ", " +
                         std::to_string(max) + "]");
    return static_cast<int>(v);
}

float parse_float(const std::string& flag, const std::string& value) {
    std::istringstream in(value);
    float v = 0;
    if (!(in >> v) || !in.eof() || !std::isfinite(v)) throw UsageError(flag + " " + value + ": expected a number");
    return v;
}

bool parse_either(const std::string& flag, const std::string& value, const char* yes, const char* no) {
    if (value != yes && value != no) throw UsageError(flag + " must be " + yes + " or " + no);
    return value == yes;
}

std::pair<int, int> parse_size(const std::string& flag, const std::string& value) {
    const auto x = value.find('x');
    if (x == std::string::npos) throw UsageError(flag + " " + value + ": expected WIDTHxHEIGHT, e.g. 1280x720");
    return {parse_int(flag, value.substr(0, x), 1, 16384), parse_int(flag, value.substr(x + 1), 1, 16384)};
}

std::vector<float> parse_floats(const std::string& flag, const std::string& value, std::size_t count) {
    std::vector<float> out;
    std::istringstream in(value);
    std::string item;
    while (std::getline(in, item, ',')) out.push_back(parse_float(flag, item));
    if (out.size() != count)
        throw UsageError(flag + " " + value + ": expected " + std::to_string(count) + " comma-separated numbers");
    return out;
}

}  // namespace lc
