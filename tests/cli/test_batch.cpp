// `envmap batch`: manifest errors name their line and run nothing, shards are deterministic,
// disjoint and balanced (also from Slurm's array variables), jobs whose outputs are up to date
// are skipped and a changed input, output or argument runs them again, a failed job does not
// stop the others (exit 7), jobs print nothing of their own, and --report merges logs.
#include "support/cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using envmap::test::q;
using envmap::test::readText;
using envmap::test::Result;
using envmap::test::TempDir;
constexpr auto envmapRun = envmap::test::runEnvmap;

const std::string kSample = ENVMAP_SOURCE_DIR "/data/forest.exr";

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// A small lat-long input (32 x 16), so that each job takes milliseconds.
std::string smallInput(const TempDir& dir, const std::string& name = "in.exr") {
    const std::string path = dir / name;
    const Result r = envmapRun("convert " + q(kSample) + " " + q(path) + " --to latlong --size 32 --quiet", dir);
    EXPECT_EQ(r.code, 0) << r.err;
    return path;
}

std::string job(const std::string& id, const std::vector<std::string>& args) {
    return json{{"id", id}, {"args", args}}.dump() + "\n";
}

std::string convertJob(const std::string& id, const std::string& in, const std::string& out, int size,
                       const std::string& to = "cube") {
    return job(id, {"convert", in, out, "--to", to, "--size", std::to_string(size)});
}

std::vector<json> logLines(const std::string& path) {
    std::vector<json> out;
    std::istringstream in(readText(path));
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) out.push_back(json::parse(line));
    return out;
}

// id -> status of the records of one run (the last `count` lines of the log).
std::map<std::string, std::string> statuses(const std::string& log, std::size_t count) {
    const auto lines = logLines(log);
    std::map<std::string, std::string> out;
    for (std::size_t i = lines.size() - std::min(count, lines.size()); i < lines.size(); ++i)
        out[lines[i]["id"]] = lines[i]["status"];
    return out;
}

}  // namespace

TEST(Batch, ManifestErrorsNameTheLineAndRunNothing) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string good = convertJob("a", in, dir / "a.exr", 8);
    struct Case {
        std::string line, expect;
    };
    const std::vector<Case> cases{
        {"{\"id\": \"b\", \"args\": [\"convert\", \n", "not valid JSON"},
        {"[\"convert\"]\n", "a job is a JSON object"},
        {"{\"args\": [\"info\", \"x.exr\"]}\n", "needs an \"id\""},
        {"{\"id\": \"b\"}\n", "needs \"args\""},
        {"{\"id\": \"b\", \"args\": [\"convert\", 3]}\n", "only strings"},
        {"{\"id\": \"b\", \"args\": [\"prefilter\", \"x.exr\"]}\n", "\"prefilter\" is not a command a job can run"},
        {"{\"id\": \"b\", \"args\": [\"batch\", \"m.jsonl\"]}\n", "\"batch\" is not a command a job can run"},
        {"{\"id\": \"b\", \"args\": [\"convert\", \"x.exr\", \"y.exr\", \"--too\", \"cube\"]}\n", "unknown option --too"},
        {"{\"id\": \"b\", \"arg\": [\"info\", \"x.exr\"]}\n", "unknown key \"arg\""},
        {convertJob("a", in, dir / "other.exr", 8), "the id \"a\" is already used at"},
        {convertJob("b", in, dir / "a.exr", 16), "is also written by the job \"a\""},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.line);
        const std::string manifest = dir / "m.jsonl";
        writeText(manifest, good + "\n" + c.line);  // the bad job on line 3
        const Result r = envmapRun("batch " + q(manifest) + " --log " + q(dir / "log.jsonl"), dir);
        EXPECT_EQ(r.code, 3) << r.err;
        EXPECT_NE(r.err.find(manifest + ":3: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(dir / "a.exr")) << "a job ran although the manifest is bad";
        EXPECT_FALSE(fs::exists(dir / "log.jsonl"));
    }
    const Result missing = envmapRun("batch " + q(dir / "none.jsonl"), dir);
    EXPECT_EQ(missing.code, 3);
    EXPECT_NE(missing.err.find("cannot open the manifest"), std::string::npos) << missing.err;
}

