#!/usr/bin/python3
"""Write scenarios/data/noisy_reach.sklog.npz: a hand-taught-like joint recording of the 2-link
arm (1.0 m / 0.8 m links), the smooth minimum-jerk move from q = (34.4°, 57.3°) to
(60°, 30°) over 2 s, sampled every 0.01 s (201 samples, Nyquist 50 Hz), with deterministic
measurement noise of 0.6° standard deviation on each joint plus a 0.3° 40 Hz hum. Channels
`q` (rad) and `tip` (m, forward kinematics of the noisy q).

The noise comes from a fixed splitmix64 stream (sum of 12 uniforms − 6 ≈ a unit normal), so the
file's arrays are the same on every machine and numpy version. Needs numpy:
    /usr/bin/python3 tools/make_noisy_recording.py [OUT]
"""
import math
import sys

import numpy as np

MASK = (1 << 64) - 1


def splitmix64(state):
    """Yield uniforms in [0, 1) from the splitmix64 sequence started at `state`."""
    while True:
        state = (state + 0x9E3779B97F4A7C15) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        z ^= z >> 31
        yield (z >> 11) / float(1 << 53)


def normals(count, seed):
    u = splitmix64(seed)
    return np.array([sum(next(u) for _ in range(12)) - 6.0 for _ in range(count)])


def minimum_jerk(s):
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenarios/data/noisy_reach.sklog.npz"
    dt, samples, duration = 0.01, 201, 2.0
    t = np.arange(samples) * dt
    q0 = np.radians([34.4, 57.3])
    q1 = np.radians([60.0, 30.0])
    s = minimum_jerk(np.clip(t / duration, 0.0, 1.0))
    q = q0[None, :] + s[:, None] * (q1 - q0)[None, :]
    noise = np.radians(0.6) * normals(2 * samples, seed=2026).reshape(samples, 2)
    hum = np.radians(0.3) * np.sin(2 * math.pi * 40.0 * t)[:, None] * np.array([[1.0, -1.0]])
    q = q + noise + hum
    q[0] = q0  # the recording starts at rest at the initial pose
    tip = np.column_stack([
        1.0 * np.cos(q[:, 0]) + 0.8 * np.cos(q[:, 0] + q[:, 1]),
        1.0 * np.sin(q[:, 0]) + 0.8 * np.sin(q[:, 0] + q[:, 1]),
    ])
    meta = "\n".join([
        "schema_version = 1",
        'producer = "make_noisy_recording"',
        "",
        "[channels]",
        "",
        "[channels.q]",
        'unit = "rad"',
        'label = "joint angle (noisy recording)"',
        'columns = ["j1", "j2"]',
        "",
        "[channels.tip]",
        'unit = "m"',
        'label = "tip position (noisy recording)"',
        'columns = ["x", "y"]',
        "",
    ])
    np.savez(out, time=t, q=q, tip=tip, __meta__=np.array(meta))
    print("%s: %d samples every %g s" % (out, samples, dt))


if __name__ == "__main__":
    main()
