#!/usr/bin/env bash
# Stop the single-node test cluster started by tests/slurm/cluster.sh:
# cancel every job, then stop slurmd, slurmctld and munged.
# Safe to run when nothing (or only part of it) is running.
# Set KEEP_MUNGE=1 to leave munged running.
set -uo pipefail

export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin:${PATH:-}"
export SLURM_CONF=/etc/slurm/slurm.conf
RUN_DIR=/run/slurm-navrec

log() { echo "[slurm-stop] $*" >&2; }

[[ "$(id -u)" == 0 ]] || { log "ERROR: must run as root"; exit 1; }

# shellcheck source=tests/slurm/procs.sh
source "$(dirname "${BASH_SOURCE[0]}")/procs.sh"

# pids of daemon $2: the one in pidfile $1 (if it is that program) plus any
# process with exactly that name.
daemon_pids() {
    local f="$1" name="$2" pid
    {
        if [[ -s "$f" ]]; then
            pid="$(tr -dc '0-9' <"$f")"
            if [[ -n "$pid" ]] && alive "$pid" &&
               [[ "$(cat "/proc/$pid/comm" 2>/dev/null)" == "$name" ]]; then
                echo "$pid"
            fi
        fi
        live_pgrep "$name"
    } | sort -u
}

stop_daemon() {
    local f="$1" name="$2" pids i
    pids="$(daemon_pids "$f" "$name" | tr '\n' ' ')"
    if [[ -z "${pids// /}" ]]; then
        log "$name not running"
        return 0
    fi
    log "stopping $name (pid $pids)"
    # shellcheck disable=SC2086
    kill -TERM $pids 2>/dev/null || true
    local left=1 p
    for ((i = 0; i < 50; i++)); do
        left=0
        for p in $pids; do if alive "$p"; then left=1; fi; done
        [[ $left == 0 ]] && break
        sleep 0.2
    done
    if [[ $left == 1 ]]; then
        log "$name did not exit on SIGTERM; sending SIGKILL"
        # shellcheck disable=SC2086
        kill -KILL $pids 2>/dev/null || true
    fi
    rm -f "$f" "$RUN_DIR/$name.stamp"
}

# Cancel all jobs while slurmctld can still do it, and give the steps a
# moment to go away.
if command -v scontrol >/dev/null && timeout 10 scontrol ping 2>/dev/null | grep -q 'is UP'; then
    jobs="$(timeout 10 squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')"
    if [[ -n "${jobs// /}" ]]; then
        log "cancelling jobs: $jobs"
        # shellcheck disable=SC2086
        timeout 20 scancel $jobs 2>/dev/null || true
        for ((i = 0; i < 30; i++)); do
            [[ -z "$(timeout 10 squeue -h -o %A 2>/dev/null)" ]] && break
            sleep 0.5
        done
    fi
fi

stop_daemon /run/slurmd.pid slurmd
# Job steps whose slurmd is gone (e.g. slurmctld was already dead).
stray="$(live_pgrep slurmstepd | tr '\n' ' ')"
if [[ -n "${stray// /}" ]]; then
    log "killing leftover slurmstepd (pid $stray)"
    # shellcheck disable=SC2086
    kill -KILL $stray 2>/dev/null || true
fi
stop_daemon /run/slurmctld.pid slurmctld
if [[ "${KEEP_MUNGE:-0}" != 1 ]]; then
    stop_daemon /run/munge/munged.pid munged
fi
log "stopped"
