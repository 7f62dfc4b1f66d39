# Process helpers shared by cluster.sh and stop.sh (sourced, not run).

# Is pid $1 a live process (not gone, not a zombie)? PID 1 on this VM is its init, which
# reaps orphaned zombies (e.g. the intermediate process of each daemon's double fork) only
# lazily, so /proc/PID alone is no test.
alive() {
    local st
    st="$(awk '/^State:/ {print $2}' "/proc/$1/status" 2>/dev/null || true)"
    [[ -n "$st" && "$st" != Z && "$st" != X ]]
}

# Live processes named exactly $1.
live_pgrep() {
    local p
    for p in $(pgrep -x "$1" || true); do
        if alive "$p"; then echo "$p"; fi
    done
}
