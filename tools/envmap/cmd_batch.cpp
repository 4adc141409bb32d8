// envmap batch: many jobs in one process, each the argument vector of one `envmap` command,
// from a JSON Lines manifest or generated from a glob; a deterministic shard of them
// (--shard I/N or Slurm's array variables); jobs whose outputs are up to date skipped (a
// sidecar beside the output records the options' hash and the files' stamps); one JSON line
// per job appended to --log; `--report LOGS...` merges logs into one summary (docs/batch.md).
#include "cli.h"
#include "options.h"

#include <envmap/formats.h>
#include <envmap/layout.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <glob.h>
#include <iostream>
#include <map>
#include <set>
#include <signal.h>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace envmap::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Options batch keeps for itself in the generator form; convert's others are passed on.
const std::set<std::string>& ownedConvertOptions() {
    static const std::set<std::string> s{"to", "size", "json", "quiet", "help"};
    return s;
}

std::vector<OptionSpec> spec() {
    std::vector<OptionSpec> s{
        {"shard", true, "run the I-th of N shards (0 <= I < N; default: $SLURM_ARRAY_TASK_ID of "
                        "$SLURM_ARRAY_TASK_COUNT, else all jobs): job k of the list goes to shard k mod N", "I/N"},
        {"log", true, "append one JSON line per job (id, status, error, seconds) to FILE, written as each job ends", "FILE"},
        {"force", false, "run every job of the shard, also those whose outputs are up to date"},
        {"list", false, "print the shard's jobs as manifest lines (JSON Lines) and run nothing"},
        {"verbose", false, "let each job print what it prints on its own (written files, warnings)"},
        {"report", false, "merge the logs given as arguments into one summary instead of running jobs"},
        {"manifest", true, "with --report: the manifest whose jobs are expected (those without a record are missing)", "FILE"},
        {"glob", true, "generate convert jobs, one per file matching PATTERN (sorted) and --to format", "PATTERN"},
        {"out", true, "with --glob: output path template; {stem} {name} {ext} {dir} {format} {size}", "TEMPLATE"},
        {"to", true, "with --glob: output formats, comma-separated (cube,latlong,...)", "F[,F...]"},
        {"size", true, "with --glob: output sizes, comma-separated (default: matched)", "N[,N...]"},
        {"json", false, "print the summary as JSON on stdout"},
        {"quiet", false, "no summary, no per-job warnings or failures on stderr"},
        {"help", false, "this text"},
    };
    for (const auto& o : convertOptions())
        if (!ownedConvertOptions().count(o.name)) {
            OptionSpec passed = o;
            passed.help = "with --glob: convert's --" + o.name;
            s.push_back(passed);
        }
    return s;
}

// ---------------------------------------------------------------------------------------------
// Jobs

struct Job {
    std::string id;
    std::vector<std::string> args;                   // args[0] is the command
    std::vector<std::string> inputs, outputs;        // declared in the manifest, else derived
    bool declaredOutputs = false;
    std::string origin;                              // "MANIFEST:LINE" or "--glob"
    const Command* command = nullptr;
};

const Command* findCommand(const std::string& name) {
    for (const auto& c : commands())
        if (name == c.name && name != "batch" && c.options) return &c;
    return nullptr;
}

std::string commandNames() {
    std::string s;
    for (const auto& c : commands())
        if (std::string(c.name) != "batch" && c.options) s += (s.empty() ? "" : ", ") + std::string(c.name);
    return s;
}

// The files a job reads and writes, from its arguments: convert IN OUT, preview ENV OUT (one
// frame; --blend, --mask and --displace are read too), bake SCENE OUT (and --background; with
// --probes FILE, FILE is read and the probes' files are not found),
// analyze [FILE] with --plot FILE and --maps PREFIX (its four files), ibl IN with --specular,
// --irradiance and --dfg. Paths with '%' stand for their faces (expanded when stamped).
void derivePaths(Job& j, const Args& a) {
    const std::string cmd = j.command->name;
    const auto& p = a.positional();
    std::vector<std::string> in, out;
    if ((cmd == "convert" || cmd == "bake" || cmd == "preview") && p.size() == 2) {
        in.push_back(p[0]);
        if ((cmd != "preview" || a.getInt("frames", 1) <= 1) && (cmd != "bake" || !a.has("probes"))) out.push_back(p[1]);
        if (cmd == "bake" && a.has("background")) in.push_back(a.get("background"));
        if (cmd == "bake" && a.has("probes")) in.push_back(a.get("probes"));
        if (cmd == "preview")
            for (const char* o : {"blend", "mask", "displace"})
                if (a.has(o)) in.push_back(a.get(o));
    } else if (cmd == "analyze") {
        if (a.has("plot")) out.push_back(a.get("plot"));
        if (a.has("maps"))
            for (const char* suffix : {"_solid_angle.exr", "_anisotropy.exr", "_solid_angle.png", "_anisotropy.png"})
                out.push_back(a.get("maps") + suffix);
        if (p.size() == 1) in.push_back(p[0]);
    } else if (cmd == "info" && p.size() == 1) {
        in.push_back(p[0]);
    } else if (cmd == "ibl" && p.size() == 1) {
        in.push_back(p[0]);
        for (const char* o : {"specular", "irradiance", "dfg"})
            if (a.has(o)) out.push_back(a.get(o));
    }
    j.inputs.insert(j.inputs.end(), in.begin(), in.end());
    if (!j.declaredOutputs) j.outputs = out;
}

