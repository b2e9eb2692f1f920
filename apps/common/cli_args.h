// A small declarative argument parser: every command lists its flags once,
// and --help is generated from that list, so help always matches the code.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lc {

class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class ArgParser {
public:
    ArgParser(std::string usage, std::string summary) : usage_(std::move(usage)), summary_(std::move(summary)) {}

    // A flag that takes a value ("--size WxH"). Empty default = no default.
    ArgParser& option(std::string name, std::string metavar, std::string help, std::string default_value = "");
    // A value flag that may be given several times ("--light SPEC").
    ArgParser& repeated(std::string name, std::string metavar, std::string help);
    // A flag without a value ("--force").
    ArgParser& flag(std::string name, std::string help);

    // Parses argv[first..]; throws UsageError on unknown flags or missing values.
    // Returns false when --help was given (help() should be printed).
    bool parse(int argc, char** argv, int first = 1);

    std::optional<std::string> get(const std::string& name) const;
    std::string get_or(const std::string& name, const std::string& fallback) const;
    std::string require(const std::string& name) const;   // throws UsageError naming the flag
    std::vector<std::string> all(const std::string& name) const;
    bool has(const std::string& name) const;
    std::string help() const;

private:
    struct Spec {
        std::string name, metavar, help, default_value;
        bool takes_value = true, repeatable = false;
    };
    const Spec* find(const std::string& name) const;

    std::string usage_, summary_;
    std::vector<Spec> specs_;
    std::map<std::string, std::vector<std::string>> values_;
};

// Value parsers used by several commands; they throw UsageError naming the flag.
int parse_int(const std::string& flag, const std::string& value, int min, int max);
float parse_float(const std::string& flag, const std::string& value);
std::pair<int, int> parse_size(const std::string& flag, const std::string& value);   // "WxH"
std::vector<float> parse_floats(const std::string& flag, const std::string& value, std::size_t count);  // "a,b,c"
// A flag with two values ("on|off"): whether it is `yes`.
bool parse_either(const std::string& flag, const std::string& value, const char* yes, const char* no);

}  // namespace lc
