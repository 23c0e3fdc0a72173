#!/usr/bin/env bash
# `mpirun -np N sightline eval` against the single process: mpi_eval_test.sh SIGHTLINE SOURCE WORK
#
# 1. exp3 --quick (150 nodes, 4 queries, every stage: roadmap, shared weighting, shared queries,
#    pictures) as one process, then under mpirun -np 1, 2 and 3 (oversubscribed on this 2-core
#    machine): the outputs identical timings aside (compare_outputs.py), the roadmap and edge
#    weights cached byte for byte the same, and a second 2-rank run from the warm cache too.
# 2. A 2 x 2 sweep as one 2-rank job: the same table (sweep.md, sweep.csv) as one process's.
#    `roadmap weigh` over 3 ranks writes the single process's weights file, byte for byte, and
#    `roadmap build` over 2 and 3 ranks the single process's roadmap.
# 3. A rank with bad input (an MPMD job whose rank 1 names a missing dataset), a rank given a bad
#    option, and a rank killed: the job ends (no hang: each under `timeout`) with a non-zero exit,
#    rank 0 names the failing rank, and no output is left.
set -euo pipefail
sightline=$1 source=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
dataset=$source/datasets/exp3_s_channel
# CI runs as root; any number of ranks on this machine.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# No network interfaces are needed between ranks of one machine (and some containers have none).
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
mpirun=(mpirun --oversubscribe)
rm -rf "$work" && mkdir -p "$work"
eval_args=(eval "$dataset" --quick --threads 1)

