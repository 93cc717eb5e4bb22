#!/usr/bin/env bash
# A real single-node Slurm cluster runs a tiny sweep as a job array; the
# collected table must equal the local parallel run's bit for bit (CSV and
# Arrow files compared byte for byte).
#
# Installs slurm-wlm and munge (Debian packages) when missing, starts munged,
# slurmctld and slurmd by hand (no systemd here), submits the array with
# `sbatch --wait`, collects, compares, and stops the daemons it started.
# Every wait has a timeout; a failure prints the reason and the logs.
# Facts and pitfalls: shared/notes/slurm.md. Needs root and target/debug/emvib.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
emvib=${EMVIB_BIN:-$root/target/debug/emvib}
sweep=models/sweeps/quarter_car_tiny.toml
work=$(mktemp -d /tmp/emvib_slurm.XXXXXX)
t0=$(date +%s)
step() { echo "-- slurm sweep: $* ($(( $(date +%s) - t0 )) s)"; }
started=()
stop_daemons() {
    for pf in "${started[@]}"; do
        [ -f "$pf" ] && kill "$(cat "$pf")" 2>/dev/null || true
    done
}
fail() {
    echo "slurm sweep: FAILED: $*" >&2
    for f in /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log "$work"/slurm/slurm/*.out; do
        [ -f "$f" ] && { echo "---- $f (last lines)" >&2; tail -n 20 "$f" >&2; }
    done
    stop_daemons
    exit 1
}
trap 'fail "interrupted or failed at line $LINENO"' ERR

[ -x "$emvib" ] || fail "$emvib not built (cargo build first)"
[ "$(id -u)" = 0 ] || fail "needs root to start Slurm"

if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    step "installing slurm-wlm and munge"
    timeout 300 apt-get update -qq >/dev/null || fail "apt-get update"
    DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -qq slurm-wlm munge >/dev/null \
        || fail "apt-get install slurm-wlm munge"
fi

host=$(hostname -s)
getent hosts "$host" >/dev/null || echo "127.0.1.1 $host" >>/etc/hosts
# Stop daemons a previous run of this script left (by their pid files).
for pf in /run/slurm/slurmd.pid /run/slurm/slurmctld.pid; do
    if [ -f "$pf" ]; then kill "$(cat "$pf")" 2>/dev/null || true; rm -f "$pf"; fi
done
sleep 0.5
mkdir -p /etc/slurm /run/munge /run/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
chown munge:munge /run/munge
# A DRAIN state survives restarts in StateSaveLocation: start clean.
rm -f /var/spool/slurmctld/node_state* /var/spool/slurmctld/job_state* /var/spool/slurmctld/resv_state*
mem=$(free -m | awk '/^Mem:/ { print int($2 * 0.5) }')
cat >/etc/slurm/slurm.conf <<CONF
ClusterName=emvibci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

step "starting munged, slurmctld, slurmd"
if ! pgrep -u munge munged >/dev/null; then
    runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
    started+=(/run/munge/munged.pid)
fi
slurmctld || fail "slurmctld did not start"
started+=(/run/slurm/slurmctld.pid)
slurmd || fail "slurmd did not start"
started+=(/run/slurm/slurmd.pid)
timeout 60 bash -c "until sinfo -h -n $host -o %T 2>/dev/null | grep -qE '^(idle|mixed)'; do sleep 0.5; done" \
    || fail "node $host not idle after 60 s: $(sinfo -h -o '%T %E' 2>&1)"

step "local parallel run"
timeout 300 "$emvib" sweep "$sweep" --out "$work/local" --quiet || fail "local sweep run"

step "job array"
"$emvib" sweep "$sweep" --out "$work/slurm" --slurm >/dev/null || fail "writing the job script"
script="$work/slurm/quarter_car_tiny.sbatch"
timeout 300 sbatch --wait --quiet "$script" || fail "sbatch --wait: a task failed or timed out"
"$emvib" sweep "$sweep" --out "$work/slurm" --collect >/dev/null || fail "collect: missing task results"

step "comparing tables"
for f in quarter_car_tiny.csv quarter_car_tiny.arrow; do
    cmp "$work/local/$f" "$work/slurm/$f" || fail "$f differs between the local run and the job array"
done
trap - ERR
stop_daemons
rm -rf "$work"
echo "slurm sweep: job-array table equals the local parallel run bit for bit; $(( $(date +%s) - t0 )) s"
