#include "cli.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <cstdio>
#include <exception>
#include <new>
#include <iostream>
#include <sstream>
#include <sys/ioctl.h>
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
        } else if (a == "-q" && find("quiet")) {
            values_["quiet"] = "";
        } else if (a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '.') {
            // Options are --NAME; a file whose name starts with '-' is given as ./-NAME.
            throw Error(Error::Kind::Usage, "unknown option " + a + " (options are --NAME; see --help)");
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

namespace {

double nowSeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int terminalColumns() {
    if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) > 0) return std::atoi(c);
    winsize ws{};
    if (ioctl(fileno(stderr), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
    return 80;
}

std::string seconds(double s) {
    char b[32];
    if (s < 60) std::snprintf(b, sizeof b, "%.1fs", s);
    else std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(s) % 60);
    return b;
}

}  // namespace

Stopwatch::Stopwatch() : last_(nowSeconds()) {}
double Stopwatch::lap() {
    const double now = nowSeconds(), d = now - last_;
    last_ = now;
    return d;
}

double secondsSinceProcessStart() {
    // Field 22 of /proc/self/stat is the start time in clock ticks after boot; CLOCK_BOOTTIME
    // counts from the same origin.
    std::ifstream in("/proc/self/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');  // the command name may hold spaces
    if (close == std::string::npos) return 0.0;
    std::istringstream fields(stat.substr(close + 2));
    std::string f;
    for (int i = 3; i <= 22 && fields >> f; ++i) {}
    const double ticks = std::strtod(f.c_str(), nullptr), hz = double(sysconf(_SC_CLK_TCK));
    timespec ts{};
    if (hz <= 0 || clock_gettime(CLOCK_BOOTTIME, &ts) != 0) return 0.0;
    return std::max(0.0, double(ts.tv_sec) + ts.tv_nsec * 1e-9 - ticks / hz);
}

namespace {
bool& progressBarsAllowed() {
    static bool allowed = true;
    return allowed;
}
}  // namespace

void allowProgressBars(bool allowed) { progressBarsAllowed() = allowed; }

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && progressBarsAllowed() && stderrIsTerminal()), start_(nowSeconds()), phaseStart_(start_) {}
Progress::~Progress() { finish(); }

std::string Progress::line(const std::string& label, double fraction, double elapsed, double inPhase, int columns) {
    fraction = std::clamp(fraction, 0.0, 1.0);
    char pct[8];
    std::snprintf(pct, sizeof pct, "%3d%%", int(fraction * 100.0 + 0.5));
    const std::string time = " " + seconds(elapsed);
    const std::string eta = fraction > 0.02 && fraction < 1.0 ? " ETA " + seconds(inPhase * (1 - fraction) / fraction) : "";
    // label [bar] pct time eta: the bar takes what is left, from 30 columns down to none.
    std::string tail = std::string(" ") + pct + time + eta;
    if (int(label.size() + tail.size()) > columns - 1) tail = std::string(" ") + pct + time;
    if (int(label.size() + tail.size()) > columns - 1) tail = std::string(" ") + pct;
    // Room for the bar as if an estimate were shown, so that it keeps one width all along.
    const std::size_t widest = std::max(tail.size(), std::string(" 100% 00.0s ETA 00.0s").size());
    const int room = columns - 1 - int(label.size() + widest) - 3;
    const int width = std::min(30, room);
    std::string out = label;
    if (width >= 10) {
        const int filled = int(fraction * width + 0.5);
        out += " [" + std::string(filled, '#') + std::string(width - filled, ' ') + "]";
    }
    out += tail;
    if (int(out.size()) > columns - 1) out.resize(std::size_t(std::max(0, columns - 1)));
    return out;
}