std::string withoutJsonPrefix(const std::string& what) {
    // nlohmann's messages start with "[json.exception.parse_error.101] ".
    if (!what.empty() && what[0] == '[')
        if (auto close = what.find("] "); close != std::string::npos) return what.substr(close + 2);
    return what;
}

std::vector<std::string> stringArray(const json& v, const std::string& where, const char* key, bool nonEmpty) {
    if (!v.is_array()) throw Error(Error::Kind::Input, where + ": \"" + key + "\" must be an array of strings");
    std::vector<std::string> out;
    for (const auto& e : v) {
        if (!e.is_string()) throw Error(Error::Kind::Input, where + ": \"" + key + "\" must hold only strings, found " + e.dump());
        out.push_back(e.get<std::string>());
    }
    if (nonEmpty && out.empty()) throw Error(Error::Kind::Input, where + ": \"" + key + "\" is empty");
    return out;
}

// A job's command and options checked as the command will parse them, and its files derived.
void completeJob(Job& j, const std::string& where) {
    j.command = findCommand(j.args[0]);
    if (!j.command)
        throw Error(Error::Kind::Input, where + ": \"" + j.args[0] + "\" is not a command a job can run (" +
                                            commandNames() + ")");
    const std::vector<std::string> rest(j.args.begin() + 1, j.args.end());
    try {
        const Args a(rest, j.command->options());
        if (a.has("help")) throw Error(Error::Kind::Usage, "--help runs no job");
        derivePaths(j, a);
    } catch (const Error& e) {
        throw Error(Error::Kind::Input, where + ": " + j.args[0] + ": " + e.what());
    }
}

std::vector<Job> readManifest(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(Error::Kind::Input, path + ": cannot open the manifest (" + std::strerror(errno) + ")");
    std::vector<Job> jobs;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        const std::string where = path + ":" + std::to_string(number);
        json v;
        try {
            v = json::parse(line);
        } catch (const json::exception& e) {
            throw Error(Error::Kind::Input, where + ": not valid JSON: " + withoutJsonPrefix(e.what()));
        }
        if (!v.is_object())
            throw Error(Error::Kind::Input, where + ": a job is a JSON object {\"id\": ..., \"args\": [...]}, got " + v.dump());
        for (const auto& [key, value] : v.items())
            if (key != "id" && key != "args" && key != "inputs" && key != "outputs")
                throw Error(Error::Kind::Input, where + ": unknown key \"" + key + "\" (a job has id, args, inputs, outputs)");
        Job j;
        if (!v.contains("id") || !v["id"].is_string() || v["id"].get<std::string>().empty())
            throw Error(Error::Kind::Input, where + ": the job needs an \"id\", a non-empty string");
        j.id = v["id"].get<std::string>();
        if (!v.contains("args")) throw Error(Error::Kind::Input, where + ": the job needs \"args\", the command and its arguments");
        j.args = stringArray(v["args"], where, "args", true);
        if (v.contains("inputs")) j.inputs = stringArray(v["inputs"], where, "inputs", false);
        if (v.contains("outputs")) {
            j.outputs = stringArray(v["outputs"], where, "outputs", false);
            j.declaredOutputs = true;
        }
        j.origin = where;
        completeJob(j, where);
        jobs.push_back(std::move(j));
    }
    if (in.bad()) throw Error(Error::Kind::Input, path + ": cannot read the manifest");
    return jobs;
}

// TEMPLATE with {stem} {name} {ext} {dir} {format} {size} replaced ({{ and }} are braces).
std::string expandTemplate(const std::string& t, const std::map<std::string, std::string>& values) {
    std::string out;
    for (std::size_t i = 0; i < t.size(); ++i) {
        if (t.compare(i, 2, "{{") == 0 || t.compare(i, 2, "}}") == 0) {
            out += t[i++];
            continue;
        }
        if (t[i] != '{') {
            out += t[i];
            continue;
        }
        const auto close = t.find('}', i);
        if (close == std::string::npos) throw Error(Error::Kind::Usage, "--out '" + t + "': a '{' is not closed");
        const std::string key = t.substr(i + 1, close - i - 1);
        const auto it = values.find(key);
        if (it == values.end()) {
            if (key == "size") throw Error(Error::Kind::Usage, "--out '" + t + "' uses {size} but --size is not given");
            throw Error(Error::Kind::Usage, "--out '" + t + "': unknown placeholder {" + key +
                                                "} (placeholders: {stem} {name} {ext} {dir} {format} {size})");
        }
        out += it->second;
        i = close;
    }
    return out;
}