fail() { echo "FAIL: $*" >&2; exit 1; }
same_cache() {
  for f in "$work/single-cache"/*; do
    cmp "$f" "$2/$(basename "$f")" || fail "$1: cache file $(basename "$f") differs"
  done
}

"$sightline" "${eval_args[@]}" -o "$work/single" --cache "$work/single-cache" > "$work/single.txt"
for n in 1 2 3; do
  timeout 120 "${mpirun[@]}" -np $n "$sightline" "${eval_args[@]}" -o "$work/np$n" \
    --cache "$work/np$n-cache" > "$work/np$n.txt" || fail "mpirun -np $n: exit $?"
  python3 "$here/compare_outputs.py" "$work/single" "$work/np$n" || fail "mpirun -np $n: outputs"
  same_cache "np$n" "$work/np$n-cache"
  # The summary printed once (rank 0), the same as the single process's (timings aside).
  diff <(sed 's/; [0-9.e+-]* s$//' "$work/single.txt" | sed "s|$work/single|OUT|") \
    <(sed 's/; [0-9.e+-]* s$//' "$work/np$n.txt" | sed "s|$work/np$n|OUT|") ||
    fail "mpirun -np $n: printed summary"
done
# Warm cache: the ranks load the roadmap and weights rank 0 found.
timeout 120 "${mpirun[@]}" -np 2 "$sightline" "${eval_args[@]}" -o "$work/warm" \
  --cache "$work/np2-cache" > /dev/null || fail "warm cache: exit $?"
"$sightline" "${eval_args[@]}" -o "$work/warm-single" --cache "$work/single-cache" > /dev/null
python3 "$here/compare_outputs.py" "$work/warm-single" "$work/warm" || fail "warm cache: outputs"

# A sweep (2 x 2 points) as one 2-rank job: the same table and reports as one process's.
sweep=(--no-pictures --sweep lambda=0.5,0.9 --sweep epsilon=0.005,0.01)
"$sightline" "${eval_args[@]}" "${sweep[@]}" -o "$work/sweep1" > /dev/null
timeout 120 "${mpirun[@]}" -np 2 "$sightline" "${eval_args[@]}" "${sweep[@]}" -o "$work/sweep2" \
  > /dev/null || fail "sweep -np 2: exit $?"
[ "$(grep -c '^| exp3_s_channel' "$work/sweep1/sweep.md")" -eq 4 ] || fail "sweep: not 4 rows"
for f in sweep.md sweep.csv; do
  cmp "$work/sweep1/$f" "$work/sweep2/$f" || fail "sweep -np 2: $f differs"
done
for point in lambda-0.5_epsilon-0.005 lambda-0.9_epsilon-0.01; do
  python3 "$here/compare_outputs.py" "$work/sweep1/$point" "$work/sweep2/$point" ||
    fail "sweep -np 2: $point"
done

# roadmap weigh: the weights file of 3 ranks byte-identical to one process's, and plan reuses it.
robot=(--robot "$source/datasets/robots/crs_a465/crs_a465.urdf"
  --mount "$source/datasets/robots/crs_a465/mount.yaml")
scene=(--env "$dataset/scene/pillar.ply" --env "$dataset/scene/panel.ply")
"$sightline" roadmap build "${robot[@]}" "${scene[@]}" --nodes 400 --k 10 --screen fov \
  --target 0.02,0.01,1.8 --threads 1 -o "$work/rm.slr" > /dev/null
# roadmap build: its candidates' and bridges' collision checks shared, the same file on 2 and 3
# ranks (the scene folder's caches made by rank 0 first, then read by the others).
"$sightline" scene build --scan "$dataset/scans/view_1.pcd" --target 0.02,0.01,1.8 \
  -o "$work/cell" > /dev/null
build=(roadmap build "${robot[@]}" --scene "$work/cell" "${scene[@]}" --nodes 300 --k 8
  --screen fov --target 0.02,0.01,1.8 --threads 1)
"$sightline" "${build[@]}" -o "$work/rm-cell1.slr" > /dev/null
for n in 2 3; do
  timeout 120 "${mpirun[@]}" -np $n "$sightline" "${build[@]}" -o "$work/rm-cell$n.slr" \
    > "$work/rm-cell$n.txt" || fail "roadmap build -np $n: exit $?"
  cmp "$work/rm-cell1.slr" "$work/rm-cell$n.slr" || fail "roadmap build -np $n: roadmap differs"
  [ "$(grep -c '^wrote ' "$work/rm-cell$n.txt")" -eq 1 ] || fail "roadmap build -np $n: output"
done
grep -q "bridges joining components ([1-9]" "$work/rm-cell3.txt" ||
  fail "roadmap build: no bridge was checked (the shared bridge batches untested)"
weigh=(roadmap weigh "${robot[@]}" "${scene[@]}" --roadmap "$work/rm.slr"
  --mesh "$dataset/scene/panel.ply" --target 0.02,0.01,1.8 --threads 1)
"$sightline" "${weigh[@]}" -o "$work/w1.weights" > /dev/null
timeout 120 "${mpirun[@]}" -np 3 "$sightline" "${weigh[@]}" -o "$work/w3.weights" > /dev/null ||
  fail "roadmap weigh -np 3: exit $?"
cmp "$work/w1.weights" "$work/w3.weights" || fail "roadmap weigh -np 3: weights differ"
"$sightline" plan "${robot[@]}" "${scene[@]}" --roadmap "$work/rm.slr" \
  --mesh "$dataset/scene/panel.ply" --target 0.02,0.01,1.8 --weights "$work/w3.weights" \
  --start-node 0 --goal-node 200 --planner static -o "$work/p.json" --json | grep -q '"reused": true' ||
  fail "plan did not reuse the weights of roadmap weigh"

# Failures end the job with a message, a non-zero exit and no outputs.
expect_failure() {  # name, expected message, command...
  local name=$1 message=$2 rc=0
  shift 2
  timeout 120 "$@" > "$work/$name.out" 2> "$work/$name.err" || rc=$?
  [ $rc -ne 0 ] || fail "$name: exit 0"
  [ $rc -ne 124 ] || fail "$name: the job hung (timeout)"
  grep -q -- "$message" "$work/$name.err" || { cat "$work/$name.err" >&2; fail "$name: message"; }
  [ ! -e "$work/$name/results.json" ] && [ ! -e "$work/$name/report.md" ] ||
    fail "$name: an output was written"
  if [ -d "$work/$name" ]; then  # nothing staged left behind either (only the cache folder)
    leftovers=$(find "$work/$name" -mindepth 1 -maxdepth 1 ! -name cache | wc -l)
    [ "$leftovers" -eq 0 ] || { ls -la "$work/$name" >&2; fail "$name: staged files left"; }
  fi
  rm -rf "$work/$name" "$work/$name-cache"
  echo "$name: exit $rc, $(head -c 200 "$work/$name.err" | tr '\n' ' ')"
}
expect_failure bad-shard "rank 1 of 2: .*missing" "${mpirun[@]}" \
  -np 1 "$sightline" "${eval_args[@]}" -o "$work/bad-shard" : \
  -np 1 "$sightline" eval "$work/missing" --quick --threads 1 -o "$work/bad-shard"
expect_failure bad-option "rank 2 of 3" "${mpirun[@]}" \
  -np 2 "$sightline" "${eval_args[@]}" -o "$work/bad-option" : \
  -np 1 "$sightline" "${eval_args[@]}" --queries 0 -o "$work/bad-option"
# A rank killed in the middle of its work: mpirun ends the others.
cat > "$work/kill-rank-1.sh" <<SCRIPT
#!/usr/bin/env bash
if [ "\$OMPI_COMM_WORLD_RANK" = 1 ]; then
  "$sightline" "\$@" & pid=\$!
  sleep 0.5; kill -9 \$pid; wait \$pid
else
  exec "$sightline" "\$@"
fi
SCRIPT
chmod +x "$work/kill-rank-1.sh"
expect_failure killed "" "${mpirun[@]}" -np 2 "$work/kill-rank-1.sh" "${eval_args[@]}" \
  --queries 40 -o "$work/killed" --cache "$work/killed-cache"
echo "mpi_eval_test: passed"