TEST(Batch, ShardsAreDeterministicDisjointAndBalanced) {
    TempDir dir;
    std::string manifest;
    for (int i = 0; i < 23; ++i) {
        const std::string n = std::to_string(i);
        manifest += convertJob("job" + n, dir / "in.exr", dir / ("o" + n + ".exr"), 8);
    }
    writeText(dir / "m.jsonl", manifest);
    const int n = 4;
    std::set<std::string> all;
    std::size_t smallest = 1000, largest = 0;
    for (int i = 0; i < n; ++i) {
        const std::string shard = " --shard " + std::to_string(i) + "/" + std::to_string(n);
        const Result r = envmapRun("batch " + q(dir / "m.jsonl") + " --list" + shard, dir);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_EQ(envmapRun("batch " + q(dir / "m.jsonl") + " --list" + shard, dir).out, r.out) << "not deterministic";
        std::istringstream lines(r.out);
        std::string line;
        std::size_t count = 0;
        while (std::getline(lines, line)) {
            const std::string id = json::parse(line)["id"];
            EXPECT_TRUE(all.insert(id).second) << id << " is in two shards";
            // Job k of the manifest goes to shard k mod N.
            EXPECT_EQ(std::stoi(id.substr(3)) % n, i) << id;
            ++count;
        }
        smallest = std::min(smallest, count);
        largest = std::max(largest, count);
    }
    EXPECT_EQ(all.size(), 23u);
    EXPECT_LE(largest - smallest, 1u);

    // Slurm's array variables, for --array=4-10:2 (tasks 4, 6, 8, 10): task 6 is shard 1/4.
    setenv("SLURM_ARRAY_TASK_ID", "6", 1);
    setenv("SLURM_ARRAY_TASK_MIN", "4", 1);
    setenv("SLURM_ARRAY_TASK_STEP", "2", 1);
    setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
    const Result slurm = envmapRun("batch " + q(dir / "m.jsonl") + " --list", dir);
    setenv("SLURM_ARRAY_TASK_ID", "7", 1);
    const Result offRange = envmapRun("batch " + q(dir / "m.jsonl") + " --list", dir);
    unsetenv("SLURM_ARRAY_TASK_ID");
    unsetenv("SLURM_ARRAY_TASK_MIN");
    unsetenv("SLURM_ARRAY_TASK_STEP");
    unsetenv("SLURM_ARRAY_TASK_COUNT");
    ASSERT_EQ(slurm.code, 0) << slurm.err;
    EXPECT_EQ(slurm.out, envmapRun("batch " + q(dir / "m.jsonl") + " --list --shard 1/4", dir).out);
    EXPECT_EQ(offRange.code, 2);
    EXPECT_NE(offRange.err.find("not on the array's range"), std::string::npos) << offRange.err;

    for (const char* bad : {"4/4", "1", "a/3", "0/0", "-1/3"}) {
        const Result r = envmapRun("batch " + q(dir / "m.jsonl") + " --list --shard " + bad, dir);
        EXPECT_EQ(r.code, 2) << bad;
        EXPECT_NE(r.err.find("shard"), std::string::npos) << r.err;
    }
}