// The generator form: one convert job per matching file (in byte order), --to format and
// --size, with convert's other options as given.
std::vector<Job> generateJobs(const Args& a) {
    if (!a.has("out")) throw Error(Error::Kind::Usage, "--glob needs --out TEMPLATE (for example 'out/{stem}_{format}.exr')");
    if (!a.has("to")) throw Error(Error::Kind::Usage, "--glob needs --to FORMAT[,FORMAT...]");
    std::vector<std::string> formats;
    for (const auto& f : splitList(a.get("to"))) formats.emplace_back(toString(parseFormatOrThrow(f, "--to")));
    if (formats.empty()) throw Error(Error::Kind::Usage, "--to names no format");
    std::vector<std::string> sizes;
    if (a.has("size")) {
        for (const auto& s : splitList(a.get("size"))) {
            char* end = nullptr;
            const long n = std::strtol(s.c_str(), &end, 10);
            if (*end != '\0' || n <= 0 || n > 1 << 20)
                throw Error(Error::Kind::Usage, "--size: '" + s + "' is not a positive integer");
            sizes.push_back(std::to_string(n));
        }
        if (sizes.empty()) throw Error(Error::Kind::Usage, "--size names no size");
    }
    std::vector<std::string> passed;
    for (const auto& o : convertOptions()) {
        if (ownedConvertOptions().count(o.name) || !a.has(o.name)) continue;
        passed.push_back("--" + o.name);
        if (o.takesValue) passed.push_back(a.get(o.name));
    }

    glob_t g{};
    const int rc = ::glob(a.get("glob").c_str(), 0, nullptr, &g);
    std::vector<std::string> files;
    if (rc == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i)
            if (fs::is_regular_file(g.gl_pathv[i])) files.emplace_back(g.gl_pathv[i]);
    globfree(&g);
    if (rc == GLOB_ABORTED) throw Error(Error::Kind::Input, "--glob '" + a.get("glob") + "': a folder could not be read");
    if (files.empty()) throw Error(Error::Kind::Input, "--glob '" + a.get("glob") + "' matches no file");

    std::vector<Job> jobs;
    for (const auto& file : files) {
        const fs::path p(file);
        std::string ext = p.extension().string();
        if (!ext.empty()) ext.erase(0, 1);
        std::map<std::string, std::string> values{{"stem", p.stem().string()},
                                                  {"name", p.filename().string()},
                                                  {"ext", ext},
                                                  {"dir", p.parent_path().empty() ? "." : p.parent_path().string()}};
        for (const auto& format : formats) {
            values["format"] = format;
            for (std::size_t s = 0; s < std::max<std::size_t>(1, sizes.size()); ++s) {
                if (!sizes.empty()) values["size"] = sizes[s];
                Job j;
                const std::string out = expandTemplate(a.get("out"), values);
                j.id = out;
                j.args = {"convert", file, out, "--to", format};
                if (!sizes.empty()) j.args.insert(j.args.end(), {"--size", sizes[s]});
                j.args.insert(j.args.end(), passed.begin(), passed.end());
                j.origin = "--glob " + file;
                completeJob(j, j.origin);
                jobs.push_back(std::move(j));
            }
        }
    }
    return jobs;
}

// Two jobs with one id, or writing one file, would overwrite each other's records.
void checkUnique(const std::vector<Job>& jobs, bool generated) {
    std::map<std::string, const Job*> ids, outputs;
    const Error::Kind kind = generated ? Error::Kind::Usage : Error::Kind::Input;
    for (const auto& j : jobs) {
        for (const auto& o : j.outputs) {
            const std::string key = fs::absolute(o).lexically_normal().string();
            if (auto [it, fresh] = outputs.emplace(key, &j); !fresh)
                throw Error(kind, j.origin + ": " + o + " is also written by the job \"" + it->second->id + "\" (" +
                                      it->second->origin + ")" +
                                      (generated ? ": make --out distinguish them ({stem}, {format}, {size})" : ""));
        }
        if (auto [it, fresh] = ids.emplace(j.id, &j); !fresh)
            throw Error(kind, j.origin + ": the id \"" + j.id + "\" is already used at " + it->second->origin);
    }
}

// ---------------------------------------------------------------------------------------------
// Shards

struct Shard {
    int index = 0, count = 1;
    std::string source = "all jobs";
};

