"""Reproduce the q_ref of the joint_track__* reference logs: smoothing + resampling (numpy only)."""
import numpy as np, sys
import os
R = os.path.join(os.path.dirname(os.path.abspath(__file__)), '../../../../shared/reference/reaching/')

def lfilter(b, a, x, zi):
    # transposed direct form II, a[0] == 1
    n = max(len(a), len(b)); b = np.r_[b, np.zeros(n - len(b))]; a = np.r_[a, np.zeros(n - len(a))]
    z = zi.copy(); y = np.empty_like(x)
    for i, xi in enumerate(x):
        yi = b[0] * xi + z[0]
        for k in range(n - 2):
            z[k] = b[k + 1] * xi + z[k + 1] - a[k + 1] * yi
        z[n - 2] = b[n - 1] * xi - a[n - 1] * yi
        y[i] = yi
    return y

def lfilter_zi(b, a):
    n = max(len(a), len(b)); b = np.r_[b, np.zeros(n - len(b))]; a = np.r_[a, np.zeros(n - len(a))]
    comp = np.zeros((n - 1, n - 1)); comp[0, :] = -a[1:]; comp[1:, :-1] += np.eye(n - 2)
    IminusA = np.eye(n - 1) - comp.T
    B = b[1:] - a[1:] * b[0]
    return np.linalg.solve(IminusA, B)

def filtfilt(b, a, x, padlen=None):
    n = max(len(a), len(b))
    if padlen is None: padlen = 3 * n
    ext = np.r_[2 * x[0] - x[padlen:0:-1], x, 2 * x[-1] - x[-2:-padlen - 2:-1]]
    zi = lfilter_zi(b, a)
    y = lfilter(b, a, ext, zi * ext[0])
    y = lfilter(b, a, y[::-1], zi * y[-1])[::-1]
    return y[padlen:len(y) - padlen] if padlen > 0 else y

def butter(order, fc, dt):
    wa = 2 / dt * np.tan(np.pi * fc * dt)
    k = np.arange(order)
    poles = wa * np.exp(1j * (np.pi * (2 * k + 1) / (2 * order) + np.pi / 2))
    fs2 = 2 / dt
    zp = (fs2 + poles) / (fs2 - poles)
    a = np.real(np.poly(zp)); b = np.real(np.poly(-np.ones(order)))
    b = b * (np.sum(a) / np.sum(b))
    return b, a

def lowpass(fc, dt):
    rc = 1 / (2 * np.pi * fc); al = dt / (rc + dt)
    return np.array([al]), np.array([1.0, -(1 - al)])

def savgol_kernel(w, p):
    m = w // 2; z = np.arange(-m, m + 1)
    A = np.vander(z, p + 1, increasing=True)
    return np.linalg.pinv(A)[0]

def fir_conv(x, h, mode):
    m = len(h) // 2
    if mode == 'odd':
        ext = np.r_[2 * x[0] - x[m:0:-1], x, 2 * x[-1] - x[-2:-m - 2:-1]]
    elif mode == 'reflect':   # scipy 'mirror' / numpy reflect
        ext = np.pad(x, m, mode='reflect')
    elif mode == 'symmetric':
        ext = np.pad(x, m, mode='symmetric')
    elif mode == 'edge':
        ext = np.pad(x, m, mode='edge')
    elif mode == 'constant':
        ext = np.pad(x, m)
    return np.convolve(ext, h[::-1], mode='valid')

def savgol_interp(x, w, p):
    # scipy mode='interp': interior by convolution, edges by polynomial fit of the first/last w samples
    h = savgol_kernel(w, p); m = w // 2
    y = fir_conv(x, h, 'edge')
    t = np.arange(w)
    for sl, idx in ((slice(0, w), range(0, m)), (slice(len(x) - w, len(x)), range(len(x) - m, len(x)))):
        c = np.polyfit(t, x[sl], p); off = sl.start
        for i in idx: y[i] = np.polyval(c, i - off)
    return y

def natural_spline(t, y, tq):
    n = len(t) - 1; h = np.diff(t)
    A = np.zeros((n + 1, n + 1)); r = np.zeros(n + 1); A[0, 0] = A[n, n] = 1
    for i in range(1, n):
        A[i, i - 1] = h[i - 1]; A[i, i] = 2 * (h[i - 1] + h[i]); A[i, i + 1] = h[i]
        r[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    M = np.linalg.solve(A, r)
    i = np.clip(np.searchsorted(t, tq, side='right') - 1, 0, n - 1)
    hi = h[i]; a = (t[i + 1] - tq) / hi; bb = (tq - t[i]) / hi
    return a * y[i] + bb * y[i + 1] + ((a ** 3 - a) * M[i] + (bb ** 3 - bb) * M[i + 1]) * hi ** 2 / 6

rec = np.load(R + 'demo_recording.sklog.npz')
T, Q = rec['time'], rec['q']
dts = np.diff(T); dtr = float(np.mean(dts))
print('recording: %d samples, dt %.17g (spread %.3g)' % (len(T), dtr, dts.max() - dts.min()))

def check(name, smooth):
    log = np.load(R + 'joint_track__%s.sklog.npz' % name)
    tg, qref = log['time'], log['q_ref']
    S = np.column_stack([smooth(Q[:, j]) for j in range(Q.shape[1])])
    got = np.column_stack([natural_spline(T, S[:, j], tg) for j in range(S.shape[1])])
    return np.abs(got - qref).max()

cases = {
  'lowpass': {'filtfilt padlen=3*max(na,nb)': lambda x: filtfilt(*lowpass(5.0, dtr), x),
              'filtfilt padlen=0': lambda x: filtfilt(*lowpass(5.0, dtr), x, 0)},
  'butterworth': {'filtfilt padlen=3*max(na,nb)': lambda x: filtfilt(*butter(4, 8.0, dtr), x),
                  'filtfilt padlen=0': lambda x: filtfilt(*butter(4, 8.0, dtr), x, 0)},
}
import re
for name in ['moving_average', 'savgol']:
    meta = str(np.load(R + 'joint_track__%s.sklog.npz' % name)['__meta__'])
    print(name, re.search(r'\[extra.source_config.task.filter\][^\[]*', meta).group(0).replace('\n', ' '))

def smooth(kind, x, dt, **k):
    """The algorithm found to reproduce the reference (see issue13-findings.md)."""
    if kind == 'lowpass':
        return filtfilt(*lowpass(k['cutoff_hz'], dt), x, 0)
    if kind == 'butterworth':
        return filtfilt(*butter(k['order'], k['cutoff_hz'], dt), x, 3 * k['order'])
    if kind == 'moving_average':
        return fir_conv(x, np.ones(k['window']) / k['window'], 'reflect')
    if kind == 'savgol':
        return fir_conv(x, savgol_kernel(k['window'], k['polyorder']), 'reflect')

if __name__ == '__main__':
    specs = {'lowpass': dict(cutoff_hz=5.0), 'butterworth': dict(cutoff_hz=8.0, order=4),
             'moving_average': dict(window=5), 'savgol': dict(window=7, polyorder=2)}
    for kind, k in specs.items():
        log = np.load(R + 'joint_track__%s.sklog.npz' % kind)
        S = np.column_stack([smooth(kind, Q[:, j], dtr, **k) for j in range(2)])
        nodes = np.abs(S - log['q_ref'][::10]).max()
        lin = np.column_stack([np.interp(log['time'], T, S[:, j]) for j in range(2)])
        print('%-15s %-40s smoothed vs q_ref at the recording times: %.2e; linear resample vs q_ref: %.2e'
              % (kind, k, nodes, np.abs(lin - log['q_ref']).max()))