TEST(Batch, RerunSkipsUpToDateJobsAndRunsChangedOnes) {
    TempDir dir;
    const std::string in = smallInput(dir), other = smallInput(dir, "other.exr");
    const std::string manifest = dir / "m.jsonl", log = dir / "log.jsonl";
    writeText(manifest, convertJob("a", in, dir / "out/a.exr", 8) + convertJob("b", in, dir / "out/b.exr", 8, "sphere") +
                            convertJob("c", other, dir / "out/c_%.exr", 8));
    const Result first = envmapRun("batch " + q(manifest) + " --log " + q(log), dir);
    ASSERT_EQ(first.code, 0) << first.err;
    EXPECT_EQ(statuses(log, 3), (std::map<std::string, std::string>{{"a", "ok"}, {"b", "ok"}, {"c", "ok"}}));
    EXPECT_TRUE(fs::exists(dir / "out/.a.exr.envmap-batch.json"));
    EXPECT_TRUE(fs::exists(dir / "out/c_+X.exr"));
    EXPECT_EQ(logLines(log)[2]["outputs"].size(), 6u) << "the six faces of c_%.exr";
    const auto stamp = fs::last_write_time(dir / "out/a.exr");

    const Result again = envmapRun("batch " + q(manifest) + " --log " + q(log), dir);
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_EQ(statuses(log, 3), (std::map<std::string, std::string>{{"a", "skipped"}, {"b", "skipped"}, {"c", "skipped"}}));
    EXPECT_EQ(fs::last_write_time(dir / "out/a.exr"), stamp) << "a skipped job rewrote its output";

    // A newer input reruns the jobs reading it; a missing output (one face) its job.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fs::last_write_time(in, fs::file_time_type::clock::now());
    fs::remove(dir / "out/c_-Z.exr");
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    EXPECT_EQ(statuses(log, 3), (std::map<std::string, std::string>{{"a", "ok"}, {"b", "ok"}, {"c", "ok"}}));
    const auto lines = logLines(log);
    EXPECT_NE(lines[lines.size() - 3]["reason"].get<std::string>().find("input"), std::string::npos) << lines[lines.size() - 3];
    EXPECT_NE(lines.back()["reason"].get<std::string>().find("c_-Z.exr is missing"), std::string::npos) << lines.back();
    EXPECT_TRUE(fs::exists(dir / "out/c_-Z.exr"));

    // --force runs every job.
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log) + " --force", dir).code, 0);
    EXPECT_EQ(statuses(log, 3), (std::map<std::string, std::string>{{"a", "ok"}, {"b", "ok"}, {"c", "ok"}}));
}

TEST(Batch, ChangedArgumentsRunTheJobAgain) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string manifest = dir / "m.jsonl", log = dir / "log.jsonl";
    writeText(manifest, convertJob("a", in, dir / "a.exr", 8) + convertJob("b", in, dir / "b.exr", 8));
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    const std::string before = readText(dir / "b.exr");
    writeText(manifest, convertJob("a", in, dir / "a.exr", 8) + convertJob("b", in, dir / "b.exr", 16));
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    EXPECT_EQ(statuses(log, 2), (std::map<std::string, std::string>{{"a", "skipped"}, {"b", "ok"}}));
    EXPECT_EQ(logLines(log).back()["reason"], "its options changed");
    EXPECT_NE(readText(dir / "b.exr"), before);
    const Result info = envmapRun("info " + q(dir / "b.exr") + " --json", dir);
    EXPECT_EQ(json::parse(info.out)["size"], 16) << info.out;
}

TEST(Batch, FailedJobDoesNotStopTheOthers) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string manifest = dir / "m.jsonl", log = dir / "log.jsonl";
    writeText(manifest, convertJob("a", in, dir / "a.exr", 8) + convertJob("missing", dir / "none.exr", dir / "m.exr", 8) +
                            convertJob("odd", in, dir / "odd.exr", 9, "latlong") + convertJob("d", in, dir / "d.exr", 8));
    const Result r = envmapRun("batch " + q(manifest) + " --log " + q(log), dir);
    EXPECT_EQ(r.code, 7) << r.err;
    EXPECT_EQ(statuses(log, 4), (std::map<std::string, std::string>{
                                    {"a", "ok"}, {"missing", "failed"}, {"odd", "failed"}, {"d", "ok"}}));
    const auto lines = logLines(log);
    EXPECT_EQ(lines[1]["error"]["kind"], "input");
    EXPECT_EQ(lines[1]["error"]["exit_code"], 3);
    EXPECT_NE(lines[1]["error"]["message"].get<std::string>().find("none.exr"), std::string::npos);
    EXPECT_EQ(lines[2]["error"]["kind"], "usage");
    EXPECT_EQ(lines[2]["error"]["exit_code"], 2);
    EXPECT_TRUE(lines[0]["error"].is_null());
    EXPECT_TRUE(fs::exists(dir / "d.exr"));
    EXPECT_FALSE(fs::exists(dir / ".m.exr.envmap-batch.json")) << "a failed job left a record";
    EXPECT_NE(r.err.find("job missing failed"), std::string::npos) << r.err;
    // The jobs' own "written" lines stay off stdout: only the summary is there.
    EXPECT_EQ(r.out, r.out.substr(0, r.out.find('\n') + 1)) << r.out;
    EXPECT_NE(r.out.find("4 jobs: 2 ok, 0 skipped, 2 failed"), std::string::npos) << r.out;

    // --json: the summary as an object; the failed jobs run again (and fail again).
    const Result j = envmapRun("batch " + q(manifest) + " --json --quiet", dir);
    EXPECT_EQ(j.code, 7);
    const json s = json::parse(j.out);
    EXPECT_EQ(s["ok"], 0);
    EXPECT_EQ(s["skipped"], 2);
    EXPECT_EQ(s["failed"], 2);
    EXPECT_EQ(s["failed_jobs"][0]["id"], "missing");
    EXPECT_TRUE(j.err.empty()) << j.err;

    // --verbose lets a job print what it writes.
    writeText(manifest, convertJob("e", in, dir / "e.exr", 8));
    const Result v = envmapRun("batch " + q(manifest) + " --verbose", dir);
    EXPECT_EQ(v.code, 0);
    EXPECT_NE(v.out.find(dir / "e.exr" + "\n"), std::string::npos) << v.out;
}

