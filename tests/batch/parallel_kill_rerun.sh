#!/usr/bin/env bash
# scripts/batch-parallel killed in the middle and run again (ctest batch.parallel_kill_rerun):
# a 200-job manifest of small conversions (two 32-texel lat-long maps from data/, five formats,
# sizes 8 to 46) through GNU parallel in 8 shards, the whole process group sent SIGTERM once
# about a fifth of the jobs are logged, then the same command again. Checks: every output
# exists exactly once (no temporaries, no strays) and is byte-identical to a single-process
# `envmap batch` of the same jobs; the rerun ran exactly the jobs the first run did not log as
# done and skipped exactly those it did; the merged report counts 200 done, none failed.
#   tests/batch/parallel_kill_rerun.sh ENVMAP SOURCE_DIR
# Exit 77 (ctest: skipped) when GNU parallel is not installed.
set -euo pipefail
envmap=${1:?usage: parallel_kill_rerun.sh ENVMAP SOURCE_DIR}
src=${2:?usage: parallel_kill_rerun.sh ENVMAP SOURCE_DIR}
if ! command -v parallel > /dev/null; then
    echo "GNU parallel is not installed (apt-get install parallel): skipped"
    exit 77
fi
# OpenEXR's capDate from SOURCE_DATE_EPOCH: the same conversion gives the same bytes.
export SOURCE_DATE_EPOCH=1700000000
work=$(mktemp -d "${TMPDIR:-/tmp}/envmap-batch-kill.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p "$work/in"
"$envmap" convert "$src/data/forest.exr" "$work/in/forest.exr" --to latlong --size 32 --quiet
"$envmap" convert "$src/data/courtyard.exr" "$work/in/courtyard.exr" --to latlong --size 32 --quiet
sizes=$(seq -s, 8 2 46)            # 20 sizes, all even (a lat-long's width must be)
formats=cube,latlong,sphere,paraboloid,octahedral
make_manifest() {  # OUTDIR: the 200 jobs writing there, generated and listed by envmap batch
    "$envmap" batch --glob "$work/in/*.exr" --out "$1/{stem}_{format}_{size}.exr" --to "$formats" \
        --size "$sizes" --filter area --threads 1 --list
}
make_manifest "$work/out" > "$work/manifest.jsonl"
make_manifest "$work/ref" > "$work/ref.jsonl"
n=$(wc -l < "$work/manifest.jsonl")
[[ $n == 200 ]] || fail "the manifest has $n jobs, not 200"

# The reference: every job in one process.
"$envmap" batch "$work/ref.jsonl" --log "$work/ref.log" --quiet || fail "the single-process run failed"

# First run, killed: the script, parallel and every shard are one process group.
setsid "$src/scripts/batch-parallel" -j 2 -s 8 -l "$work/logs1" "$work/manifest.jsonl" > "$work/run1.txt" 2>&1 &
group=$!
done_lines() { cat "$work"/logs1/*.jsonl 2> /dev/null | grep -c '"status":"ok"' || true; }
for _ in $(seq 1 3000); do
    (( $(done_lines) >= 40 )) && break
    kill -0 "$group" 2> /dev/null || break
    sleep 0.01
done
kill -TERM -- "-$group" 2> /dev/null || true
wait "$group" 2> /dev/null || true
sleep 0.2  # shards still ending on the signal
first=$(done_lines)
echo "first run: $first of 200 jobs logged done when killed"
(( first < 200 )) || fail "the first run finished before the kill (make the jobs larger)"
(( first > 0 )) || fail "no job was logged before the kill"

# The rerun: a fresh log folder, so that its records alone say what it did.
"$src/scripts/batch-parallel" -j 2 -s 8 -l "$work/logs2" "$work/manifest.jsonl" > "$work/run2.txt" 2>&1 ||
    { cat "$work/run2.txt" >&2; fail "the rerun did not finish every job"; }
grep -q "^jobs: 200 (" "$work/run2.txt" || { cat "$work/run2.txt" >&2; fail "the rerun's report does not count 200 jobs"; }

python3 - "$work" << 'PY'
import filecmp, json, os, sys
work = sys.argv[1]
def records(folder):
    out = []
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name)) as f:
            out += [json.loads(line) for line in f if line.strip()]
    return out
manifest = [json.loads(l) for l in open(os.path.join(work, "manifest.jsonl"))]
ids = {j["id"] for j in manifest}
run1, run2 = records(os.path.join(work, "logs1")), records(os.path.join(work, "logs2"))
done1 = {r["id"] for r in run1 if r["status"] == "ok"}
ran2 = [r["id"] for r in run2 if r["status"] == "ok"]
skipped2 = [r["id"] for r in run2 if r["status"] == "skipped"]
failed = [r for r in run1 + run2 if r["status"] == "failed"]
problems = []
if failed: problems.append(f"{len(failed)} failed records, the first: {failed[0]}")
if len(ran2) != len(set(ran2)) or len(skipped2) != len(set(skipped2)): problems.append("a job has two records in the rerun")
if set(skipped2) != done1: problems.append(f"the rerun skipped {len(skipped2)} jobs, the first run finished {len(done1)}")
if set(ran2) & done1: problems.append(f"the rerun recomputed finished jobs: {sorted(set(ran2) & done1)[:3]}")
if set(ran2) | set(skipped2) != ids: problems.append(f"{len(ids - set(ran2) - set(skipped2))} jobs have no rerun record")
out, ref = os.path.join(work, "out"), os.path.join(work, "ref")
names = sorted(os.listdir(out))
visible = [n for n in names if not n.startswith(".")]
hidden = [n for n in names if n.startswith(".")]
expected = sorted(os.path.basename(j["args"][2]) for j in manifest)
if visible != expected: problems.append(f"outputs differ from the manifest's: {sorted(set(visible) ^ set(expected))[:5]}")
records_ = [n for n in hidden if n.endswith(".envmap-batch.json")]
strays = [n for n in hidden if not n.endswith(".envmap-batch.json")]
if strays: problems.append(f"files left behind: {strays[:5]}")
if len(records_) != 200: problems.append(f"{len(records_)} job records, not 200")
differ = [n for n in expected if not filecmp.cmp(os.path.join(out, n), os.path.join(ref, n), shallow=False)]
if differ: problems.append(f"{len(differ)} outputs differ from the single-process run: {differ[:3]}")
print(f"rerun: {len(ran2)} recomputed, {len(skipped2)} skipped; {len(visible)} outputs byte-identical to the reference")
if problems:
    print("FAIL: " + "; ".join(problems), file=sys.stderr)
    sys.exit(1)
PY