int parseCount(const std::string& s, const std::string& what) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || errno != 0 || v < 0 || v > 1 << 30)
        throw Error(Error::Kind::Usage, what + ": '" + s + "' is not a non-negative integer");
    return int(v);
}

Shard shardFrom(const Args& a) {
    Shard s;
    if (a.has("shard")) {
        const std::string v = a.get("shard");
        const auto slash = v.find('/');
        if (slash == std::string::npos) throw Error(Error::Kind::Usage, "--shard expects I/N (as 0/4), got '" + v + "'");
        s.index = parseCount(v.substr(0, slash), "--shard's I");
        s.count = parseCount(v.substr(slash + 1), "--shard's N");
        s.source = "--shard " + v;
    } else if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID"); id && *id) {
        const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
        if (!count || !*count)
            throw Error(Error::Kind::Usage, "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --shard I/N");
        const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
        const char* step = std::getenv("SLURM_ARRAY_TASK_STEP");
        const int task = parseCount(id, "SLURM_ARRAY_TASK_ID");
        const int first = min && *min ? parseCount(min, "SLURM_ARRAY_TASK_MIN") : 0;
        const int stride = step && *step ? std::max(1, parseCount(step, "SLURM_ARRAY_TASK_STEP")) : 1;
        s.count = parseCount(count, "SLURM_ARRAY_TASK_COUNT");
        if (task < first || (task - first) % stride != 0)
            throw Error(Error::Kind::Usage, "SLURM_ARRAY_TASK_ID " + std::to_string(task) +
                                                " is not on the array's range (min " + std::to_string(first) + ", step " +
                                                std::to_string(stride) + "): give --shard I/N");
        s.index = (task - first) / stride;
        s.source = "Slurm array task " + std::to_string(task);
    }
    if (s.count < 1) throw Error(Error::Kind::Usage, s.source + ": the shard count must be at least 1");
    if (s.index >= s.count)
        throw Error(Error::Kind::Usage, s.source + ": shard index " + std::to_string(s.index) + " is not below the count " +
                                            std::to_string(s.count) + " (shards are 0 to N-1)" +
                                            (a.has("shard") ? "" : "; an array with gaps needs --shard I/N"));
    return s;
}

// ---------------------------------------------------------------------------------------------
// Stamps and sidecars

struct Stamp {
    std::string path;
    std::int64_t size = -1;
    std::int64_t mtimeNs = 0;
};

std::optional<Stamp> stampOf(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
    return Stamp{path, std::int64_t(st.st_size), std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

// Every name a '%' stands for in a separate-faces path, over all formats (+X..-Z, front/back).
const std::vector<std::string>& allFaceNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (Format f : kAllFormats) {
            std::vector<std::string> faces;
            try {
                faces = separateFaceNames(f);
            } catch (const Error&) {  // a format of one image has no separate faces
                continue;
            }
            for (const auto& face : faces)
                if (std::find(n.begin(), n.end(), face) == n.end()) n.push_back(face);
        }
        return n;
    }();
    return names;
}

// The files a path stands for: itself, or with a '%' (and no file of that very name) each face
// file that exists.
std::vector<std::string> filesOf(const std::string& path) {
    if (path.find('%') == std::string::npos || stampOf(path)) return {path};
    std::vector<std::string> out;
    for (const auto& face : allFaceNames()) {
        std::string f;
        for (char c : path) f += c == '%' ? face : std::string(1, c);
        if (stampOf(f)) out.push_back(f);
    }
    return out;
}

json stampJson(const Stamp& s) { return {{"path", s.path}, {"size", s.size}, {"mtime_ns", s.mtimeNs}}; }

// FNV-1a, 64 bits: a change detector for the argument vector, not a cryptographic hash.
std::string optionsHash(const std::vector<std::string>& args) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : json(args).dump()) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
}

// .NAME.envmap-batch.json beside the job's first output.
std::string sidecarPath(const Job& j) {
    const fs::path p(j.outputs.front());
    return (p.parent_path() / ("." + p.filename().string() + ".envmap-batch.json")).string();
}

