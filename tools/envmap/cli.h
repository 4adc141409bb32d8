// The CLI's shared layer: argument parsing, exit codes, progress, JSON output and the
// subcommand table. All printing in the project happens in tools/.
//
// Exit codes (documented in README.md and `envmap --help`):
//   0 success                     4 an output could not be written
//   1 internal error (a bug)      5 unsupported here (back-end not built or not available)
//   2 usage error                 6 numeric policy tripped (--nan error)
//   3 input error (missing, corrupt or wrongly shaped file, malformed scene)
//   7 envmap batch: at least one job failed (each job's own code is in its log line)
#pragma once

#include <envmap/error.h>
#include <envmap/io.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace envmap::cli {

enum Exit : int { kOk = 0, kInternal = 1, kUsage = 2, kInput = 3, kOutput = 4, kUnsupported = 5, kNumeric = 6,
            kJobsFailed = 7 };
int exitCodeFor(Error::Kind kind);

// Options of one subcommand: `--name value`, `--name=value` or a bare `--flag`.
struct OptionSpec {
    std::string name;       // without the dashes
    bool takesValue = true;
    std::string help;
    std::string metavar = "V";
};

class Args {
public:
    // Throws Error(Usage) for unknown options or a missing value.
    Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& spec);

    bool has(const std::string& name) const { return values_.count(name) > 0; }
    std::string get(const std::string& name, const std::string& fallback = "") const;
    int getInt(const std::string& name, int fallback) const;
    double getDouble(const std::string& name, double fallback) const;
    // Comma-separated doubles, exactly `count` of them.
    std::vector<double> getDoubles(const std::string& name, std::size_t count) const;
    const std::vector<std::string>& positional() const { return positional_; }

private:
    std::map<std::string, std::string> values_;
    std::vector<std::string> positional_;
};

std::string usageText(const std::string& synopsis, const std::string& description,
                      const std::vector<OptionSpec>& spec);

// A progress bar on stderr when it is a terminal (and not under --json or --quiet); no-op otherwise.
// A one-line progress bar on stderr when it is a terminal: the phase ("reading",
// "converting", "writing"), a bar, the percentage, the elapsed time and an estimate of the
// time left, fitted to the terminal's width ($COLUMNS, else the tty's, else 80 columns; the bar
// shrinks first, then the estimate, so a 40-column terminal still gets one line).
class Progress {
public:
    Progress(std::string label, bool enabled);
    ~Progress();
    // Returns true (continue); usable as ConvertOptions::progress.
    bool operator()(double fraction);
    std::function<bool(double)> callback();
    // Starts a new phase on the same line: its fraction restarts at 0, the elapsed time not.
    void phase(std::string label);
    void finish();

    // The line shown for `fraction` of a phase that has run `inPhase` seconds, `elapsed` since
    // the start, at most `columns` wide (the estimate extrapolates the phase's own rate).
    static std::string line(const std::string& label, double fraction, double elapsed, double inPhase, int columns);

private:
    void draw(double fraction);
    std::string label_;
    bool enabled_;
    int lastPermille_ = -1;
    double lastDraw_ = -1;
    std::size_t lastWidth_ = 0;
    bool finished_ = false;
    bool drawn_ = false;
    double start_ = 0, phaseStart_ = 0;
};

// Wall-clock phases: lap() gives the seconds since the last lap (or the construction).
class Stopwatch {
public:
    Stopwatch();
    double lap();

private:
    double last_;
};
// Seconds since this process started (the kernel's start time: 10 ms resolution), so that a
// report includes the dynamic loader's and static constructors' share.
double secondsSinceProcessStart();

