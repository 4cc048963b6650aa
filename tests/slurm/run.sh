#!/usr/bin/env bash
# The render farm on a real scheduler: starts a private single-node Slurm
# (munged, slurmctld and slurmd from Debian's munge and slurm-wlm, with their
# own socket, ports, configuration and state under one temporary folder),
# submits deploy/slurm/render-array.sh as a 4-task array job for a short
# render, waits for it, stitches the frames into an MP4, and checks the
# frames byte for byte against one local run. Stops exactly the daemons it
# started and removes its folder, also when it fails.
#
# Needs root (slurmd runs jobs as their user), and the packages
# slurm-wlm munge ffmpeg. Called by .ci/run; by hand: sudo bash tests/slurm/run.sh
# INBETWEEN names the binary to use (default: builds target/debug/inbetween).
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)

say() { echo "slurm test: $*"; }
fail() { echo "slurm test FAILED: $*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || fail "needs root (slurmd and munged are started here)"
for tool in munged slurmctld slurmd sbatch scontrol sinfo ffprobe setpriv; do
  command -v "$tool" >/dev/null || fail "$tool is missing: apt-get install slurm-wlm munge ffmpeg"
done
[ -r /etc/munge/munge.key ] || fail "/etc/munge/munge.key is missing (it comes with the munge package)"

if [ -z "${INBETWEEN:-}" ]; then
  cargo build --locked --quiet --bin inbetween
  target_dir=${CARGO_TARGET_DIR:-target}
  case "$target_dir" in
    /*) ;;                              # absolute: as it is
    *) target_dir="$repo/$target_dir" ;; # relative: to the repository, where cargo put it
  esac
  INBETWEEN="$target_dir/debug/inbetween"
fi
INBETWEEN=$(realpath "$INBETWEEN")
export INBETWEEN

# Everything lives here; 755 so the munge user can reach its own folder.
work=$(mktemp -d /tmp/inbetween-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    # not `wait`: munged is not our child
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$status" != 0 ]; then
    for log in "$work"/*.log; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 30 "$log"; }
    done
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT

# Two free TCP ports for slurmctld and slurmd.
free_port() {
  local port
  while :; do
    port=$((20000 + RANDOM % 20000))
    # bash's /dev/tcp: a connection means something listens there already
    if ! (echo >"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then echo "$port"; return; fi
  done
}
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))

# --- munge ----------------------------------------------------------------
mkdir -p "$work/munge"
chown munge:munge "$work/munge"
chmod 755 "$work/munge" # munged wants its socket folder open to all (the socket is how clients reach it)
socket="$work/munge/munge.socket"
setpriv --reuid=munge --regid=munge --init-groups \
  /usr/sbin/munged --foreground --socket="$socket" --key-file=/etc/munge/munge.key \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
  --log-file="$work/munge/munged.log" >"$work/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start"
munge --socket="$socket" -n | unmunge --socket="$socket" >/dev/null || fail "munge does not round-trip"
say "munged up (pid ${pids[0]})"

# --- slurm ----------------------------------------------------------------
host=${HOSTNAME%%.*}
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
# No cgroup.conf beside it: with none, slurmd on 22.05 starts without cgroups.
cat >"$SLURM_CONF" <<EOF
ClusterName=inbetween-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=render Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >/dev/null 2>&1 &
pids+=($!)
say "slurmctld (pid ${pids[1]}) and slurmd (pid ${pids[2]}) on ports $ctld_port, $slurmd_port"
up=""
for _ in $(seq 100); do
  if sinfo -h -N -o "%t" 2>/dev/null | grep -qE "^idle"; then up=yes; break; fi
  sleep 0.2
done
[ -n "$up" ] || fail "the node did not come up: $(sinfo -N 2>&1)"
say "node $host idle"

# --- the render -----------------------------------------------------------
file="$repo/assets/pendulum-chain.json"
render_opts=(--frames 0..39 --size 160x90 --interp cubic)
frames="$work/frames"
mkdir -p "$frames"
started=$(date +%s)
# One CPU a task (the script asks for 4, more than a CI machine may have),
# so the four tasks run side by side on a small node.
timeout 180 sbatch --wait --quiet --array=0-3 --cpus-per-task=1 --output="$work/task-%a.log" \
  "$repo/deploy/slurm/render-array.sh" "$file" "$frames" "${render_opts[@]}" \
  || fail "the array job failed or timed out: $(squeue -a 2>&1; cat "$work"/task-*.log 2>/dev/null)"
say "array job done in $(( $(date +%s) - started )) s"
for k in 0 1 2 3; do
  grep -q "shard $k/4 (SLURM_ARRAY_TASK_ID=$k" "$work/task-$k.log" \
    || fail "task $k did not take slice $k/4: $(cat "$work/task-$k.log")"
done
grep -h "^shard" "$work"/task-*.log

"$INBETWEEN" render "$file" "${render_opts[@]}" --out "$work/local" 2>/dev/null
count=$(find "$work/local" -name 'frame_*.png' | wc -l)
[ "$count" = 40 ] || fail "the local run wrote $count frames, not 40"
for f in "$work"/local/frame_*.png; do
  cmp -s "$f" "$frames/$(basename "$f")" || fail "$(basename "$f") differs from the local run"
done
[ "$(find "$frames" -name 'frame_*.png' | wc -l)" = 40 ] || fail "the shards wrote other frames than 0..39"
say "40 frames of 4 shards equal one local run byte for byte"

"$INBETWEEN" stitch "$frames" --video "$work/film.mp4"
got=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames,r_frame_rate,width,height \
  -of csv=p=0 "$work/film.mp4")
[ "$got" = "160,90,30/1,40" ] || fail "the stitched video is $got, not 160,90,30/1,40"
say "stitched: $got (width, height, rate, frames)"
say "passed"