// Why the job must run, or nothing when its outputs are up to date: its sidecar exists and
// records this argument vector's hash, every output it recorded has the size and time it had
// then, every input has the stamp recorded and none is newer than the oldest output.
std::optional<std::string> staleReason(const Job& j) {
    if (j.outputs.empty()) return "no outputs to check";
    std::ifstream in(sidecarPath(j), std::ios::binary);
    if (!in) return "not done before";
    json rec;
    try {
        rec = json::parse(in);
    } catch (const json::exception&) {
        return "its record " + sidecarPath(j) + " is unreadable";
    }
    try {
        if (rec.value("hash", "") != optionsHash(j.args)) return "its options changed";
        std::int64_t oldest = INT64_MAX;
        for (const auto& o : rec.at("outputs")) {
            const auto now = stampOf(o.at("path").get<std::string>());
            if (!now) return "output " + o.at("path").get<std::string>() + " is missing";
            if (now->size != o.at("size").get<std::int64_t>() || now->mtimeNs != o.at("mtime_ns").get<std::int64_t>())
                return "output " + now->path + " changed since";
            oldest = std::min(oldest, now->mtimeNs);
        }
        std::vector<std::string> recordedInputs;
        for (const auto& i : rec.at("inputs")) recordedInputs.push_back(i.at("path").get<std::string>());
        std::vector<std::string> inputs;
        for (const auto& i : j.inputs)
            for (const auto& f : filesOf(i)) inputs.push_back(f);
        if (inputs != recordedInputs) return "its inputs changed";
        std::size_t k = 0;
        for (const auto& i : rec.at("inputs")) {
            const auto now = stampOf(inputs[k++]);
            if (!now) return "input " + i.at("path").get<std::string>() + " is missing";
            if (now->size != i.at("size").get<std::int64_t>() || now->mtimeNs != i.at("mtime_ns").get<std::int64_t>() ||
                now->mtimeNs > oldest)
                return "input " + now->path + " changed since";
        }
    } catch (const json::exception&) {
        return "its record " + sidecarPath(j) + " is unreadable";
    }
    return std::nullopt;
}

// Signals that end the process (SIGINT, SIGTERM, SIGHUP) wait while held: an output's record
// and its log line are written together or not at all.
class SignalsHeld {
public:
    SignalsHeld() {
        sigset_t s;
        sigemptyset(&s);
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&s, sig);
        sigprocmask(SIG_BLOCK, &s, &old_);
    }
    ~SignalsHeld() { sigprocmask(SIG_SETMASK, &old_, nullptr); }
    SignalsHeld(const SignalsHeld&) = delete;
    SignalsHeld& operator=(const SignalsHeld&) = delete;

private:
    sigset_t old_{};
};

void writeSidecar(const Job& j, const std::vector<Stamp>& inputs, const std::vector<Stamp>& outputs,
                  const std::string& finished) {
    json rec{{"envmap_batch", 1}, {"id", j.id}, {"hash", optionsHash(j.args)}, {"args", j.args},
             {"finished", finished}};
    rec["inputs"] = json::array();
    for (const auto& s : inputs) rec["inputs"].push_back(stampJson(s));
    rec["outputs"] = json::array();
    for (const auto& s : outputs) rec["outputs"].push_back(stampJson(s));
    const std::string path = sidecarPath(j), temp = path + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out << rec.dump() << "\n";
        out.flush();
        if (!out) {
            std::remove(temp.c_str());
            throw Error(Error::Kind::Output, temp + ": cannot write the job's record");
        }
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        std::remove(temp.c_str());
        throw Error(Error::Kind::Output, path + ": cannot write the job's record (" + std::strerror(e) + ")");
    }
}

// ---------------------------------------------------------------------------------------------
// The log