bool stderrIsTerminal();
// The version of the shape of every --json output, printed as its "schema" key: raised when a
// key changes meaning or goes away. A failed command with --json prints
// {"error": {"kind", "message", "exit_code"}, "schema"} on stdout besides the text on stderr.
// 2: "warnings" in every object, null for absent values (was "").
inline constexpr int kJsonSchema = 2;
// Prints an object with "schema" and "warnings" (every warning of this run, also those --quiet
// kept off stderr) added, and empty strings made null: a value that is absent reads as null
// in every command's output.
void printJson(const nlohmann::json& j);
// What a command wrote, in one form for every command: each file's path on its own line on
// stdout (so that `out=$(envmap convert ...)` holds the paths).
void printWritten(const std::vector<std::string>& files);
// A usage error naming the first of `options` given on the command line, when `applies` is
// false: an option that would have no effect is refused, not ignored ("--plot has no effect
// without --compare").
void refuseUnless(const Args& a, bool applies, std::initializer_list<const char*> options, const std::string& why);
// The items of a comma-separated option value ("cube,latlong"), empty ones dropped.
std::vector<std::string> splitList(const std::string& s);
// "envmap: warning: ..." on stderr unless `silent` (--quiet); kept for --json's "warnings".
void warn(const std::string& message, bool silent = false);
// The warnings recorded since the last call (or the start), which are forgotten: `batch` takes
// each job's own this way.
std::vector<std::string> takeWarnings();
// Whether Progress may draw at all (default true): `batch` turns it off while a job runs.
void allowProgressBars(bool allowed);
// The warnings a write can raise: values clamped to half or clipped to 8 bits, alpha left out,
// stale temporaries of killed runs removed. Not printed when `quiet`.
// `clipHint` names what avoids the 8-bit clipping, where the command has it.
void warnWriteReport(const WriteReport& report, bool quiet, const char* clipHint = nullptr);

// What a failed allocation (std::bad_alloc) is charged to until the next call: the input
// being read (kInput, "reading 'in.exr'") or the size the options ask for (kUsage, "the
// output of --to cube --size 12000"). dispatch() turns the failure into that exit code and a
// message naming the request and, for envmap::OutOfMemory, the bytes that were needed; with
// no charge made (or kInternal) it is an internal error.
void chargeMemory(Exit code, std::string request);
// "9.6 GB", "512.0 KB", "100 bytes" (decimal units).
std::string byteText(double bytes);

// Subcommands: name, one-line summary, entry point, and its options (so that `batch` can find
// a job's positional arguments without running it).
struct Command {
    const char* name;
    const char* summary;
    int (*run)(const std::vector<std::string>& args);
    std::vector<OptionSpec> (*options)() = nullptr;  // null: the command cannot be a batch job
};
const std::vector<Command>& commands();
// "  name      summary" lines, the summaries aligned (at column 12 at least).
std::string commandList(const std::vector<Command>& table);
// How one run of a command ended: its exit code and, when it threw, the error's kind
// ("usage", "input", ... as in --json's "error") and message. An exception other than
// envmap::Error is an internal error; std::bad_alloc is charged as chargeMemory() says.
struct Outcome {
    int code = kOk;
    std::string kind;     // empty when the command returned normally
    std::string message;
    bool unexpected = false;  // an exception other than envmap::Error or std::bad_alloc
};
Outcome runCommand(const Command& command, const std::vector<std::string>& args);
// Runs the command of `table` named by args[0] with the remaining arguments: its exit code, or
// the code of the error it threw, printed as "PROGRAM NAME: error: ..."; kUsage for an
// unknown command.
int dispatch(const char* program, const std::vector<Command>& table, const std::vector<std::string>& args);
// `code`, or kOutput (with "PROGRAM: error: cannot write to the standard output" on stderr)
// when what was printed on stdout could not be written (a full disk, a closed pipe) and `code`
// is kOk. dispatch() applies it to every command.
int checkStdout(const std::string& program, int code);

// Entry points (one file each: cmd_<name>.cpp).
int cmdConvert(const std::vector<std::string>& args);
int cmdInfo(const std::vector<std::string>& args);
int cmdAnalyze(const std::vector<std::string>& args);
int cmdBake(const std::vector<std::string>& args);
int cmdPreview(const std::vector<std::string>& args);
int cmdBatch(const std::vector<std::string>& args);
int cmdIbl(const std::vector<std::string>& args);
// Their options (the spec each parses its arguments with).
std::vector<OptionSpec> convertOptions();
std::vector<OptionSpec> infoOptions();
std::vector<OptionSpec> analyzeOptions();
std::vector<OptionSpec> bakeOptions();
std::vector<OptionSpec> previewOptions();
std::vector<OptionSpec> batchOptions();
std::vector<OptionSpec> iblOptions();

}  // namespace envmap::cli
