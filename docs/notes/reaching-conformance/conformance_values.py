"""Expected values for tests/engine/plan/filters_test.cpp: the algorithm verified on the reference
logs (filters_check.smooth) applied to a synthetic series both sides can generate."""
import numpy as np
from filters_check import smooth
n, dt = 60, 0.02
i = np.arange(n); x = np.sin(1.7 * i * dt) + 0.3 * i * dt + 0.05 * np.cos(7.3 * i)
specs = [('lowpass', dict(cutoff_hz=5.0)), ('butterworth', dict(cutoff_hz=8.0, order=4)),
         ('butterworth', dict(cutoff_hz=3.0, order=1)), ('moving_average', dict(window=5)),
         ('savgol', dict(window=7, polyorder=2))]
for kind, k in specs:
    y = smooth(kind, x, dt, **k)
    print(kind, k, ', '.join('%.17g' % y[j] for j in [0, 1, 5, 30, 58, 59]))