std::string utcNow() {
    const auto now = std::chrono::system_clock::now();
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count();
    const std::time_t t = std::time_t(us / 1000000);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[96];
    std::snprintf(b, sizeof b, "%04d-%02d-%02dT%02d:%02d:%02d.%06dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                  tm.tm_hour, tm.tm_min, tm.tm_sec, int(us % 1000000));
    return b;
}

std::string hostName() {
    char b[256] = {};
    if (gethostname(b, sizeof b - 1) != 0) return "";
    return b;
}

// One JSON line per write(2) on a file opened O_APPEND: a line is never torn by a kill, and
// shards appending to one local file do not interleave.
class Log {
public:
    explicit Log(const std::string& path) : path_(path) {
        if (path.empty()) return;
        fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
        if (fd_ < 0) throw Error(Error::Kind::Output, path + ": cannot open the log (" + std::strerror(errno) + ")");
    }
    ~Log() {
        if (fd_ >= 0) ::close(fd_);
    }
    Log(const Log&) = delete;
    Log& operator=(const Log&) = delete;

    void append(const json& line) {
        if (fd_ < 0) return;
        const std::string text = line.dump() + "\n";
        const ssize_t n = ::write(fd_, text.data(), text.size());
        if (n != ssize_t(text.size()))
            throw Error(Error::Kind::Output, path_ + ": cannot append to the log (" +
                                                 (n < 0 ? std::string(std::strerror(errno)) : "short write") + ")");
    }

private:
    std::string path_;
    int fd_ = -1;
};

// ---------------------------------------------------------------------------------------------
// Running

// std::cout and std::cerr into strings while a job runs (and progress bars off).
class Captured {
public:
    explicit Captured(bool active) : active_(active) {
        if (!active_) return;
        out_ = std::cout.rdbuf(outText_.rdbuf());
        err_ = std::cerr.rdbuf(errText_.rdbuf());
        allowProgressBars(false);
    }
    ~Captured() {
        if (!active_) return;
        std::cout.rdbuf(out_);
        std::cerr.rdbuf(err_);
        allowProgressBars(true);
    }
    Captured(const Captured&) = delete;
    Captured& operator=(const Captured&) = delete;

private:
    bool active_;
    std::ostringstream outText_, errText_;
    std::streambuf* out_ = nullptr;
    std::streambuf* err_ = nullptr;
};

double steadySeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Result {
    std::string status;  // ok, skipped, failed
    std::string reason;  // why it ran or was skipped
    Outcome outcome;
    double seconds = 0;
    std::vector<std::string> outputs, warnings;
    std::string started, finished;
    std::vector<Stamp> inputStamps, outputStamps;  // for the record, when it ran and succeeded
};

Result runJob(const Job& j, bool force, bool verbose) {
    Result r;
    r.started = utcNow();
    if (!force) {
        if (const auto why = staleReason(j)) {
            r.reason = *why;
        } else {
            r.status = "skipped";
            r.reason = "up to date";
            r.finished = utcNow();
            return r;
        }
    } else {
        r.reason = "--force";
    }
    for (const auto& i : j.inputs)
        for (const auto& f : filesOf(i))
            if (auto s = stampOf(f)) r.inputStamps.push_back(*s);
    // The folders of its outputs are made (a manifest may spread its outputs over many).
    for (const auto& o : j.outputs) {
        const fs::path folder = fs::path(o).parent_path();
        std::error_code ec;
        if (!folder.empty() && !fs::is_directory(folder, ec) && !fs::create_directories(folder, ec) && ec) {
            r.outcome = {kOutput, "output", "cannot make the folder " + folder.string() + " of " + o + " (" + ec.message() + ")"};
            r.status = "failed";
            r.finished = utcNow();
            return r;
        }
    }
    chargeMemory(kInternal, "");
    takeWarnings();
    const double t0 = steadySeconds();
    {
        Captured capture(!verbose);
        r.outcome = runCommand(*j.command, std::vector<std::string>(j.args.begin() + 1, j.args.end()));
    }
    r.seconds = steadySeconds() - t0;
    r.warnings = takeWarnings();
    if (r.outcome.code != kOk && r.outcome.kind.empty())
        r.outcome = {r.outcome.code, "internal", j.args[0] + " ended with exit code " + std::to_string(r.outcome.code)};
    if (r.outcome.code == kOk)
        for (const auto& o : j.outputs) {
            const auto files = filesOf(o);
            if (files.empty() || (files.size() == 1 && !stampOf(files[0]))) {
                r.outcome = {kOutput, "output", j.args[0] + " reported success but " + o + " was not written" +
                                                    (j.declaredOutputs ? " (check the job's \"outputs\")" : "")};
                break;
            }
            for (const auto& f : files) r.outputStamps.push_back(*stampOf(f));
        }
    r.finished = utcNow();
    if (r.outcome.code == kOk)
        for (const auto& s : r.outputStamps) r.outputs.push_back(s.path);
    r.status = r.outcome.code == kOk ? "ok" : "failed";
    return r;
}

json logLine(const Job& j, const Result& r, const Shard& shard) {
    json l{{"id", j.id},
           {"status", r.status},
           {"reason", r.reason},
           {"command", j.args[0]},
           {"seconds", r.seconds},
           {"started", r.started},
           {"finished", r.finished},
           {"shard", std::to_string(shard.index) + "/" + std::to_string(shard.count)},
           {"host", hostName()},
           {"pid", ::getpid()}};
    l["error"] = r.status == "failed"
                     ? json{{"kind", r.outcome.kind}, {"message", r.outcome.message}, {"exit_code", r.outcome.code}}
                     : json(nullptr);
    l["outputs"] = r.outputs;
    l["warnings"] = r.warnings;
    return l;
}

json manifestLine(const Job& j) {
    json l{{"id", j.id}, {"args", j.args}};
    return l;
}

// The job's record (when it wrote outputs) and its log line, with the signals that end the
// process held until both are written: a job killed before this point is run again, one
// killed after it is skipped, and its log says which.
void commit(const Job& j, Result& r, Log& log, const Shard& shard) {
    SignalsHeld held;
    if (r.status == "ok" && !j.outputs.empty()) {
        try {
            writeSidecar(j, r.inputStamps, r.outputStamps, r.finished);
        } catch (const Error& e) {
            r.outcome = {kOutput, "output", e.what()};
            r.status = "failed";
        }
    }
    log.append(logLine(j, r, shard));
}

int runBatch(const Args& a, std::vector<Job> jobs, bool generated) {
    checkUnique(jobs, generated);
    const Shard shard = shardFrom(a);
    std::vector<const Job*> mine;
    for (std::size_t k = 0; k < jobs.size(); ++k)
        if (int(k % std::size_t(shard.count)) == shard.index) mine.push_back(&jobs[k]);
    if (a.has("list")) {
        refuseUnless(a, false, {"log", "force", "verbose", "json"}, "with --list (it runs nothing)");
        for (const Job* j : mine) std::cout << manifestLine(*j).dump() << "\n";
        return kOk;
    }
    const bool asJson = a.has("json"), quiet = a.has("quiet"), verbose = a.has("verbose"), force = a.has("force");
    Log log(a.get("log"));
    const double t0 = steadySeconds();
    int ok = 0, skipped = 0, failed = 0;
    double jobSeconds = 0;
    nlohmann::json failures = nlohmann::json::array();
    for (const Job* j : mine) {
        Result r = runJob(*j, force, verbose);
        commit(*j, r, log, shard);
        jobSeconds += r.seconds;
        if (r.status == "ok") ++ok;
        else if (r.status == "skipped") ++skipped;
        else {
            ++failed;
            failures.push_back({{"id", j->id}, {"kind", r.outcome.kind}, {"message", r.outcome.message},
                                {"exit_code", r.outcome.code}});
            if (!quiet) std::cerr << "envmap batch: job " << j->id << " failed: " << r.outcome.message << std::endl;
        }
        if (!quiet && !verbose)
            for (const auto& w : r.warnings) std::cerr << "envmap batch: job " << j->id << ": warning: " << w << std::endl;
    }
    const double wall = steadySeconds() - t0;
    if (asJson) {
        printJson({{"jobs", mine.size()},
                   {"ok", ok},
                   {"skipped", skipped},
                   {"failed", failed},
                   {"shard", {{"index", shard.index}, {"count", shard.count}, {"source", shard.source}}},
                   {"total_jobs", jobs.size()},
                   {"log", a.get("log")},
                   {"seconds", {{"wall", wall}, {"jobs", jobSeconds}, {"batch", std::max(0.0, wall - jobSeconds)}}},
                   {"failed_jobs", failures}});
    } else if (!quiet) {
        char b[64];
        std::snprintf(b, sizeof b, "%.2f s (%.2f s in the jobs)", wall, jobSeconds);
        std::cout << "envmap batch: " << mine.size() << " jobs";
        if (shard.count > 1) std::cout << " (shard " << shard.index << "/" << shard.count << " of " << jobs.size() << ")";
        std::cout << ": " << ok << " ok, " << skipped << " skipped, " << failed << " failed in " << b << "\n";
    }
    return failed > 0 ? kJobsFailed : kOk;
}

// ---------------------------------------------------------------------------------------------
// --report

struct Record {
    json line;
    std::size_t order = 0;  // position among all lines read, for equal times
};

int report(const Args& a) {
    if (a.positional().empty()) throw Error(Error::Kind::Usage, "--report needs one or more LOG files");
    std::map<std::string, Record> last;
    std::size_t lines = 0, malformed = 0;
    double jobSeconds = 0;
    std::string first, lastTime;
    std::map<std::string, int> attempts;
    for (const auto& path : a.positional()) {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw Error(Error::Kind::Input, path + ": cannot open the log (" + std::strerror(errno) + ")");
        std::string text;
        int number = 0;
        while (std::getline(in, text)) {
            ++number;
            if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
            json l;
            try {
                l = json::parse(text);
                if (!l.is_object() || !l.contains("id") || !l["id"].is_string() || !l.contains("status") ||
                    !l["status"].is_string())
                    throw std::runtime_error("not a job record");
            } catch (const std::exception&) {
                ++malformed;
                warn(path + ":" + std::to_string(number) + ": not a job record, left out", a.has("quiet"));
                continue;
            }
            ++lines;
            const std::string id = l["id"];
            ++attempts[id];
            if (l.value("status", "") != "skipped" && l.contains("seconds") && l["seconds"].is_number())
                jobSeconds += l["seconds"].get<double>();
            const std::string started = l.value("started", ""), finished = l.value("finished", "");
            if (!started.empty() && (first.empty() || started < first)) first = started;
            if (finished > lastTime) lastTime = finished;
            // The latest record of a job wins: by its finishing time, then by the order read.
            auto it = last.find(id);
            if (it == last.end() || finished >= it->second.line.value("finished", ""))
                last[id] = Record{l, lines};
        }
    }
    std::vector<std::string> missing;
    if (a.has("manifest"))
        for (const auto& j : readManifest(a.get("manifest")))
            if (!last.count(j.id)) missing.push_back(j.id);
    int ok = 0, skipped = 0, failed = 0;
    std::map<std::string, int> kinds;
    json failures = json::array();
    for (const auto& [id, rec] : last) {
        const std::string status = rec.line.value("status", "");
        if (status == "ok") ++ok;
        else if (status == "skipped") ++skipped;
        else {
            ++failed;
            const json err = rec.line.contains("error") && rec.line["error"].is_object() ? rec.line["error"] : json::object();
            ++kinds[err.value("kind", "unknown")];
            failures.push_back({{"id", id}, {"kind", err.value("kind", "unknown")}, {"message", err.value("message", "")},
                                {"exit_code", err.value("exit_code", 0)}});
        }
    }
    const bool bad = failed > 0 || !missing.empty();
    if (a.has("json")) {
        printJson({{"logs", a.positional()},
                   {"jobs", last.size() + missing.size()},
                   {"ok", ok},
                   {"skipped", skipped},
                   {"failed", failed},
                   {"missing", missing.size()},
                   {"records", lines},
                   {"malformed_lines", malformed},
                   {"retried", std::count_if(attempts.begin(), attempts.end(), [](const auto& p) { return p.second > 1; })},
                   {"errors_by_kind", kinds},
                   {"job_seconds", jobSeconds},
                   {"first_started", first},
                   {"last_finished", lastTime},
                   {"failed_jobs", failures},
                   {"missing_jobs", missing}});
    } else if (!a.has("quiet")) {
        char b[32];
        std::snprintf(b, sizeof b, "%.2f", jobSeconds);
        std::cout << "jobs: " << last.size() + missing.size() << " (" << ok << " ok, " << skipped << " skipped, " << failed
                  << " failed";
        if (a.has("manifest")) std::cout << ", " << missing.size() << " missing";
        std::cout << ")\nrecords: " << lines << " in " << a.positional().size() << " log"
                  << (a.positional().size() == 1 ? "" : "s");
        if (malformed) std::cout << " (" << malformed << " malformed lines left out)";
        std::cout << "\nseconds in jobs: " << b << "\n";
        if (!first.empty()) std::cout << "from " << first << " to " << lastTime << "\n";
        for (const auto& f : failures)
            std::cout << "failed: " << f["id"].get<std::string>() << " (" << f["kind"].get<std::string>() << ", exit "
                      << f["exit_code"].get<int>() << "): " << f["message"].get<std::string>() << "\n";
        for (const auto& m : missing) std::cout << "missing: " << m << "\n";
    }
    return bad ? kJobsFailed : kOk;
}

}  // namespace

