#!/usr/bin/env python3
"""The naive peer of `navrec replay --save` (issue 25): the official `mcap` reader and
`rerun-sdk` (the viewer's version), one `log` call per recorded message. It logs each
recording's robot pose, obstacles, planner outputs and events under
/n<N>/s<seed>/<approach>, as navrec's replay groups them, into one .rrd.

    python3 benches/naive_replay.py OUT.rrd FILE.mcap...

benches/replay_vs_peer.py times it against `navrec replay --save` on the same files, in
turn, in one run; docs/PERFORMANCE.md has the figures."""
import json
import sys

import rerun as rr
from mcap.reader import make_reader


def replay(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        entity = None
        for _, channel, message in reader.iter_messages():
            if channel.topic.startswith("/foxglove/"):
                continue
            m = json.loads(message.data)
            if channel.topic == "/run/config":
                entity = f"n{m['obstacles']}/s{m['seed']}/{m['approach']}"
                continue
            if entity is None or "t" not in m:
                continue
            rr.set_time("step", sequence=m.get("step", 0))
            rr.set_time("t", duration=m["t"])
            if channel.topic == "/robot/state":
                rr.log(f"{entity}/robot", rr.Points2D([[m["x"], m["y"]]], radii=0.25))
                rr.log(f"{entity}/speed", rr.Scalars(m["speed"]))
            elif channel.topic == "/world/obstacles":
                obs = m["obstacles"]
                rr.log(
                    f"{entity}/obstacles",
                    rr.Points2D([[o["x"], o["y"]] for o in obs], radii=[o["radius"] for o in obs]),
                )
            elif channel.topic == "/planner/decision":
                rr.log(f"{entity}/deviation_deg", rr.Scalars(m["final_deviation_deg"]))
                rr.log(f"{entity}/accel_mps2", rr.Scalars(m["final_accel"]))
            elif channel.topic == "/events":
                rr.log(f"{entity}/events", rr.TextLog(f"{m['kind']}: {m.get('detail', '')}"))


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: naive_replay.py OUT.rrd FILE.mcap...")
    rr.init("navrec_naive_replay")
    rr.save(sys.argv[1])
    for path in sys.argv[2:]:
        replay(path)
    rr.disconnect()


if __name__ == "__main__":
    main()