void Progress::draw(double fraction) {
    const double now = nowSeconds();
    const int permille = int(fraction * 1000.0);
    // At most ten redraws a second, and only when something shown has changed.
    if (permille == lastPermille_ || (now - lastDraw_ < 0.1 && fraction < 1.0)) return;
    lastPermille_ = permille;
    lastDraw_ = now;
    const std::string text = line(label_, fraction, now - start_, now - phaseStart_, terminalColumns());
    // Overwrite the previous line completely, without writing past the terminal's width.
    const std::size_t pad = lastWidth_ > text.size() ? lastWidth_ - text.size() : 0;
    std::fprintf(stderr, "\r%s%s", text.c_str(), std::string(pad, ' ').c_str());
    if (pad) std::fprintf(stderr, "\r%s", text.c_str());
    std::fflush(stderr);
    lastWidth_ = text.size();
    drawn_ = true;
}

bool Progress::operator()(double fraction) {
    if (!enabled_ || finished_) return true;
    draw(fraction);
    return true;
}

void Progress::phase(std::string label) {
    label_ = std::move(label);
    phaseStart_ = nowSeconds();
    lastPermille_ = -1;
    lastDraw_ = -1;
    if (enabled_ && !finished_) draw(0.0);
}

std::function<bool(double)> Progress::callback() {
    return [this](double f) { return (*this)(f); };
}