std::vector<OptionSpec> batchOptions() { return spec(); }

int cmdBatch(const std::vector<std::string>& argv) {
    const auto sp = spec();
    Args a(argv, sp);
    if (a.has("help")) {
        std::cout << usageText(
            "envmap batch MANIFEST [--shard I/N] [--log FILE] [options]\n"
            "       envmap batch --glob PATTERN --out TEMPLATE --to F[,F...] [--size N[,N...]] [convert options] [options]\n"
            "       envmap batch --report LOG... [--manifest MANIFEST] [--json]",
            "Run many envmap jobs in this one process. MANIFEST holds one job a line (JSON Lines):\n"
            "  {\"id\": \"forest-cube\", \"args\": [\"convert\", \"in/forest.exr\", \"out/forest_cube.exr\", \"--to\", \"cube\"]}\n"
            "optionally with \"inputs\" (more files to check) and \"outputs\" (the files it writes, where they are\n"
            "not convert's, bake's or preview's OUT). A job whose outputs are up to date (a record\n"
            ".OUT.envmap-batch.json beside its first output holds the hash of its arguments and the files'\n"
            "stamps) is skipped. A failed job does not stop the others. Exit code: 0 when no job failed,\n"
            "7 when one did, 2/3/4 when the batch itself could not run (usage, manifest, log).",
            sp);
        return kOk;
    }
    if (a.has("report")) {
        for (const char* o : {"shard", "log", "force", "list", "verbose", "glob", "out", "to", "size"})
            if (a.has(o)) throw Error(Error::Kind::Usage, std::string("--") + o + " has no effect with --report");
        return report(a);
    }
    refuseUnless(a, false, {"manifest"}, "without --report");
    const bool generated = a.has("glob");
    if (!generated) {
        std::vector<std::string> passed{"out", "to", "size"};
        for (const auto& o : convertOptions())
            if (!ownedConvertOptions().count(o.name)) passed.push_back(o.name);
        for (const auto& o : passed)
            if (a.has(o)) throw Error(Error::Kind::Usage, "--" + o + " has no effect without --glob");
        if (a.positional().size() != 1) throw Error(Error::Kind::Usage, "batch needs one MANIFEST, or --glob (see --help)");
        return runBatch(a, readManifest(a.positional()[0]), false);
    }
    if (!a.positional().empty()) throw Error(Error::Kind::Usage, "--glob generates the jobs: give no MANIFEST with it");
    return runBatch(a, generateJobs(a), true);
}

}  // namespace envmap::cli