TEST(Batch, ReportMergesShardLogs) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string manifest = dir / "m.jsonl";
    std::string jobs;
    for (int i = 0; i < 6; ++i) jobs += convertJob("j" + std::to_string(i), in, dir / ("o" + std::to_string(i) + ".exr"), 8);
    jobs += convertJob("bad", dir / "none.exr", dir / "bad.exr", 8);
    writeText(manifest, jobs);
    // Shard 0 of 2 (j0 j2 j4 bad), and shard 1 twice (j1 j3 j5: ok, then skipped).
    EXPECT_EQ(envmapRun("batch " + q(manifest) + " --shard 0/2 --log " + q(dir / "s0.jsonl") + " --quiet", dir).code, 7);
    EXPECT_EQ(envmapRun("batch " + q(manifest) + " --shard 1/2 --log " + q(dir / "s1.jsonl") + " --quiet", dir).code, 0);
    EXPECT_EQ(envmapRun("batch " + q(manifest) + " --shard 1/2 --log " + q(dir / "s1.jsonl") + " --quiet", dir).code, 0);
    const std::string logs = q(dir / "s0.jsonl") + " " + q(dir / "s1.jsonl");
    const Result r = envmapRun("batch --report " + logs + " --json", dir);
    EXPECT_EQ(r.code, 7) << r.err;
    json s = json::parse(r.out);
    EXPECT_EQ(s["jobs"], 7);
    EXPECT_EQ(s["ok"], 3);       // j0 j2 j4 (their last records)
    EXPECT_EQ(s["skipped"], 3);  // j1 j3 j5
    EXPECT_EQ(s["failed"], 1);
    EXPECT_EQ(s["records"], 10);
    EXPECT_EQ(s["retried"], 3);
    EXPECT_EQ(s["errors_by_kind"]["input"], 1);
    EXPECT_EQ(s["failed_jobs"][0]["id"], "bad");

    // The missing input provided, the failed job's later record wins; with the manifest, a job
    // without any record is missing.
    ASSERT_EQ(envmapRun("convert " + q(in) + " " + q(dir / "none.exr") + " --to latlong --quiet", dir).code, 0);
    EXPECT_EQ(envmapRun("batch " + q(manifest) + " --shard 0/2 --log " + q(dir / "s0.jsonl") + " --quiet", dir).code, 0);
    s = json::parse(envmapRun("batch --report " + logs + " --json", dir).out);
    EXPECT_EQ(s["failed"], 0);
    EXPECT_EQ(s["ok"], 1);
    writeText(manifest, jobs + convertJob("new", in, dir / "new.exr", 8));
    const Result withManifest = envmapRun("batch --report " + logs + " --manifest " + q(manifest), dir);
    EXPECT_EQ(withManifest.code, 7);
    EXPECT_NE(withManifest.out.find("jobs: 8 (1 ok, 6 skipped, 0 failed, 1 missing)"), std::string::npos) << withManifest.out;
    EXPECT_NE(withManifest.out.find("missing: new"), std::string::npos) << withManifest.out;

    // A torn or foreign line is left out with a warning; a missing log is an input error.
    std::ofstream(dir / "s1.jsonl", std::ios::app) << "{\"id\": \"j1\", \"stat\n";
    const Result torn = envmapRun("batch --report " + logs, dir);
    EXPECT_EQ(torn.code, 0) << torn.err;
    EXPECT_NE(torn.err.find("s1.jsonl:7: not a job record"), std::string::npos) << torn.err;
    EXPECT_EQ(envmapRun("batch --report " + q(dir / "none.jsonl"), dir).code, 3);
    EXPECT_EQ(envmapRun("batch --report", dir).code, 2);
}