void Progress::finish() {
    if (enabled_ && !finished_ && drawn_) std::fprintf(stderr, "\n");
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

namespace {

std::string_view kindName(Error::Kind k) {
    switch (k) {
        case Error::Kind::Usage: return "usage";
        case Error::Kind::Input: return "input";
        case Error::Kind::Output: return "output";
        case Error::Kind::Unsupported: return "unsupported";
        case Error::Kind::Numeric: return "numeric";
        case Error::Kind::Internal: return "internal";
    }
    return "internal";
}

struct MemoryCharge {
    Exit code = kInternal;
    std::string request;
};
MemoryCharge& memoryCharge() {
    static MemoryCharge charge;
    return charge;
}

// A failed command: the text on stderr, and with --json also a JSON object on stdout.
int fail(const char* program, const Command& c, bool json, std::string_view kind, const std::string& message, int code,
         const char* prefix = "error: ") {
    std::cerr << program << " " << c.name << ": " << prefix << message << std::endl;
    if (json) printJson({{"error", {{"kind", kind}, {"message", message}, {"exit_code", code}}}});
    return code;
}

}  // namespace

int checkStdout(const std::string& program, int code) {
    std::cout.flush();
    errno = 0;
    const bool failed = std::fflush(stdout) != 0 || std::ferror(stdout) != 0 || !std::cout;
    if (!failed) return code;
    const int e = errno;
    std::cerr << program << ": error: cannot write to the standard output" << (e ? std::string(" (") + std::strerror(e) + ")" : "")
              << std::endl;
    return code == kOk ? kOutput : code;
}

Outcome runCommand(const Command& c, const std::vector<std::string>& args) {
    try {
        return {c.run(args), {}, {}};
    } catch (const Error& e) {
        return {exitCodeFor(e.kind()), std::string(kindName(e.kind())), e.what()};
    } catch (const std::bad_alloc& e) {
        const MemoryCharge& charge = memoryCharge();
        std::string message = "out of memory";
        if (!charge.request.empty()) message += ": " + charge.request;
        if (const auto* oom = dynamic_cast<const OutOfMemory*>(&e))
            message += (charge.request.empty() ? ": " : " needs ") + byteText(double(oom->bytes())) + " for " +
                       oom->purpose();
        const Error::Kind kind = charge.code == kInput   ? Error::Kind::Input
                                 : charge.code == kUsage ? Error::Kind::Usage
                                                         : Error::Kind::Internal;
        return {charge.code, std::string(kindName(kind)), message};
    } catch (const std::exception& e) {
        return {kInternal, "internal", e.what(), true};
    }
}

int dispatch(const char* program, const std::vector<Command>& table, const std::vector<std::string>& args) {
    for (const auto& c : table) {
        if (args.empty() || args[0] != c.name) continue;
        const bool json = std::find(args.begin() + 1, args.end(), "--json") != args.end();
        const std::string name = std::string(program) + " " + c.name;
        const Outcome o = runCommand(c, std::vector<std::string>(args.begin() + 1, args.end()));
        if (o.kind.empty()) return checkStdout(name, o.code);
        return fail(program, c, json, o.kind, o.message, o.code, o.unexpected ? "internal error: " : "error: ");
    }
    std::cerr << program << ": unknown command '" << (args.empty() ? std::string() : args[0]) << "' (see " << program
              << " --help)" << std::endl;
    return kUsage;
}

namespace {

std::vector<std::string>& runWarnings() {
    static std::vector<std::string> w;
    return w;
}

void emptyStringsToNull(nlohmann::json& j) {
    if (j.is_string() && j.get_ref<const std::string&>().empty()) j = nullptr;
    else if (j.is_structured())
        for (auto& v : j) emptyStringsToNull(v);
}

}  // namespace

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

std::vector<std::string> takeWarnings() {
    std::vector<std::string> taken;
    taken.swap(runWarnings());
    return taken;
}

void chargeMemory(Exit code, std::string request) { memoryCharge() = {code, std::move(request)}; }

std::string byteText(double bytes) {
    char b[32];
    if (bytes >= 1e9) std::snprintf(b, sizeof b, "%.1f GB", bytes / 1e9);
    else if (bytes >= 1e6) std::snprintf(b, sizeof b, "%.1f MB", bytes / 1e6);
    else if (bytes >= 1e3) std::snprintf(b, sizeof b, "%.1f KB", bytes / 1e3);
    else std::snprintf(b, sizeof b, "%.0f bytes", bytes);
    return b;
}

void printJson(const nlohmann::json& j) {
    nlohmann::json out = j;
    emptyStringsToNull(out);
    if (out.is_object()) {
        out["schema"] = kJsonSchema;
        if (!out.contains("warnings")) out["warnings"] = runWarnings();
    }
    std::cout << out.dump(2) << std::endl;
}

void printWritten(const std::vector<std::string>& files) {
    for (const auto& f : files) std::cout << f << "\n";
    std::cout.flush();
}

void refuseUnless(const Args& a, bool applies, std::initializer_list<const char*> options, const std::string& why) {
    if (applies) return;
    for (const char* o : options)
        if (a.has(o)) throw Error(Error::Kind::Usage, std::string("--") + o + " has no effect " + why);
}

void warn(const std::string& message, bool silent) {
    runWarnings().push_back(message);
    if (!silent) std::cerr << "envmap: warning: " << message << std::endl;
}

void warnWriteReport(const WriteReport& wr, bool quiet, const char* clipHint) {
    if (wr.clampedHalf > 0)
        warn(std::to_string(wr.clampedHalf) + " values were clamped to the half-float range (+-65504)", quiet);
    if (wr.clampedLdr > 0)
        warn(std::to_string(wr.clampedLdr) + " values outside [0,1] were clipped by the 8-bit encode" +
                 (clipHint ? std::string(" (") + clipHint + ")" : std::string()),
             quiet);
    if (wr.clampedPacked > 0)
        warn(std::to_string(wr.clampedPacked) + " values were clamped to the packed float's largest (65024, 64512 or 65408)",
             quiet);
    if (wr.negativeZeroed > 0)
        warn(std::to_string(wr.negativeZeroed) + " negative values were written as 0 (the output format holds none)", quiet);
    if (wr.clampedRgbe > 0)
        warn(std::to_string(wr.clampedRgbe) + " values were clamped to the Radiance RGBE range (1.7e38)", quiet);
    if (wr.nonFiniteZeroed > 0)
        warn(std::to_string(wr.nonFiniteZeroed) + " NaN/Inf values were written as 0 (the output format cannot hold them)",
             quiet);
    if (wr.alphaDropped) warn("the output format holds no alpha channel: alpha was left out", quiet);
    for (const auto& t : wr.staleTempsRemoved)
        warn("removed " + t + ", left behind by an earlier run that was killed", quiet);
    for (const auto& f : wr.hardLinksDetached)
        warn(f + " had other hard links: they keep the earlier contents (outputs are replaced, not rewritten)", quiet);
}

}  // namespace envmap::cli
