#!/usr/bin/env bash
# slurm-down.sh - stop the daemons started by slurm-up.sh, by their PID files. Idempotent.
# Leaves packages, /etc/slurm/slurm.conf and logs in place.
set -uo pipefail
RUN_DIR=${SLURM_RUN_DIR:-/run/scallop-slurm}

log() { echo "[slurm-down] $*" >&2; }

# live, non-zombie process with the expected name (PID 1 here reaps orphans lazily)
pid_alive() {
    local pid=$1 comm=$2
    [ -n "$pid" ] && [ -r "/proc/$pid/stat" ] || return 1
    [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ] || return 1
    [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$comm" ]
}

stop_pidfile() {  # name pidfile (name = process comm)
    local name=$1 pf=$2 pid
    if [ ! -s "$pf" ]; then log "$name: no pid file ($pf)"; return 0; fi
    pid=$(cat "$pf")
    if ! pid_alive "$pid" "$name"; then
        log "$name: not running (stale pid $pid)"; rm -f "$pf"; return 0
    fi
    log "$name: stopping pid $pid"
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do pid_alive "$pid" "$name" || break; sleep 0.2; done
    if pid_alive "$pid" "$name"; then
        log "$name: still alive after 10s, sending SIGKILL"
        kill -KILL "$pid" 2>/dev/null || true
        sleep 0.5
    fi
    rm -f "$pf"
}

# slurmd first (it kills running job steps), then the controller, then munge.
stop_pidfile slurmd    "$RUN_DIR/slurmd.pid"
stop_pidfile slurmctld "$RUN_DIR/slurmctld.pid"
stop_pidfile munged    /run/munge/munged.pid
rm -f "$RUN_DIR/munged.pid"
exit 0
