"""Benchmark of BagWriter.write (not collected by pytest: run it directly).

    PYTHONPATH=/work/main /tmp/venv/bin/python tests/bag/bench_bag_writer.py [N] [SIZE] [COMPRESSION]

Reports messages/s and us/write for SIZE-byte payloads on 4 topics, and the peak RSS growth
while writing (flat memory = streaming).
"""

from __future__ import annotations

import resource
import sys
import tempfile
import time
from pathlib import Path

from spacecraft_sim.bag import BagWriter, check_bag


def rss_mib() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    compression = sys.argv[3] if len(sys.argv) > 3 and sys.argv[3] != "none" else None
    payload = bytes(range(256)) * (size // 256 + 1)
    payload = payload[:size]
    topics = ["/a", "/b", "/c", "/d"]
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bench"
        rss0 = rss_mib()
        peak = rss0
        with BagWriter(bag, compression=compression) as w:
            for t in topics:
                w.add_topic(t, "std_msgs/msg/String")
            t0 = time.perf_counter()
            write = w.write
            for i in range(n):
                write(topics[i & 3], payload, 1_000_000_000 + i * 1000)
                if i % 200_000 == 0:
                    peak = max(peak, rss_mib())
            dt = time.perf_counter() - t0
            peak = max(peak, rss_mib())
        t1 = time.perf_counter()
        rep = check_bag(bag)
        dt_check = time.perf_counter() - t1
        mb = rep.mcap_path.stat().st_size / 2**20
    print(
        f"{n} x {size} B ({compression or 'uncompressed'}): {n / dt:,.0f} msg/s, {dt / n * 1e6:.2f} us/write, "
        f"file {mb:.1f} MiB, RSS {rss0:.1f} -> peak {peak:.1f} MiB; check_bag {dt_check:.1f} s ok={rep.ok}"
    )


if __name__ == "__main__":
    main()