TEST(Batch, GlobGeneratesConvertJobs) {
    TempDir dir;
    smallInput(dir, "a.exr");
    smallInput(dir, "b.exr");
    const std::string glob = q(dir / "*.exr");
    const Result r = envmapRun("batch --glob " + glob + " --out " + q(dir / "out/{stem}_{format}_{size}.{ext}") +
                                   " --to cube,latlong --size 8,16 --filter area --list",
                               dir);
    ASSERT_EQ(r.code, 0) << r.err;
    std::istringstream lines(r.out);
    std::string line;
    std::vector<json> jobs;
    while (std::getline(lines, line)) jobs.push_back(json::parse(line));
    ASSERT_EQ(jobs.size(), 8u);
    EXPECT_EQ(jobs[0]["id"], dir / "out/a_cube_8.exr");
    EXPECT_EQ(jobs[0]["args"], (json{"convert", dir / "a.exr", dir / "out/a_cube_8.exr", "--to", "cube", "--size", "8",
                                     "--filter", "area"}));
    EXPECT_EQ(jobs[7]["id"], dir / "out/b_latlong_16.exr");

    const Result run = envmapRun("batch --glob " + glob + " --out " + q(dir / "out/{stem}_{format}.exr") +
                                     " --to sphere --size 8 --json",
                                 dir);
    ASSERT_EQ(run.code, 0) << run.err;
    EXPECT_EQ(json::parse(run.out)["ok"], 2);
    EXPECT_TRUE(fs::exists(dir / "out/a_sphere.exr"));

    const Result same = envmapRun("batch --glob " + glob + " --out " + q(dir / "out/x_{format}.exr") + " --to cube --list", dir);
    EXPECT_EQ(same.code, 2);
    EXPECT_NE(same.err.find("is also written by the job"), std::string::npos) << same.err;
    const Result unknown = envmapRun("batch --glob " + glob + " --out " + q(dir / "{base}.exr") + " --to cube --list", dir);
    EXPECT_EQ(unknown.code, 2);
    EXPECT_NE(unknown.err.find("unknown placeholder {base}"), std::string::npos) << unknown.err;
    EXPECT_EQ(envmapRun("batch --glob " + q(dir / "*.none") + " --out x.exr --to cube --list", dir).code, 3);
    const Result noGlob = envmapRun("batch " + q(dir / "m.jsonl") + " --filter area", dir);
    EXPECT_EQ(noGlob.code, 2);
    EXPECT_NE(noGlob.err.find("--filter has no effect without --glob"), std::string::npos) << noGlob.err;
}

// Outputs found from other commands' options: analyze --maps PREFIX writes four files, which
// the record holds; info writes none, so it runs every time.
TEST(Batch, AnalyzeMapsAreOutputsAndInfoAlwaysRuns) {
    TempDir dir;
    const std::string in = smallInput(dir);
    const std::string manifest = dir / "m.jsonl", log = dir / "log.jsonl";
    writeText(manifest, job("maps", {"analyze", "--format", "sphere", "--size", "16", "--maps", dir / "a/sphere"}) +
                            job("info", {"info", in}));
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    EXPECT_EQ(logLines(log)[0]["outputs"].size(), 4u) << logLines(log)[0];
    EXPECT_TRUE(fs::exists(dir / "a/.sphere_solid_angle.exr.envmap-batch.json"));
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    EXPECT_EQ(statuses(log, 2), (std::map<std::string, std::string>{{"maps", "skipped"}, {"info", "ok"}}));
    fs::remove(dir / "a/sphere_anisotropy.png");
    ASSERT_EQ(envmapRun("batch " + q(manifest) + " --log " + q(log), dir).code, 0);
    EXPECT_EQ(statuses(log, 2), (std::map<std::string, std::string>{{"maps", "ok"}, {"info", "ok"}}));
}
