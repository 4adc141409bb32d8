#include "cli.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace envmap::cli {

int exitCodeFor(Error::Kind kind) {
    switch (kind) {
        case Error::Kind::Usage: return kUsage;
        case Error::Kind::Input: return kInput;
        case Error::Kind::Output: return kOutput;
        case Error::Kind::Unsupported: return kUnsupported;
        case Error::Kind::Numeric: return kNumeric;
        case Error::Kind::Internal: return kInternal;
    }
    return kInternal;
}

Args::Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& spec) {
    auto find = [&](const std::string& n) -> const OptionSpec* {
        for (const auto& s : spec)
            if (s.name == n) return &s;
        return nullptr;
    };
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
            std::string name = a.substr(2), value;
            bool inlineValue = false;
            if (auto eq = name.find('='); eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                inlineValue = true;
            }
            const OptionSpec* s = find(name);
            if (!s) throw Error(Error::Kind::Usage, "unknown option --" + name + " (see --help)");
            if (s->takesValue && !inlineValue) {
                if (i + 1 >= argv.size()) throw Error(Error::Kind::Usage, "option --" + name + " needs a value");
                value = argv[++i];
            } else if (!s->takesValue && inlineValue) {
                throw Error(Error::Kind::Usage, "option --" + name + " takes no value");
            }
            values_[name] = value;
        } else if (a == "-h") {
            values_["help"] = "";
        } else {
            positional_.push_back(a);
        }
    }
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
}

int Args::getInt(const std::string& name, int fallback) const {
    if (!has(name)) return fallback;
    const std::string v = get(name);
    try {
        std::size_t pos = 0;
        long long x = std::stoll(v, &pos);
        if (pos != v.size() || x < -2147483647LL || x > 2147483647LL) throw std::out_of_range(v);
        return int(x);
    } catch (const std::exception&) {
        throw Error(Error::Kind::Usage, "--" + name + " expects an integer, got '" + v + "'");
    }
}

double Args::getDouble(const std::string& name, double fallback) const {
    if (!has(name)) return fallback;
    const std::string v = get(name);
    try {
        std::size_t pos = 0;
        double x = std::stod(v, &pos);
        if (pos != v.size()) throw std::invalid_argument(v);
        return x;
    } catch (const std::exception&) {
        throw Error(Error::Kind::Usage, "--" + name + " expects a number, got '" + v + "'");
    }
}

std::vector<double> Args::getDoubles(const std::string& name, std::size_t count) const {
    std::vector<double> out;
    std::stringstream ss(get(name));
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            std::size_t pos = 0;
            out.push_back(std::stod(item, &pos));
            if (pos != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw Error(Error::Kind::Usage, "--" + name + ": '" + item + "' is not a number");
        }
    }
    if (out.size() != count)
        throw Error(Error::Kind::Usage, "--" + name + " expects " + std::to_string(count) +
                                            " comma-separated numbers, got " + std::to_string(out.size()));
    return out;
}

std::string usageText(const std::string& synopsis, const std::string& description,
                      const std::vector<OptionSpec>& spec) {
    std::ostringstream os;
    os << "usage: " << synopsis << "\n\n" << description << "\n\noptions:\n";
    for (const auto& s : spec) {
        std::string left = "  --" + s.name + (s.takesValue ? " " + s.metavar : "");
        os << left;
        if (left.size() < 26) os << std::string(26 - left.size(), ' ');
        else os << "\n" << std::string(26, ' ');
        os << s.help << "\n";
    }
    return os.str();
}

bool stderrIsTerminal() { return isatty(fileno(stderr)) != 0; }

Progress::Progress(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled && stderrIsTerminal()) {}
Progress::~Progress() { finish(); }

bool Progress::operator()(double fraction) {
    if (!enabled_ || finished_) return true;
    const int pct = int(fraction * 100.0 + 0.5);
    if (pct == lastPercent_) return true;
    lastPercent_ = pct;
    const int width = 30, filled = pct * width / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), pct);
    std::fflush(stderr);
    return true;
}

std::function<bool(double)> Progress::callback() {
    return [this](double f) { return (*this)(f); };
}

void Progress::finish() {
    if (enabled_ && !finished_ && lastPercent_ >= 0) std::fprintf(stderr, "\n");
    finished_ = true;
}

std::string commandList(const std::vector<Command>& table) {
    std::size_t width = 10;
    for (const auto& c : table) width = std::max(width, std::string(c.name).size() + 2);
    std::string out;
    for (const auto& c : table)
        out += "  " + std::string(c.name) + std::string(width - std::string(c.name).size(), ' ') + c.summary + "\n";
    return out;
}

int dispatch(const char* program, const std::vector<Command>& table, const std::vector<std::string>& args) {
    for (const auto& c : table) {
        if (args.empty() || args[0] != c.name) continue;
        try {
            return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
        } catch (const Error& e) {
            std::cerr << program << " " << c.name << ": error: " << e.what() << std::endl;
            return exitCodeFor(e.kind());
        } catch (const std::bad_alloc&) {
            std::cerr << program << " " << c.name << ": error: out of memory" << std::endl;
            return kInternal;
        } catch (const std::exception& e) {
            std::cerr << program << " " << c.name << ": internal error: " << e.what() << std::endl;
            return kInternal;
        }
    }
    std::cerr << program << ": unknown command '" << (args.empty() ? std::string() : args[0]) << "' (see " << program
              << " --help)" << std::endl;
    return kUsage;
}

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

void warn(const std::string& message) { std::cerr << "envmap: warning: " << message << std::endl; }

void warnWriteReport(const WriteReport& wr, bool quiet) {
    if (quiet) return;
    if (wr.clampedHalf > 0)
        warn(std::to_string(wr.clampedHalf) + " values were clamped to the half-float range (+-65504)");
    if (wr.clampedLdr > 0) warn(std::to_string(wr.clampedLdr) + " values outside [0,1] were clipped by the 8-bit encode");
    if (wr.alphaDropped) warn("the output format holds no alpha channel: alpha was left out");
    for (const auto& t : wr.staleTempsRemoved) warn("removed " + t + ", left behind by an earlier run that was killed");
}

}  // namespace envmap::cli
