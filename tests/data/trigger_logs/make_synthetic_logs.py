#!/usr/bin/env python3
"""Writes the synthetic stress trigger logs of this folder (docs/trigger.md "Shipped logs").
Deterministic (fixed seeds): rerunning it reproduces the committed files byte for byte.
Format: docs/trigger.md "Trigger log"."""
import random

HEADER = "seq,host_ns,uncertainty_ns,device_ns,source,quality"
BASE_NS = 1_000_000_000_000  # host time of the first pulse as "recorded"; replay shifts it anyway
PERIOD_NS = 10_000_000       # 100 Hz


def write(name, times, lost=()):
    """times: pulse host times; lost: indices whose events the recorder lost (a seq gap)."""
    with open(name, "w") as f:
        f.write(HEADER + "\n")
        for seq, t in enumerate(times):
            if seq in lost:
                continue
            f.write(f"{seq},{t},0,-1,simulated,scheduled\n")


def jitter():
    rng = random.Random(9001)
    times = []
    for k in range(300):
        j = rng.gauss(0, 30_000)            # 30 us sigma
        if k % 37 == 11:
            j += 400_000                     # an occasional 0.4 ms late pulse
        times.append(BASE_NS + k * PERIOD_NS + int(j))
    write("jitter-100hz.csv", times)


def bursts():
    # 100 Hz; every 50th pulse starts a burst of 5 pulses 4 ms apart, then 100 Hz resumes.
    times, t = [], BASE_NS
    for k in range(300):
        times.append(t)
        t += 4_000_000 if k % 50 in (10, 11, 12, 13) else PERIOD_NS
    write("bursts-100hz.csv", times)


def double_rate():
    # 1 s at 100 Hz, 1 s at 200 Hz (2x), 1 s at 100 Hz.
    times, t = [], BASE_NS
    for k in range(400):
        times.append(t)
        t += PERIOD_NS // 2 if 100 <= k < 300 else PERIOD_NS
    write("rate-2x.csv", times)


def gap():
    # 100 Hz with a 50 ms gap (four pulses never made: no seq gap), and later three events lost
    # by the recorder (a seq gap: the pulses happened, the cameras exposed on them).
    times, t = [], BASE_NS
    for k in range(300):
        times.append(t)
        t += 50_000_000 if k == 120 else PERIOD_NS
    write("gap-50ms.csv", times, lost={200, 201, 202})


if __name__ == "__main__":
    jitter()
    bursts()
    double_rate()
    gap()
